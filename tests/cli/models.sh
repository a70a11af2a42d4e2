#!/usr/bin/env bash
# The tool models shipped by name: `hddcal models` lists the ISCWSA Rev5 model and the 13
# fixed-rig MWD sheets of the OWSG Set A (Rev 5.1, prefixes A001Mc–A013Mc); a model written
# with `models NAME -o` and read back as a file gives the path `--model NAME` gives (a round
# trip); a misspelt name gets one line with the nearest name, a non-zero exit and no output.
set -eu
bin=$1; data=$2
source "$(dirname "$0")/lib.sh"
"$bin" models > "$tmp/list.txt"
n=$(awk 'NR > 1' "$tmp/list.txt" | wc -l)
check "14 models listed (got $n)" test "$n" = 14
for p in A001Mc A005Mc A013Mc; do check "prefix $p listed" grep -q " $p " "$tmp/list.txt"; done
check "Set A revision 5.1" grep -q "^MWD+IFR1 .* 5.1 " "$tmp/list.txt"
"$bin" models MWD+IFR1 -o "$tmp/ifr1.csv" > /dev/null
st=$data/hdd/crossing.stations.csv; ref=$data/hdd/reference.json
"$bin" path "$st" --model MWD+IFR1 --reference "$ref" -o "$tmp/by-name.csv" > /dev/null
# The written table has no header block: its tortuosity and revision come from no sheet, so
# the header is given as the sheet has it (1°/100 ft, Rev 5.1).
printf '{"Short Name": "MWD+IFR1", "Revision No": 5.1, "Default Tortuosity (rad/m)": 0.000572615}\n' > "$tmp/ifr1.model-info.json"
"$bin" path "$st" --model "$tmp/ifr1.csv" --reference "$ref" -o "$tmp/by-file.csv" > /dev/null
if /usr/bin/python3 - "$tmp/by-name.csv" "$tmp/by-file.csv" <<'PY'
import csv, sys
a, b = (list(csv.DictReader(open(p))) for p in sys.argv[1:3])
assert len(a) == len(b) and len(a) > 100
worst = max(abs(float(x[k]) - float(y[k])) / (1e-9 + abs(float(x[k])))
            for x, y in zip(a, b) for k in x if k.endswith("_m2"))
print(f"by name against by file: worst relative difference {worst:.2e}")
assert worst < 1e-6
PY
then ok "by name = written and read back"; else ko "by name = written and read back"; fi
if "$bin" path "$st" --model MWD+IFR --reference "$ref" -o "$tmp/bad.csv" 2> "$tmp/err.txt"; then ko "a misspelt model accepted"; else ok; fi
cat "$tmp/err.txt"
check "one line" test "$(wc -l < "$tmp/err.txt")" = 1
check "the nearest named" grep -q "did you mean MWD+IFR1" "$tmp/err.txt"
check "no output" test ! -e "$tmp/bad.csv"
finish
