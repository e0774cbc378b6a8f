"""The Blender add-on headless (Debian's Blender 3.4 on the same python3 as the module): its
zip installed and enabled through Blender's preferences, "Slit Map Bake" on a corpus scan in
Edit mode, a .blend and a GLB saved by Blender's own exporter (tests/blender/addon_check.py);
here the GLB passes the Khronos validator and its UVs, read back, are the CLI's atlas UVs.
Skipped (said) when blender is not on PATH or the corpus is absent."""
import os
import pathlib
import re
import shutil
import subprocess

import numpy as np
import pytest

import slitmap

ROOT = pathlib.Path(os.environ.get("SLITMAP_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("SLITMAP_CLI", str(ROOT / "build" / "slitmap"))
CORPUS = pathlib.Path(os.environ.get("SLITMAP_CORPUS_DIR", ROOT / ".." / "shared" / "meshes"))
SCAN = CORPUS / "laurana50k_vcolor.ply"
CLOSED = CORPUS / "ycb_banana" / "textured_simple_reoriented.obj"  # watertight, textured


def run_addon(tmp_path, scan):
    """The add-on in headless Blender on scan: (stdout, its UV figures)."""
    zip_path = tmp_path / "slitmap_addon.zip"
    if not zip_path.exists():
        subprocess.run(["bash", str(ROOT / "tools/blender/make_addon_zip.sh"), str(zip_path)], check=True)
    env = dict(os.environ, HOME=str(tmp_path))  # Blender's user add-on folder inside tmp_path
    out = tmp_path / scan.stem
    run = subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                          str(ROOT / "tests/blender/addon_check.py"), "--", str(zip_path), str(scan), str(out)],
                         env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    m = re.search(r"polygons (\d+), flipped (\d+), flat (\d+), unset (\d+), charts (\d+)", run.stdout)
    assert m, run.stdout[-3000:]
    return run.stdout, out, dict(zip(("polygons", "flipped", "flat", "unset", "charts"), map(int, m.groups())))


def corner_table(V, F, uv):
    """{sorted corner positions: {corner position: uv}} per triangle."""
    out = {}
    for t, tri in enumerate(F):
        keys = [(V[v].astype(np.float64) + 0.0).tobytes() for v in tri]
        out[tuple(sorted(keys))] = {k: uv[t, i] for i, k in enumerate(keys)}
    return out


@pytest.mark.skipif(shutil.which("blender") is None, reason="blender not on PATH: the add-on test is skipped")
@pytest.mark.skipif(not SCAN.exists(), reason=f"{SCAN} not present: the add-on test is skipped")
def test_addon_unwraps_bakes_and_exports_the_clis_uvs(tmp_path):
    stdout, out, uvs = run_addon(tmp_path, SCAN)
    assert "Slit Map: 512x" in stdout
    print("laurana in Blender:", uvs)
    # One chart; the only faces not the right way up are the ones the library reports flat on
    # a boundary (ears of the scan's holes: all three corners on one straight slit-map edge).
    flat = int(re.search(r"(\d+) flat on a boundary", stdout).group(1))
    assert uvs["charts"] == 1 and uvs["unset"] == 0, uvs
    assert uvs["flipped"] + uvs["flat"] <= flat and flat <= 0.001 * uvs["polygons"], (uvs, flat)
    glb = out / "scan.glb"
    assert (out / "scan.blend").stat().st_size > 0
    v = subprocess.run(["node", str(ROOT / "tools/clients/validate.mjs"), str(glb)], capture_output=True, text=True)
    assert v.returncode == 0 and '"errors":0' in v.stdout, v.stdout + v.stderr
    # The CLI's atlas of the same scan at the same size.
    subprocess.run([CLI, "atlas", str(SCAN), "-o", str(tmp_path / "cli"), "--size", "512", "--bake", "checker", "--quiet"],
                   check=True)
    cli = slitmap.read(str(tmp_path / "cli" / "atlas.obj"))
    back = slitmap.read(str(glb))
    # Blender's exporter turns its Z-up into glTF's Y-up: (x, y, z) -> (x, z, -y).
    back.V = np.stack([back.V[:, 0], -back.V[:, 2], back.V[:, 1]], axis=1)
    ref = corner_table(cli.V, cli.F, cli.uv)
    matched, worst = 0, 0.0
    for t, tri in enumerate(back.F):
        keys = [(back.V[i].astype(np.float64) + 0.0).tobytes() for i in tri]
        r = ref.get(tuple(sorted(keys)))
        if r is None:
            continue
        matched += 1
        for i, k in enumerate(keys):
            d = back.uv[t, i] - r[k]
            d[0] -= round(d[0])  # U is periodic: Blender keeps each polygon whole across the cut
            worst = max(worst, float(np.abs(d).max()))
    print(f"GLB triangles matched to the CLI's atlas: {matched} of {len(back.F)}, max UV difference {worst:.2e}")
    assert matched >= 0.99 * len(back.F)
    assert worst <= 2e-6  # float32 UVs in the GLB


@pytest.mark.skipif(shutil.which("blender") is None, reason="blender not on PATH: the add-on test is skipped")
@pytest.mark.skipif(not CLOSED.exists(), reason=f"{CLOSED} not present: the add-on test is skipped")
def test_addon_gives_every_face_of_a_closed_model_valid_uvs(tmp_path):
    # A watertight scan is punctured for the map; every one of its faces (the punctures' fans
    # too) gets its UVs from the library for that very face: none flipped, none left unset,
    # one chart.
    stdout, _, uvs = run_addon(tmp_path, CLOSED)
    print("banana in Blender:", uvs)
    assert f"{uvs['polygons']} of {uvs['polygons']} triangles mapped" in stdout, stdout[-2000:]
    assert uvs == {"polygons": uvs["polygons"], "flipped": 0, "flat": 0, "unset": 0, "charts": 1}
