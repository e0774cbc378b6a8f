"""Slit Map for Blender: one-chart conformal-slit-map UVs and bakes on the active mesh.

UV menus, the sidebar tab and the Object Data panel: "Slit Map Unwrap" writes the slitmap
atlas (even or conformal layout) into the active UV map (a new "SlitMap" if there is none);
"Slit Map Bake" writes it into the UV map "SlitMap" and bakes colour (the active material's
base-colour image through the active UV map, or the colour attribute) and the normal into
new images packed in the .blend. Both run the slitmap Python module (the
library, not the CLI) on the mesh's triangles (modifiers not applied) and write the UVs the
library gives for those very triangles (no matching by position), with Blender's progress
cursor, are undoable, and report a mesh slitmap cannot map in the status bar.

Needs the slitmap module importable from Blender's Python: tools/install_python.sh (Debian:
Blender runs on the system python3), or the add-on zip built with the module inside
(tools/blender/make_addon_zip.sh).
"""
bl_info = {
    "name": "Slit Map",
    "author": "slitmap",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "UV Editor / 3D View › UV menu › Slit Map Unwrap, Slit Map Bake",
    "description": "Single-chart conformal slit-map UVs and texture bakes (slitmap)",
    "category": "UV",
}

import os
import sys

import bpy
import numpy as np
from bpy.props import EnumProperty, IntProperty, StringProperty

_here = os.path.dirname(os.path.abspath(__file__))
if _here not in sys.path:  # a zip with the module inside
    sys.path.append(_here)


def _preload_bundled_libraries():
    """A zip made --with-module carries the libraries Blender does not load itself (libs/):
    load them globally first, in whatever order their own dependencies allow."""
    import ctypes

    folder = os.path.join(_here, "libs")
    if not os.path.isdir(folder):
        return
    pending = sorted(os.listdir(folder))
    while pending:
        left = []
        for name in pending:
            try:
                ctypes.CDLL(os.path.join(folder, name), mode=ctypes.RTLD_GLOBAL)
            except OSError:
                left.append(name)
        if len(left) == len(pending):
            raise ImportError("cannot load the bundled libraries " + ", ".join(left))
        pending = left


def _slitmap():
    _preload_bundled_libraries()
    import slitmap  # noqa: deferred so that the add-on registers even without the module

    return slitmap


def mesh_arrays(mesh):
    """Vertices (n, 3), the loop triangles (m, 3) and their loops (m, 3) of a Blender mesh."""
    mesh.calc_loop_triangles()
    V = np.empty(len(mesh.vertices) * 3, np.float64)
    mesh.vertices.foreach_get("co", V)
    tri_v = np.empty(len(mesh.loop_triangles) * 3, np.int32)
    mesh.loop_triangles.foreach_get("vertices", tri_v)
    tri_l = np.empty(len(mesh.loop_triangles) * 3, np.int32)
    mesh.loop_triangles.foreach_get("loops", tri_l)
    return V.reshape(-1, 3), tri_v.reshape(-1, 3), tri_l.reshape(-1, 3)


def corner_uvs(result):
    """Per loop-triangle corner, the atlas UV of the caller's own triangle: the library maps
    its result back onto the input's faces (result.uv is (len(F), 3, 2) for the F it was
    given; a split or punctured face keeps its original corners' UVs). A triangle slitmap
    did not map (result.mapped False: a part of the mesh other than the one mapped) gets
    (0, 0). Returns (m, 3, 2) and the count of triangles mapped."""
    mapped = np.asarray(result.mapped, bool)
    uv = np.where(mapped[:, None, None], np.nan_to_num(result.uv), 0.0)
    return uv, int(mapped.sum())


def write_uv_layer(mesh, name, tri_l, uv, make_active=True):
    """Writes per-corner UVs into the UV map `name` (created if missing). Each triangle's U is
    continuous as the library gives it (U repeats: a triangle across the periodic seam runs
    past 1); a polygon of several triangles is kept whole by shifting each later triangle by
    whole periods to agree with the loops its earlier triangles wrote."""
    layer = mesh.uv_layers.get(name) or mesh.uv_layers.new(name=name)
    if layer is None:
        raise ValueError(f"the mesh already has the most UV maps Blender allows: remove one for '{name}'")
    loops = np.zeros((len(mesh.loops), 2))
    written = np.zeros(len(mesh.loops), bool)
    for t in range(len(tri_l)):
        idx = tri_l[t]
        q = uv[t].copy()
        done = written[idx]
        if done.any():
            k = int(np.argmax(done))
            q[:, 0] += np.round(loops[idx[k], 0] - q[k, 0])
        loops[idx] = q
        written[idx] = True
    layer.data.foreach_set("uv", loops.reshape(-1))
    if make_active:
        mesh.uv_layers.active = layer
    return layer


