#!/usr/bin/env python3
"""Checks that #includes follow the stages (docs/architecture.md): a file in a stage may
include only its own stage and the stages below it. Prints every upward edge and exits 1 if
there is one. Usage: check_layers.py [REPO_ROOT]

  util < io < repair < map < atlas, quad < cage < displace < image, gltf < jobs < cli, python
  (atlas and quad are siblings: neither includes the other)
"""
import pathlib, re, sys

ALLOWED = {
    "util": set(),
    "io": {"util"},
    "repair": {"util", "io"},
    "map": {"util", "io", "repair"},
    "atlas": {"util", "io", "repair", "map"},
    "quad": {"util", "io", "repair", "map"},
    "cage": {"util", "io", "repair", "map", "quad"},
    "displace": {"util", "io", "repair", "map", "atlas", "quad", "cage"},
    "image": {"util", "io", "repair", "map", "atlas"},  # it loads the atlas's source textures (texture_set.h)
    "gltf": {"util", "io"},
    "jobs": {"util", "io", "repair", "map", "atlas", "quad", "cage", "displace", "image", "gltf"},
    "cli": {"util", "io", "repair", "map", "atlas", "quad", "cage", "displace", "image", "gltf", "jobs"},
    "python": {"util", "io", "repair", "map", "atlas", "quad", "cage", "displace", "image", "gltf", "jobs"},
}
root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
inc = re.compile(r'#include\s+"slitmap/([a-z]+)/[a-z_]+\.h"')
bad, files, edges = [], 0, 0
for base in (root / "src", root / "include" / "slitmap"):
    for f in sorted(base.rglob("*")):
        if f.suffix not in (".h", ".cpp"):
            continue
        stage = f.relative_to(base).parts[0]
        if stage not in ALLOWED:
            bad.append(f"{f.relative_to(root)}: not in a stage folder")
            continue
        files += 1
        for n, line in enumerate(f.read_text().splitlines(), 1):
            m = inc.search(line)
            if not m:
                if re.search(r'#include\s+"slitmap/[a-z_]+\.h"', line):
                    bad.append(f"{f.relative_to(root)}:{n}: include outside the stage folders: {line.strip()}")
                continue
            edges += 1
            target = m.group(1)
            if target != stage and target not in ALLOWED[stage]:
                bad.append(f"{f.relative_to(root)}:{n}: {stage} includes {target} ({line.strip()})")
for b in bad:
    print(b)
print(f"check_layers: {files} files, {edges} includes, {len(bad)} upward or misplaced")
sys.exit(1 if bad else 0)
