"""Runs inside Blender (headless): blender -b --factory-startup --python-exit-code 1
--python tests/blender/addon_check.py -- ADDON_ZIP MESH OUT_DIR

Installs and enables the Slit Map add-on from its zip through Blender's preferences, imports
MESH (PLY or OBJ), runs "Slit Map Bake" (unwrap + colour and normal bakes) on it in Edit
mode, checks the UV map and the packed images, undoes and redoes nothing else, and writes
OUT_DIR/scan.blend and OUT_DIR/scan.glb (Blender's own glTF exporter, the baked colour
image on the SlitMap UVs). The pytest side (tests/python/test_blender_addon.py) validates
the GLB and compares its UVs with the CLI's atlas. Any failure raises: exit code 1."""
import os
import sys

import bpy
import numpy as np

if "bool" not in np.__dict__:  # Blender 3.4's glTF add-on uses np.bool, gone in Debian's numpy 1.24
    np.bool = bool

zip_path, mesh_path, out_dir = sys.argv[sys.argv.index("--") + 1:][:3]
os.makedirs(out_dir, exist_ok=True)

bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
bpy.ops.preferences.addon_enable(module="slitmap_addon")
assert hasattr(bpy.ops.uv, "slitmap_bake"), "add-on operators not registered"

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.preferences.addon_enable(module="slitmap_addon")
if mesh_path.endswith(".ply"):
    bpy.ops.import_mesh.ply(filepath=mesh_path)
else:
    bpy.ops.wm.obj_import(filepath=mesh_path)
obj = bpy.context.selected_objects[0]
bpy.context.view_layer.objects.active = obj
bpy.ops.object.mode_set(mode="EDIT")
result = bpy.ops.uv.slitmap_bake(size=512)
assert result == {"FINISHED"}, result
assert obj.mode == "EDIT", "the operator did not return to Edit mode"
bpy.ops.object.mode_set(mode="OBJECT")
mesh = obj.data
assert mesh.uv_layers.active.name == "SlitMap", [l.name for l in mesh.uv_layers]
color = bpy.data.images[obj.name + "_slitmap_color"]
normal = bpy.data.images[obj.name + "_slitmap_normal"]
assert color.packed_file is not None and normal.packed_file is not None, "bakes not packed"
px = np.empty(color.size[0] * color.size[1] * 4, np.float32)
color.pixels.foreach_get(px)
assert px.reshape(-1, 4)[:, :3].std() > 0.01, "colour bake is flat"
print("slitmap addon check: uv map", mesh.uv_layers.active.name, "images", color.size[:], "info OK")

# Every polygon's UVs as Blender holds them: flipped (signed UV area < 0 against the
# polygon's winding), flat (area 0), unset ((0, 0) everywhere: a part slitmap did not map) and the charts
# (islands: polygons joined across an edge whose two loops carry the same UVs on both sides).
uv = np.empty(len(mesh.loops) * 2)
mesh.uv_layers["SlitMap"].data.foreach_get("uv", uv)
uv = uv.reshape(-1, 2)
lv = np.empty(len(mesh.loops), np.int32)
mesh.loops.foreach_get("vertex_index", lv)
flipped = flat = unset = 0
edge_side = {}
parent = list(range(len(mesh.polygons)))


def find(a):
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


for poly in mesh.polygons:
    idx = list(poly.loop_indices)
    q = uv[idx]
    if not np.any(q):
        unset += 1
        continue
    area = 0.5 * sum(q[i, 0] * q[(i + 1) % len(q), 1] - q[(i + 1) % len(q), 0] * q[i, 1] for i in range(len(q)))
    flipped += area < 0
    flat += area == 0
    for i in range(len(idx)):
        a, b = idx[i], idx[(i + 1) % len(idx)]
        other = edge_side.pop((lv[b], lv[a]), None)
        if other is None:
            edge_side[(lv[a], lv[b])] = (poly.index, uv[a], uv[b])
        elif np.allclose(other[1], uv[b], atol=1e-6) and np.allclose(other[2], uv[a], atol=1e-6):
            parent[find(poly.index)] = find(other[0])
charts = len({find(p.index) for p in mesh.polygons if np.any(uv[list(p.loop_indices)])})
print(f"slitmap addon check: polygons {len(mesh.polygons)}, flipped {flipped}, flat {flat}, unset {unset}, charts {charts}")

# A material with the baked colour on the SlitMap UVs, for the GLB.
mat = bpy.data.materials.new("slitmap")
mat.use_nodes = True
bsdf = mat.node_tree.nodes["Principled BSDF"]
tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
tex.image = color
mat.node_tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
mesh.materials.clear()
mesh.materials.append(mat)

bpy.ops.wm.save_as_mainfile(filepath=os.path.join(out_dir, "scan.blend"))
bpy.ops.export_scene.gltf(filepath=os.path.join(out_dir, "scan.glb"), export_format="GLB", export_normals=True,
                          export_colors=False, export_apply=False)
print("slitmap addon check: wrote", os.path.join(out_dir, "scan.blend"), os.path.join(out_dir, "scan.glb"))
