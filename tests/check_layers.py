"""The layers hold: a file of one layer (include/hddcal/LAYER/, src/LAYER/) includes hddcal
headers of its own layer or of layers below it only, another layer's private headers only where
they are declared shared, and the umbrella header reaches every public header
(docs/architecture.md)."""
import pathlib
import re
import sys

LAYERS = ["core", "io", "procedure", "estimation", "records", "navigation", "job", "simulation", "output"]
root = pathlib.Path(sys.argv[1])
include = re.compile(r'#include\s+[<"](?:hddcal/)?(' + "|".join(LAYERS) + r')/')
bad, checked = [], 0
for base in (root / "include" / "hddcal", root / "src"):
    for layer in LAYERS:
        for f in sorted((base / layer).rglob("*.[ch]pp")):
            checked += 1
            for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
                m = include.match(line.strip())
                if m and LAYERS.index(m.group(1)) > LAYERS.index(layer):
                    bad.append(f"{f.relative_to(root)}:{n}: layer {layer} includes {m.group(1)}: {line.strip()}")
# The umbrella header reaches every public header.
umbrella = (root / "include" / "hddcal" / "hddcal.hpp").read_text(encoding="utf-8")
for h in sorted((root / "include" / "hddcal").rglob("*.hpp")):
    name = str(h.relative_to(root / "include"))
    if name != "hddcal/hddcal.hpp" and f'#include "{name}"' not in umbrella:
        bad.append(f"include/hddcal/hddcal.hpp: does not include {name}")
# A private header (src/LAYER/*.hpp) is its layer's own: never used below it, and above it only
# where it says so in its first line ("// Internal, shared with the layers above (who, why)": a
# driver or helper whose types (Ceres, nlohmann) must stay out of the public headers). Anything
# else another layer needs goes through the public headers.
SHARED = "// Internal, shared with the layers above"
private = re.compile(r'#include\s+"((' + "|".join(LAYERS) + r')/[^"]+\.hpp)"')
for layer in LAYERS:
    for f in sorted((root / "src" / layer).rglob("*.[ch]pp")):
        for n, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
            m = private.match(line.strip())
            if not m or m.group(2) == layer:
                continue
            where = f"{f.relative_to(root)}:{n}: layer {layer}"
            if LAYERS.index(m.group(2)) > LAYERS.index(layer):
                bad.append(f"{where} uses a private header of {m.group(2)}, a layer above: {line.strip()}")
            elif not (root / "src" / m.group(1)).read_text(encoding="utf-8").startswith(SHARED):
                bad.append(f"{where} uses {m.group(2)}'s private {m.group(1)} (not declared shared): {line.strip()}")
print("\n".join(bad))
print(f"{checked} files checked")
print(f"{checked - len(set(b.split(':')[0] for b in bad))} passed, {len(set(b.split(':')[0] for b in bad))} failed")
sys.exit(1 if bad else 0)
