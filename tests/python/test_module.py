"""pytest tests of the slitmap Python module (src/python/module.cpp), run by ctest
(Python.Module): the module's maps equal the CLI's on the samples and the corpus (fingerprint
and every corner's UV to 1e-12), bad arrays raise slitmap.InputError with the CLI's kind of
message and nothing crashes, the other jobs return what they say, the GIL is released."""
import json
import math
import os
import pathlib
import re
import subprocess
import threading
import time

import numpy as np
import pytest

import slitmap

ROOT = pathlib.Path(os.environ.get("SLITMAP_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("SLITMAP_CLI", str(ROOT / "build" / "slitmap"))
CORPUS = pathlib.Path(os.environ.get("SLITMAP_CORPUS_DIR", ROOT / ".." / "shared" / "meshes"))
SAMPLES = [ROOT / "samples" / "face_shell.obj", ROOT / "samples" / "planar_three_holes.obj"]
CORPUS_MESHES = sorted(
    p for p in CORPUS.rglob("*") if p.suffix in (".obj", ".ply", ".off", ".glb") and p.name != "MANIFEST.md"
) if (CORPUS / "MANIFEST.md").exists() else []


def cli_map(path, tmp):
    """The CLI's map of path: fingerprint from the report, per-corner UVs from the OBJ."""
    out, rep = tmp / "map.obj", tmp / "map.json"
    subprocess.run([CLI, "map", str(path), "-o", str(out), "--json", str(rep), "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)
    vt, faces = [], []
    for line in out.read_text().splitlines():
        if line.startswith("vt "):
            vt.append([float(x) for x in line.split()[1:3]])
        elif line.startswith("f "):
            faces.append([int(c.split("/")[1]) - 1 for c in line.split()[1:]])
    uv = np.array(vt)[np.array(faces)]
    return json.loads(rep.read_text()), uv


def check_same_as_cli(path, tmp):
    report, uv_cli = cli_map(path, tmp)
    m = slitmap.read(str(path))
    r = slitmap.map(m.V, m.F, mesh="own")
    assert len(r.fingerprint) == len(report["fingerprint"])
    for a, b in zip(r.fingerprint, report["fingerprint"]):
        assert abs(a - b) <= 1e-12 * max(1.0, abs(b)), (path.name, a, b)
    assert r.uv.shape == uv_cli.shape, path.name
    assert np.max(np.abs(r.uv - uv_cli)) <= 1e-12, path.name
    assert r.report["boundaries"] == report["boundaries"]


def test_amg_solver_agrees_with_cholmod():
    # The AMG-PCG path inside a Python process (hypre starts MPI as a singleton here).
    m = sample()
    a = slitmap.map(m.V, m.F, solver="amg")
    c = slitmap.map(m.V, m.F, solver="cholmod")
    assert a.report["solver"] == "hypre-boomeramg-pcg"
    assert c.report["solver"] == "cholmod-supernodal"
    d = np.abs(np.array(a.fingerprint) - np.array(c.fingerprint))
    assert np.max(np.minimum(d, np.abs(2 * np.pi - d))) <= 1e-8  # offsets are angles


@pytest.mark.parametrize("path", SAMPLES, ids=lambda p: p.name)
def test_map_equals_cli_on_samples(path, tmp_path):
    check_same_as_cli(path, tmp_path)


@pytest.mark.parametrize("path", CORPUS_MESHES, ids=lambda p: p.name)
def test_map_equals_cli_on_corpus(path, tmp_path):
    check_same_as_cli(path, tmp_path)


def test_corpus_present_or_said():
    if not CORPUS_MESHES:
        pytest.skip(f"{CORPUS} not present: corpus comparisons skipped")
    assert len(CORPUS_MESHES) >= 10


def sample():
    return slitmap.read(str(SAMPLES[0]))


@pytest.mark.parametrize("case", [
    ("F with two columns", lambda V, F: (V, F[:, :2]), "expected (m, 3)"),
    ("V with two columns", lambda V, F: (V[:, :2], F), "expected (n, 3)"),
    ("NaN coordinate", lambda V, F: (np.where(np.arange(V.size).reshape(V.shape) == 7, np.nan, V), F), "non-finite"),
    ("infinite coordinate", lambda V, F: (np.where(np.arange(V.size).reshape(V.shape) == 7, np.inf, V), F), "non-finite"),
    ("index past the end", lambda V, F: (V, np.where(np.arange(F.size).reshape(F.shape) == 4, len(V), F)), "uses vertex"),
    ("negative index", lambda V, F: (V, np.where(np.arange(F.size).reshape(F.shape) == 4, -1, F)), "uses vertex"),
    ("float indices", lambda V, F: (V, F.astype(np.float64)), "integer"),
    ("no triangles", lambda V, F: (V, F[:0]), "no triangles"),
    ("strings", lambda V, F: (np.array([["a", "b", "c"]]), F), "numbers"),
    ("not an array", lambda V, F: ("V", F), "must hold numbers"),
], ids=lambda c: c[0])
def test_bad_arrays_raise_input_error(case):
    _, make, message = case
    m = sample()
    V, F = make(m.V, m.F)
    for call in (lambda: slitmap.map(V, F), lambda: slitmap.atlas(V, F, size=64), lambda: slitmap.quad(V, F, quads=50),
                 lambda: slitmap.cage(V, F, quads=50)):
        with pytest.raises(slitmap.InputError, match=re.escape(message)):
            call()


def test_bad_options_raise_input_error(tmp_path):
    m = sample()
    for call, message in [
        (lambda: slitmap.map(m.V, m.F, domain="square"), "domain"),
        (lambda: slitmap.map(m.V, m.F, outer="near"), "outer"),
        (lambda: slitmap.map(m.V, m.F, outer=9), ""),
        (lambda: slitmap.map(m.V, m.F, solver="lu"), "--solver"),
        (lambda: slitmap.atlas(m.V, m.F, size=8), "size"),
        (lambda: slitmap.atlas(m.V, m.F, bake=("colour",)), "unknown bake"),
        (lambda: slitmap.atlas(m.V, m.F, uv=m.uv[:10]), "expected"),
        (lambda: slitmap.atlas(m.V, m.F, texture=np.zeros((4, 4))), "texture"),
        (lambda: slitmap.cage(m.V, m.F, displacement="sideways"), "displacement-mode"),
        (lambda: slitmap.export_gltf(m.V, m.F, str(tmp_path / "x.png")), "glb"),
        (lambda: slitmap.read(str(tmp_path / "missing.obj")), "missing.obj"),
    ]:
        with pytest.raises(slitmap.InputError, match=message):
            call()
    assert not (tmp_path / "x.png").exists()


def test_input_error_is_a_value_error():
    assert issubclass(slitmap.InputError, ValueError)


def test_atlas_quad_cage_and_export(tmp_path):
    m = sample()
    texture = np.zeros((32, 32, 3), np.uint8)
    texture[..., 0] = 255  # pure red, sRGB-encoded
    a = slitmap.atlas(m.V, m.F, uv=m.uv, texture=texture, size=128, bake=("color", "normal", "position"))
    assert a.images["color"].shape == (a.height, a.width, 3)
    assert a.images["color"].dtype == np.float32
    covered = a.images["color"][..., 0] > 0.5
    assert covered.mean() > 0.95  # the chart fills the image with the texture's red
    assert np.allclose(a.images["color"][covered][:, 1:], 0, atol=1e-3)
    assert a.uv.shape == (len(m.F), 3, 2)
    assert a.report["atlas"]["flipped_uv"] == 0
    q = slitmap.quad(m.V, m.F, quads=400)
    assert q.quads.shape[1] == 4 and q.quads.max() < len(q.points)
    assert q.report["quad"]["flipped"] == 0
    c = slitmap.cage(m.V, m.F, quads=200, displacement="normal", size=128)
    assert c.displacement.shape[2] == 1 and c.uv.shape == (len(c.quads), 4, 2)
    d = c.report["cage"]["displacement"]
    assert d["displaced"]["rms"] < d["limit_only"]["rms"]
    rep = slitmap.export_gltf(m.V, m.F, str(tmp_path / "m.glb"), uv=m.uv, texture=texture, size=128)
    assert (tmp_path / "m.glb").stat().st_size == rep["gltf"]["bytes"]


def signed_uv_areas(uv):
    """Per triangle, the signed area of its corner UVs (each face's U is continuous as given:
    a face across the periodic seam has U past 1 or below 0, never split by the wrap)."""
    d1, d2 = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
    return 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


def check_on_callers_faces(V, F, r, name, flat_fans=False):
    """r (map or atlas) on the caller's F: uv per input face, flip-free, and the index maps.
    flat_fans: the map's domain has no pole bands, so a puncture's fan lies flat on its loop."""
    assert r.uv.shape == (len(F), 3, 2), name
    assert r.mapped.shape == (len(F),) and r.mapped.all(), (name, int((~r.mapped).sum()))
    assert np.isfinite(r.uv).all(), name
    area = signed_uv_areas(r.uv)
    if flat_fans:
        assert (area >= 0).all() and (area == 0).sum() <= 40, (name, int((area < 0).sum()), int((area == 0).sum()))
    else:
        assert (area > 0).all(), (name, int((area <= 0).sum()))
    # The tool's own mesh: every face from an input face, every vertex at its input vertex.
    assert r.face_map.shape == (len(r.F),) and r.vertex_map.shape == (len(r.V),)
    assert r.face_map.min() >= 0 and r.face_map.max() < len(F), name
    assert set(r.face_map.tolist()) == set(range(len(F))), name  # every input face is there
    made = r.vertex_map < 0  # midpoints of split edges
    assert np.array_equal(r.V[~made], V[r.vertex_map[~made]]), name
    # An output face's input corners are corners of the input face it came from.
    for f in range(0, len(r.F), max(1, len(r.F) // 2000)):
        ins = set(F[r.face_map[f]].tolist())
        for v in r.F[f]:
            assert r.vertex_map[v] < 0 or r.vertex_map[v] in ins, (name, f)


def closed_and_disk_meshes():
    out = [("sphere", *sphere_arrays())]
    if CORPUS_MESHES:
        for rel in ("ycb_banana/textured_simple_reoriented.obj", "igea.ply"):
            m = slitmap.read(str(CORPUS / rel))
            out.append((rel, m.V, m.F))
    return out


def sphere_arrays():
    path = pathlib.Path(os.environ.get("TMPDIR", "/tmp")) / f"slitmap_py_sphere_{os.getpid()}.obj"
    subprocess.run([CLI, "generate", "sphere", "-o", str(path)], check=True, stdout=subprocess.DEVNULL)
    try:
        m = slitmap.read(str(path))
    finally:
        path.unlink(missing_ok=True)
    return m.V, m.F


def test_closed_models_keep_every_face_with_uvs_on_the_callers_mesh():
    # A watertight model is punctured twice for the map; the result keeps every face: uv for
    # the caller's F, flip-free after the periodic unwrap, and the tool's own mesh watertight
    # (every edge shared by two faces) with at least the input's triangles.
    for name, V, F in closed_and_disk_meshes():
        a = slitmap.atlas(V, F, size=256, bake=("checker",), samples=1)
        check_on_callers_faces(V, F, a, name)
        assert len(a.F) >= len(F), name
        edges = np.sort(np.concatenate([a.F[:, [0, 1]], a.F[:, [1, 2]], a.F[:, [2, 0]]]), axis=1)
        # weld equal positions first (the asset keeps slitmap's own vertex copies at cuts)
        _, weld = np.unique(a.V, axis=0, return_inverse=True)
        e = np.sort(weld.reshape(-1)[edges], axis=1)
        _, counts = np.unique(e, axis=0, return_counts=True)
        assert (counts == 2).all(), (name, int((counts != 2).sum()))
        assert a.report["atlas"]["restored_pole_faces"] > 0, name
        check_on_callers_faces(V, F, slitmap.map(V, F), name, flat_fans=True)


def test_split_faces_keep_their_corners_uvs():
    # The sample's edges at the boundary are split for the map; the atlas puts the split
    # vertices on their edges and merges the halves back: the tool's own mesh has the input's
    # faces, and on the caller's faces the UVs are those of the same corners there.
    m = sample()
    a = slitmap.atlas(m.V, m.F, size=128, bake=("checker",), samples=1)
    check_on_callers_faces(m.V, m.F, a, "face_shell")
    assert any(x["kind"] == "delaunay_split" for x in a.report["modifications"])
    assert a.report["atlas"]["merged_split_faces"] > 0
    assert len(a.F) == len(m.F) and (a.vertex_map >= 0).all()
    own = slitmap.atlas(m.V, m.F, size=128, bake=("checker",), samples=1, mesh="own")
    assert own.uv.shape == (len(own.F), 3, 2)
    for f in range(len(own.F)):
        t = own.face_map[f]
        for k, v in enumerate(own.F[f]):
            iv = own.vertex_map[v]
            if iv >= 0:
                j = list(m.F[t]).index(iv)
                d = own.uv[f, k] - a.uv[t, j]
                d[0] -= round(d[0])
                assert np.abs(d).max() <= 1e-12, (f, k)
    with pytest.raises(slitmap.InputError, match="mesh"):
        slitmap.atlas(m.V, m.F, size=64, mesh="mine")


def test_gil_is_released_during_a_map():
    # A 200k-triangle sheet maps for a second or more; a Python thread keeps running meanwhile.
    path = pathlib.Path(os.environ.get("TMPDIR", "/tmp")) / f"slitmap_py_sheet_{os.getpid()}.obj"
    subprocess.run([CLI, "generate", "sheet", "-o", str(path), "--faces", "200000"], check=True, stdout=subprocess.DEVNULL)
    try:
        m = slitmap.read(str(path))
        done, ticks = threading.Event(), [0]

        def work():
            slitmap.map(m.V, m.F)
            done.set()

        t = threading.Thread(target=work)
        t0 = time.perf_counter()
        t.start()
        while not done.is_set():
            ticks[0] += 1
            time.sleep(0.001)
        t.join()
        elapsed = time.perf_counter() - t0
        assert elapsed > 0.3
        assert ticks[0] > 0.3 * elapsed / 0.0011  # the main thread ran throughout (GIL free)
    finally:
        path.unlink(missing_ok=True)
