#!/usr/bin/env bash
# A seeded sample of the mutation run over the job (docs/job.md; the whole run is
# scripts/mutations.py): JOB.json mutated as a crew's slips and their neighbours go (a key
# dropped or misspelt, a number's sign flipped, scaled as feet for metres or back, a unit's
# power of ten, a file swapped for another of the job's, a coil duplicated, a control
# character), each run through `hddcal job`. Every outcome is one of two: a refusal (exit 2, 3
# or 64, one line, no OUT_DIR) or an answer whose fused exit lies within 5σ (+5 cm) of the
# truth; never a crash (exit 1, a signal), never a confident wrong answer, never a partial
# OUT_DIR.
set -eu
bin=$1
count=${2:-16}
source "$(dirname "$0")/lib.sh"
cd "$tmp"
"$bin" simulate --job j --seed 31 --job-poles 1 > /dev/null
here=$(cd "$(dirname "$0")" && pwd)
if /usr/bin/python3 "$here/../../scripts/mutations.py" --bin "$bin" --job j --runs "$count" --seed 46 > report.txt; then
  ok "$(tail -n 1 report.txt)"
else
  cat report.txt
  ko "a mutation crashed, answered wrong or left a partial OUT_DIR"
fi
finish
