# Peer quad remesher: Blender's QuadriFlow (Huang et al. 2018) through its operator.
#
#   blender -b --factory-startup --python-exit-code 1 --python tools/blender/quadriflow.py -- IN.obj OUT.obj FACES
#
# Debian 12's blender 3.4.1. Imports IN (.ply: bpy.ops.import_mesh.ply; .obj: the C++
# bpy.ops.wm.obj_import; defaults), merges exactly coincident vertices, makes normals
# consistent and deletes loose vertices and edges (QuadriFlow refuses a mesh its manifold
# check fails), then runs bpy.ops.object.quadriflow_remesh(mode='FACES', target_faces=FACES,
# use_preserve_boundary=True (keeps the holes' boundaries), use_mesh_symmetry=False,
# use_preserve_sharp=False, smooth_normals=False, seed=0), and exports OUT.obj with
# bpy.ops.wm.obj_export (positions only, the same axes as the import, no triangulation).
# Prints the remesh time (seconds, the operator alone) on stdout as "quadriflow_seconds S".
import sys
import time

import bpy


def log(msg):
    print(f"quadriflow: {msg}", file=sys.stderr, flush=True)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 3:
        log("usage: blender -b --factory-startup --python-exit-code 1 --python quadriflow.py -- IN.obj OUT.obj FACES")
        sys.exit(2)
    src, dst, faces = argv[0], argv[1], int(argv[2])
    bpy.ops.wm.read_factory_settings(use_empty=True)
    if src.lower().endswith(".ply"):
        bpy.ops.import_mesh.ply(filepath=src)
    elif src.lower().endswith(".off"):
        log("OFF is not a Blender import format: convert first")
        sys.exit(2)
    else:
        bpy.ops.wm.obj_import(filepath=src)
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    if len(meshes) != 1:
        log(f"expected one mesh object in {src}, got {len(meshes)}")
        sys.exit(1)
    obj = meshes[0]
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    # QuadriFlow refuses meshes its manifold check fails; merge exactly coincident vertices
    # and make normals consistent first (what a user does before remeshing a scan).
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='SELECT')
    bpy.ops.mesh.remove_doubles(threshold=0.0)
    bpy.ops.mesh.normals_make_consistent(inside=False)
    bpy.ops.mesh.delete_loose(use_verts=True, use_edges=True, use_faces=False)
    bpy.ops.object.mode_set(mode='OBJECT')
    t0 = time.perf_counter()
    result = bpy.ops.object.quadriflow_remesh(mode='FACES', target_faces=faces, use_preserve_boundary=True,
                                              use_mesh_symmetry=False, use_preserve_sharp=False,
                                              smooth_normals=False, seed=0)
    seconds = time.perf_counter() - t0
    if "FINISHED" not in result:
        log(f"quadriflow_remesh returned {result}")
        sys.exit(1)
    # PLY is imported in the file's own frame, OBJ converted from Y-up: export back the same way.
    axes = dict(forward_axis='Y', up_axis='Z') if src.lower().endswith(".ply") else {}
    bpy.ops.wm.obj_export(filepath=dst, export_selected_objects=False, export_uv=False, export_normals=False,
                          export_materials=False, export_triangulated_mesh=False, apply_modifiers=False, **axes)
    print(f"quadriflow_seconds {seconds:.3f}", flush=True)
    log(f"{len(obj.data.vertices)} vertices, {len(obj.data.polygons)} faces in {seconds:.2f} s")


main()