def source_uv_layer(obj, mesh):
    """The UV map the base-colour image is sampled through: the image node's UV Map node,
    else the render UV map, else the active one, never the slit map's own."""
    mat = obj.active_material
    if mat and mat.use_nodes:
        for node in mat.node_tree.nodes:
            if node.type == "TEX_IMAGE" and node.inputs["Vector"].links:
                src = node.inputs["Vector"].links[0].from_node
                if src.type == "UVMAP" and src.uv_map in mesh.uv_layers:
                    return mesh.uv_layers[src.uv_map]
    for layer in [l for l in mesh.uv_layers if l.active_render] + [mesh.uv_layers.active] + list(mesh.uv_layers):
        if layer is not None and layer.name != "SlitMap":
            return layer
    return None


def base_color_source(obj, mesh):
    """The active material's base-colour image (pixels, the UV map it samples) or None."""
    mat = obj.active_material
    if not mat or not mat.use_nodes:
        return None
    for node in mat.node_tree.nodes:
        if node.type == "BSDF_PRINCIPLED":
            links = node.inputs["Base Color"].links
            if links and links[0].from_node.type == "TEX_IMAGE" and links[0].from_node.image:
                img = links[0].from_node.image
                px = np.empty(img.size[0] * img.size[1] * img.channels, np.float32)
                img.pixels.foreach_get(px)
                px = px.reshape(img.size[1], img.size[0], img.channels)[::-1, :, :3]  # row 0 at the top
                if img.colorspace_settings.name == "sRGB":  # Blender's pixels are the stored values
                    px = np.where(px <= 0.04045, px / 12.92, ((px + 0.055) / 1.055) ** 2.4)
                return np.ascontiguousarray(px, np.float32)
    return None


def new_image(name, pixels, color):
    """A packed Blender image from a slitmap bake (row 0 at the top)."""
    h, w, c = pixels.shape
    img = bpy.data.images.get(name)
    if img and (img.size[0] != w or img.size[1] != h):
        bpy.data.images.remove(img)
        img = None
    img = img or bpy.data.images.new(name, w, h, alpha=False, float_buffer=not color)
    img.colorspace_settings.name = "sRGB" if color else "Non-Color"
    rgba = np.ones((h, w, 4), np.float32)
    rgba[..., :3] = pixels[::-1, :, :3]  # Blender's rows start at the bottom
    if color:  # the bake is linear; an 8-bit sRGB image stores encoded values (pixels are not converted)
        c = np.clip(rgba[..., :3], 0, 1)
        rgba[..., :3] = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
    img.pixels.foreach_set(rgba.reshape(-1))
    img.pack()
    return img


