# Peer unwrapper #2: Blender's Smart UV Project with the operator's defaults.
#
#   blender -b --factory-startup --python-exit-code 1 --python tools/blender/smart_uv.py -- IN.obj OUT.obj
#
# Debian 12's blender 3.4.1 (apt-get install --no-install-recommends blender python3-numpy).
# Imports IN.obj with the C++ importer (bpy.ops.wm.obj_import: defaults, forward -Z, up Y, no
# mesh validation, so no vertex is merged or face dropped; Blender stores positions as float32),
# selects every face in edit mode, runs bpy.ops.uv.smart_project() with no arguments, i.e.
# Blender 3.4's defaults, which the script prints on stderr (angle_limit 66 deg = 1.15192 rad,
# margin_method SCALED, island_margin 0, area_weight 0, correct_aspect True,
# scale_to_bounds False), and exports with bpy.ops.wm.obj_export: UVs, no normals, no
# materials, no triangulation (the input is triangles; polygons would be kept as they are),
# the same axes as the import (so positions come back in the file's frame), no modifiers.
# The exporter writes the vertices and faces in mesh order; its vt are shared between corners
# of one vertex with the same UV, so faces of one island share vt across their edges. It prints
# coordinates with 6 decimals, so the input's own `v` lines are put back afterwards (checked
# vertex by vertex; see restore_positions). UVs stay as exported (6 decimals, ~0.002 texel at
# 2048).
# No numpy is needed (the OBJ importer/exporter are C++; DEPS.md's numpy 1.24 issue is the
# glTF importer's).
import sys
import time

import bpy


def log(msg):
    print(f"smart_uv: {msg}", file=sys.stderr, flush=True)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 2:
        log("usage: blender -b --factory-startup --python-exit-code 1 --python smart_uv.py -- IN.obj OUT.obj")
        sys.exit(2)
    src, dst = argv
    t0 = time.perf_counter()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.wm.obj_import(filepath=src)
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    if len(meshes) != 1:
        log(f"expected one mesh object in {src}, got {len(meshes)}")
        sys.exit(1)
    obj = meshes[0]
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    nv, nf = len(obj.data.vertices), len(obj.data.polygons)
    t1 = time.perf_counter()

    rna = bpy.ops.uv.smart_project.get_rna_type()
    defaults = {p.identifier: getattr(p, "default", None) for p in rna.properties if p.identifier != "rna_type"}
    log(f"smart_project defaults (used): {defaults}")

    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_mode(type="FACE")
    bpy.ops.mesh.select_all(action="SELECT")
    res = bpy.ops.uv.smart_project()
    bpy.ops.object.mode_set(mode="OBJECT")
    if "FINISHED" not in res:
        log(f"smart_project returned {res}")
        sys.exit(1)
    t2 = time.perf_counter()
    if len(obj.data.vertices) != nv or len(obj.data.polygons) != nf:
        log(f"topology changed: {nv} -> {len(obj.data.vertices)} vertices, {nf} -> {len(obj.data.polygons)} faces")
        sys.exit(1)

    bpy.ops.wm.obj_export(
        filepath=dst,
        export_selected_objects=False,
        export_uv=True,
        export_normals=False,
        export_colors=False,
        export_materials=False,
        export_triangulated_mesh=False,
        apply_modifiers=False,
        export_object_groups=False,
        export_material_groups=False,
        export_vertex_groups=False,
        export_smooth_groups=False,
    )
    restored = restore_positions(src, dst)
    t3 = time.perf_counter()
    log(f"{nv} vertices, {nf} faces, {len(obj.data.uv_layers)} UV layer(s); import {t1 - t0:.2f} s, "
        f"smart_project {t2 - t1:.2f} s, export {t3 - t2:.2f} s; "
        + ("positions restored from the input" if restored else "positions as exported (6 decimals)"))


def restore_positions(src, dst):
    """The exporter prints coordinates with 6 decimals (1e-6 absolute: 0.1% of an edge of a
    scan in metres). It writes the vertices in the order the importer read them, so the
    input's own `v` lines are put back, after checking that every exported vertex is the input
    vertex of the same index to within 2e-6 + 1e-6 x its magnitude (float32 + 6 decimals);
    otherwise the file is left as exported."""
    def vlines(path):
        with open(path) as f:
            return [ln for ln in f.read().split("\n") if ln.startswith("v ")]
    vin = vlines(src)
    with open(dst) as f:
        out = f.read().split("\n")
    idx = [i for i, ln in enumerate(out) if ln.startswith("v ")]
    if len(idx) != len(vin):
        log(f"exported {len(idx)} vertices for {len(vin)} in the input: positions left as exported")
        return False
    for i, ln in zip(idx, vin):
        a = [float(x) for x in out[i].split()[1:4]]
        b = [float(x) for x in ln.split()[1:4]]
        if any(abs(x - y) > 2e-6 + 1e-6 * abs(y) for x, y in zip(a, b)):
            log(f"exported vertex differs from the input's ({out[i]!r} vs {ln!r}): positions left as exported")
            return False
    for i, ln in zip(idx, vin):
        out[i] = ln
    with open(dst, "w") as f:
        f.write("\n".join(out))
    return True


main()
