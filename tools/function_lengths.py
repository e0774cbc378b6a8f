#!/usr/bin/env python3
"""Lists the longest functions (lines from signature to closing brace) of the given source
folders: function_lengths.py [--max N] DIR...; exits 1 if any is longer than N."""
import pathlib, re, sys

args = sys.argv[1:]
limit = None
if args[:1] == ["--max"]:
    limit, args = int(args[1]), args[2:]
res = []
for d in args:
    for f in sorted(pathlib.Path(d).glob("*.cpp")):
        lines = f.read_text().split("\n")
        i = 0
        while i < len(lines):
            l = lines[i]
            if re.match(r"^\s*[A-Za-z].*\)\s*(const)?\s*\{\s*$", l) and not re.match(
                    r"^(if|for|while|switch|namespace|struct|class|enum|else|do)\b", l.strip()):
                # the signature may start on earlier lines
                first = i
                while first > 0 and lines[first - 1].strip() and not lines[first - 1].strip().endswith((";", "}", "{")) \
                        and not lines[first - 1].lstrip().startswith("//"):
                    first -= 1
                depth, j = 0, i
                while j < len(lines):
                    depth += lines[j].count("{") - lines[j].count("}")
                    if depth == 0 and j > i:
                        break
                    j += 1
                res.append((j - first + 1, f"{f}:{first + 1}", lines[first].strip()[:70]))
                i = j
            i += 1
res.sort(reverse=True)
for n, where, sig in res[:12]:
    print(f"{n:4d}  {where}  {sig}")
if limit is not None:
    over = [r for r in res if r[0] > limit]
    print(f"function_lengths: {len(res)} functions, {len(over)} over {limit} lines")
    sys.exit(1 if over else 0)
