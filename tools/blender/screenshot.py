"""Screenshot of the Slit Map add-on for the README (tools/make_readme_images.sh): Blender under
Xvfb, the UV Editing workspace with the sample unwrapped by "Slit Map Unwrap", a UV grid on the
SlitMap UVs and the add-on panel in Object Data properties.
usage: xvfb-run -s "-screen 0 1600x900x24" blender --factory-startup --python screenshot.py -- OUT.png MESH"""
import bpy, sys
out = sys.argv[sys.argv.index("--") + 1]
mesh = sys.argv[sys.argv.index("--") + 2]
bpy.context.preferences.view.show_splash = False
bpy.ops.preferences.addon_enable(module="slitmap_addon")
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
if mesh.endswith(".ply"):
    bpy.ops.import_mesh.ply(filepath=mesh)
else:
    bpy.ops.wm.obj_import(filepath=mesh)
obj = bpy.context.selected_objects[0]
bpy.context.view_layer.objects.active = obj
grid = bpy.data.images.new("uv_grid", 1024, 256)
grid.generated_type = "UV_GRID"

def areas(kind):
    win = bpy.context.window_manager.windows[0]
    return win, [a for a in win.screen.areas if a.type == kind]

def step1():
    win = bpy.context.window_manager.windows[0]
    win.workspace = bpy.data.workspaces["UV Editing"]
    return None

def step2():
    win, v3d = areas("VIEW_3D")
    with bpy.context.temp_override(window=win, area=v3d[0], active_object=obj, object=obj):
        print("unwrap", bpy.ops.uv.slitmap_unwrap(size=1024))
    mat = bpy.data.materials.new("grid"); mat.use_nodes = True
    tex = mat.node_tree.nodes.new("ShaderNodeTexImage"); tex.image = grid
    mat.node_tree.links.new(tex.outputs["Color"], mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
    obj.data.materials.clear(); obj.data.materials.append(mat)
    for a in v3d:
        for s in a.spaces:
            if s.type == "VIEW_3D":
                s.show_region_ui = False
                s.overlay.show_overlays = False
                s.shading.type = "SOLID"
                s.shading.color_type = "TEXTURE"
        region = [r for r in a.regions if r.type == "WINDOW"][0]
        with bpy.context.temp_override(window=win, area=a, region=region):
            bpy.ops.mesh.select_all(action="SELECT")
            bpy.ops.view3d.view_selected()
            bpy.ops.mesh.select_all(action="DESELECT")
        for r in a.regions:
            if r.type == "UI":
                pass
        a.tag_redraw()
    bpy.context.scene.tool_settings.use_uv_select_sync = True
    win3, props = areas("PROPERTIES")
    for a in props:
        for sp in a.spaces:
            if sp.type == "PROPERTIES":
                sp.context = "DATA"
        a.tag_redraw()
    win2, ims = areas("IMAGE_EDITOR")
    for a in ims:
        for s in a.spaces:
            if s.type == "IMAGE_EDITOR":
                s.image = grid
        region = [r for r in a.regions if r.type == "WINDOW"][0]
        with bpy.context.temp_override(window=win, area=a, region=region):
            bpy.ops.image.view_all(fit_view=True)
        a.tag_redraw()
    return None

def shoot():
    win = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=win):
        bpy.ops.screen.screenshot(filepath=out)
    bpy.ops.wm.quit_blender()

bpy.app.timers.register(step1, first_interval=1.0)
bpy.app.timers.register(step2, first_interval=2.5)
bpy.app.timers.register(shoot, first_interval=8.0)
