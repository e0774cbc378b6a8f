#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets (tests/fuzz) into OUT/<target>/.

Every seed is a tiny valid file: a 4x4-vertex grid with its middle cell removed (16
triangles, two boundary loops, so `info` reaches the topology), in every format and
variant the readers accept. Usage: make_seeds.py OUT
"""
import base64, json, os, struct, sys

out = sys.argv[1]
V = [(x, y, 0.1 * ((x * 7 + y * 3) % 5)) for y in range(4) for x in range(4)]
T = []
for y in range(3):
    for x in range(3):
        if (x, y) == (1, 1):
            continue
        a, b, c, d = y * 4 + x, y * 4 + x + 1, (y + 1) * 4 + x + 1, (y + 1) * 4 + x
        T += [(a, b, c), (a, c, d)]
UV = [(x / 3, y / 3) for (x, y, _) in V]


def put(target, name, data):
    os.makedirs(os.path.join(out, target), exist_ok=True)
    with open(os.path.join(out, target, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
    info = {"obj": 0, "ply": 1, "off": 2, "stl": 3, "gltf": 4, "glb": 5}.get(target)
    if info is not None:  # the info target: format byte + file
        os.makedirs(os.path.join(out, "info"), exist_ok=True)
        with open(os.path.join(out, "info", target + "_" + name), "wb") as f:
            f.write(bytes([info]) + (data if isinstance(data, bytes) else data.encode()))
        # the same file with --outer far and both --cut points (flags 7: byte = format + 6 * 7)
        with open(os.path.join(out, "info", target + "_far_cuts_" + name), "wb") as f:
            f.write(bytes([info + 6 * 7]) + (data if isinstance(data, bytes) else data.encode()))


# OBJ: positions, UVs, normals, a quad, a material, negative indices.
obj = "mtllib m.mtl\nusemtl a\n" + "".join("v %g %g %g\n" % v for v in V)
obj += "".join("vt %g %g\n" % t for t in UV) + "vn 0 0 1\n"
obj += "".join("f %d/%d/1 %d/%d/1 %d/%d/1\n" % (a + 1, a + 1, b + 1, b + 1, c + 1, c + 1) for a, b, c in T)
put("obj", "grid.obj", obj)
put("obj", "quad_negative.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\n")


# The coarse level (fuzz_coarsen): the grid above, and a 10x10 grid with two cells removed
# (three loops: gamma_0, gamma_1 and one slit), slightly bumped.
def grid_obj(n, holes):
    vs = [(x, y, 0.05 * ((x * 7 + y * 3) % 5)) for y in range(n + 1) for x in range(n + 1)]
    ts = []
    for y in range(n):
        for x in range(n):
            if (x, y) in holes:
                continue
            a, b = y * (n + 1) + x, y * (n + 1) + x + 1
            c, d = (y + 1) * (n + 1) + x + 1, (y + 1) * (n + 1) + x
            ts += [(a, b, c), (a, c, d)]
    return "".join("v %g %g %g\n" % v for v in vs) + "".join("f %d %d %d\n" % (a + 1, b + 1, c + 1) for a, b, c in ts)


put("coarsen", "grid.obj", grid_obj(3, {(1, 1)}))
put("coarsen", "grid10_two_holes.obj", grid_obj(10, {(3, 3), (6, 6)}))
put("mtl", "basic.mtl", "newmtl a\nKa 0 0 0\nKd 1 1 1\nmap_Kd -s 1 1 1 t.png\n")

# PLY: ASCII with colours, binary little- and big-endian.
hdr = "ply\nformat %s 1.0\ncomment seed\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n" \
      "property uchar red\nproperty uchar green\nproperty uchar blue\nelement face %d\n" \
      "property list uchar int vertex_indices\nend_header\n"
ply = hdr % ("ascii", len(V), len(T)) + "".join("%g %g %g 200 100 50\n" % v for v in V)
ply += "".join("3 %d %d %d\n" % t for t in T)
put("ply", "grid_ascii.ply", ply)
for fmt, e in (("binary_little_endian", "<"), ("binary_big_endian", ">")):
    body = b"".join(struct.pack(e + "fffBBB", *v, 200, 100, 50) for v in V)
    body += b"".join(struct.pack(e + "Biii", 3, *t) for t in T)
    put("ply", "grid_%s.ply" % fmt, (hdr % (fmt, len(V), len(T))).encode() + body)

# OFF with a quad and a colour column.
off = "OFF\n# seed\n%d %d 0\n" % (len(V), len(T)) + "".join("%g %g %g\n" % v for v in V)
off += "".join("3 %d %d %d 255 0 0\n" % t for t in T)
put("off", "grid.off", off)

# STL ASCII and binary.
stl = "solid seed\n" + "".join(
    "facet normal 0 0 1\nouter loop\n" + "".join("vertex %g %g %g\n" % V[i] for i in t) + "endloop\nendfacet\n"
    for t in T) + "endsolid seed\n"
put("stl", "grid_ascii.stl", stl)
put("stl", "grid_binary.stl", b"seed".ljust(80, b" ") + struct.pack("<I", len(T)) + b"".join(
    struct.pack("<3f", 0, 0, 1) + b"".join(struct.pack("<3f", *V[i]) for i in t) + b"\0\0" for t in T))

# glTF: one indexed primitive with UVs, buffer as a data URI; GLB with a BIN chunk.
pos = b"".join(struct.pack("<3f", *v) for v in V)
tex = b"".join(struct.pack("<2f", *t) for t in UV)
idx = b"".join(struct.pack("<3H", *t) for t in T)
blob = pos + tex + idx


def gltf(uri):
    g = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
         "nodes": [{"mesh": 0, "translation": [0, 0, 1]}],
         "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2}]}],
         "buffers": [{"byteLength": len(blob)}],
         "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(pos)},
                         {"buffer": 0, "byteOffset": len(pos), "byteLength": len(tex)},
                         {"buffer": 0, "byteOffset": len(pos) + len(tex), "byteLength": len(idx)}],
         "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(V), "type": "VEC3",
                        "min": [0, 0, 0], "max": [3, 3, 0.4]},
                       {"bufferView": 1, "componentType": 5126, "count": len(V), "type": "VEC2"},
                       {"bufferView": 2, "componentType": 5123, "count": 3 * len(T), "type": "SCALAR"}]}
    if uri:
        g["buffers"][0]["uri"] = uri
    return g


put("gltf", "grid.gltf", json.dumps(gltf("data:application/octet-stream;base64," + base64.b64encode(blob).decode())))
js = json.dumps(gltf(None)).encode()
js += b" " * (-len(js) % 4)
bin_ = blob + b"\0" * (-len(blob) % 4)
glb = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(js) + 8 + len(bin_))
glb += struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_), 0x004E4942) + bin_
put("glb", "grid.glb", glb)

# Nearest-point queries (fuzz_distance): vertex and triangle counts, then int16 coordinates
# (x 1/1024), corner indices and query points; a tetrahedron and a degenerate (collinear) pair.
def distance_seed(points, tris, queries):
    data = bytes([len(points) - 3, len(tris) - 1])
    for p in points:
        data += struct.pack(">hhh", *[int(c * 1024) for c in p])
    for t in tris:
        data += struct.pack(">hhh", *t)
    for q in queries:
        data += struct.pack(">hhh", *[int(c * 1024) for c in q])
    return data


put("distance", "tetra.bin", distance_seed([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)],
                                            [(0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)],
                                            [(0.2, 0.2, 0.2), (0, 0, 1), (2, 2, 2), (-1, 0.5, 0.1)] * 4))
put("distance", "collinear.bin", distance_seed([(0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 1, 0)],
                                               [(0, 1, 2), (0, 2, 3)],
                                               [(1, 1, 0), (3, 0, 0), (0.5, -1, 0), (1, 0, 1)] * 4))

# Lattice refinement (fuzz_adaptive_grid): columns, rows, levels, cap bits, target, slit
# bytes (one per interior row edge), then a size field.
put("adaptive_grid", "band.bin", bytes([11, 7, 2, 0, 40]) + bytes([1] * 70) + bytes(range(0, 250, 5)))
put("adaptive_grid", "slits.bin", bytes([15, 5, 3, 0, 20]) + bytes([0, 1, 2, 3, 4] * 12) + bytes([200, 10, 250, 0] * 8))
put("adaptive_grid", "caps.bin", bytes([8, 9, 2, 3, 60]) + bytes([1] * 64) + bytes([255, 128, 0, 64] * 6))