class _SlitMapOperator:
    bl_options = {"REGISTER", "UNDO"}
    outer: StringProperty(name="Outer loop", default="0", description="gamma_0: a boundary loop index, or 'far'")
    inner: IntProperty(name="Inner loop", default=1, min=0, description="gamma_1: a boundary loop index")
    layout: EnumProperty(name="Layout", items=[("even", "Even", "texels spread evenly (stretch-optimized)"),
                                               ("conformal", "Conformal", "the slit rectangle itself")])
    size: IntProperty(name="Size", default=2048, min=16, max=16384, description="image size (longer side)")

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "MESH"

    def run(self, context, bake):
        obj = context.active_object
        was_edit = obj.mode == "EDIT"
        if was_edit:
            bpy.ops.object.mode_set(mode="OBJECT")
        wm = context.window_manager
        wm.progress_begin(0, 4)
        try:
            sm = _slitmap()
            mesh = obj.data
            V, tri_v, tri_l = mesh_arrays(mesh)
            wm.progress_update(1)
            outer = "far" if self.outer.strip() == "far" else int(self.outer)
            kw = dict(outer=outer, inner=None if outer == "far" else self.inner, size=self.size, layout=self.layout)
            if bake:
                texture, uv = base_color_source(obj, mesh), None
                source_layer = source_uv_layer(obj, mesh) if texture is not None else None
                if source_layer is not None:
                    src = np.empty(len(mesh.loops) * 2)
                    source_layer.data.foreach_get("uv", src)
                    uv = src.reshape(-1, 2)[tri_l]
                else:
                    texture = None
                colors = None
                if texture is None and mesh.color_attributes.active_color is not None:
                    ca = mesh.color_attributes.active_color
                    c = np.empty(len(ca.data) * 4, np.float32)
                    ca.data.foreach_get("color", c)
                    c = c.reshape(-1, 4)
                    if ca.domain == "CORNER":  # per loop: average per vertex
                        lv = np.empty(len(mesh.loops), np.int32)
                        mesh.loops.foreach_get("vertex_index", lv)
                        acc = np.zeros((len(mesh.vertices), 4))
                        np.add.at(acc, lv, c)
                        acc /= np.maximum(np.bincount(lv, minlength=len(mesh.vertices)), 1)[:, None]
                        c = acc
                    c = np.clip(c, 0, 1)  # Blender's colours are linear; slitmap takes them sRGB-encoded
                    colors = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
                    colors[:, 3] = c[:, 3]
                result = sm.atlas(V, tri_v, uv=uv, texture=texture, vertex_colors=colors, bake=("color", "normal"), **kw)
            else:
                result = sm.atlas(V, tri_v, bake=("checker",), samples=1, **kw)
            wm.progress_update(3)
            uv_corner, matched = corner_uvs(result)
            # Unwrap writes into the active UV map, as Blender's unwraps do; Bake keeps the
            # source UVs (its colour was sampled through them) and writes the map "SlitMap".
            active = mesh.uv_layers.active
            write_uv_layer(mesh, active.name if (active and not bake) else "SlitMap", tri_l, uv_corner)
            if bake:  # the render UV map stays the source one; SlitMap is shown
                for layer in mesh.uv_layers:
                    if layer.name != "SlitMap" and layer.active_render:
                        break
                else:
                    mesh.uv_layers["SlitMap"].active_render = True
            if bake:
                new_image(obj.name + "_slitmap_color", result.images["color"], True)
                new_image(obj.name + "_slitmap_normal", result.images["normal"], False)
            wm.progress_update(4)
            eff = result.report["atlas"].get("texture_efficiency", 0)
            # Faces with all corners on one hole's edge (ears) lie flat in a slit map, whose
            # boundaries are straight; the report counts them.
            flat = result.report["atlas"].get("unsplit", {}).get("input_faces_flipped", 0)
            self.report({"INFO"}, f"Slit Map: {result.width}x{result.height}, efficiency {eff:.3f}, "
                                  f"{matched} of {len(tri_v)} triangles mapped, {flat} flat on a boundary")
            return {"FINISHED"}
        except ImportError as e:
            self.report({"ERROR"}, f"Slit Map: the slitmap module is not installed ({e}): run tools/install_python.sh")
            return {"CANCELLED"}
        except ValueError as e:  # slitmap.InputError and bad operator values
            self.report({"ERROR"}, f"Slit Map: {e}")
            return {"CANCELLED"}
        except Exception as e:  # anything else: a report, not a traceback
            self.report({"ERROR"}, f"Slit Map: internal error: {e}")
            return {"CANCELLED"}
        finally:
            wm.progress_end()
            if was_edit:
                bpy.ops.object.mode_set(mode="EDIT")


class SLITMAP_OT_unwrap(_SlitMapOperator, bpy.types.Operator):
    """One-chart UVs from the slit map of the active mesh (into the UV map 'SlitMap')"""
    bl_idname = "uv.slitmap_unwrap"
    bl_label = "Slit Map Unwrap"

    def execute(self, context):
        return self.run(context, bake=False)


class SLITMAP_OT_bake(_SlitMapOperator, bpy.types.Operator):
    """Slit Map Unwrap, then bake colour and normal into new packed images"""
    bl_idname = "uv.slitmap_bake"
    bl_label = "Slit Map Bake"

    def execute(self, context):
        return self.run(context, bake=True)


def menu(self, context):
    self.layout.separator()
    self.layout.operator(SLITMAP_OT_unwrap.bl_idname)
    self.layout.operator(SLITMAP_OT_bake.bl_idname)


class SLITMAP_PT_panel(bpy.types.Panel):
    """The add-on's panel in the 3D View's sidebar (N), tab Slit Map."""
    bl_label = "Slit Map"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Slit Map"

    def draw(self, context):
        col = self.layout.column()
        col.operator(SLITMAP_OT_unwrap.bl_idname, icon="UV")
        col.operator(SLITMAP_OT_bake.bl_idname, icon="TEXTURE")


class SLITMAP_PT_data(bpy.types.Panel):
    """The add-on's panel in the Properties editor's Object Data tab, above the UV Maps."""
    bl_label = "Slit Map"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "data"
    bl_order = 0

    @classmethod
    def poll(cls, context):
        return context.mesh is not None

    def draw(self, context):
        mesh = context.mesh
        col = self.layout.column()
        row = col.row(align=True)
        row.operator(SLITMAP_OT_unwrap.bl_idname, icon="UV")
        row.operator(SLITMAP_OT_bake.bl_idname, icon="TEXTURE")
        layer = mesh.uv_layers.get("SlitMap")
        col.label(text=f"UV map SlitMap: {'present' if layer else 'not yet'}; {len(mesh.polygons)} faces")


classes = (SLITMAP_OT_unwrap, SLITMAP_OT_bake, SLITMAP_PT_panel, SLITMAP_PT_data)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.VIEW3D_MT_uv_map.append(menu)
    bpy.types.IMAGE_MT_uvs_unwrap.append(menu)


def unregister():
    bpy.types.IMAGE_MT_uvs_unwrap.remove(menu)
    bpy.types.VIEW3D_MT_uv_map.remove(menu)
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
