#!/usr/bin/env bash
# A seeded sample of the mutation run over the job and the intersect (the whole run is
# scripts/mutations.py). The job: JOB.json mutated as a crew's slips and their neighbours go (a key
# dropped or misspelt, a number's sign flipped, scaled as feet for metres or back, a unit's
# power of ten, a file swapped for another of the job's, a coil duplicated, a control
# character), each run through `hddcal job`. The intersect: RANGING.csv's cells (a sign, feet
# for metres, a power of ten, md shifted 0.5 or 3 m), a row repeated, a column dropped, md_a and
# md_b swapped, a tie-on's number. Every outcome is one of two: a refusal (exit 2, 3 or 64, one
# line, no output) or an answer within 5σ (+5 cm) of the truth (the fused exit; B − A); never a
# crash (exit 1, a signal), never a confident wrong answer, never a partial output. The records:
# the file's bytes overwritten (below).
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
"$bin" simulate --intersect x --seed 7 --length 1100 --gap 9 > /dev/null
if /usr/bin/python3 "$here/../../scripts/mutations.py" --bin "$bin" --intersect x --runs "$count" --seed 46 > report2.txt; then
  ok "$(tail -n 1 report2.txt)"
else
  cat report2.txt
  ko "an intersect mutation crashed, answered wrong or left a partial output"
fi
# The separation and track --ranging-out on a raw intersect's files: a cell of a stations file or
# a tracking log, a tie-on's number, --md-b; exit 0 or one line, and what track wrote reads back.
"$bin" simulate --intersect r --seed 7 --length 1100 --gap 9 --raw > /dev/null
if /usr/bin/python3 "$here/../../scripts/mutations.py" --bin "$bin" --separation r --runs "$count" --seed 46 > report4.txt; then
  ok "$(tail -n 1 report4.txt)"
else
  cat report4.txt
  ko "a separation or track mutation crashed, refused in more than a line, or wrote what its reader refuses"
fi
# The records: bytes of the file overwritten; list, diff, export and a store each exit 0 or
# refuse in one line, a refusal leaves the file as it was, a reader never writes.
for i in 1 2 3; do
  "$bin" simulate -o q$i.csv --preset random --unit-seed 2 --seed $i > /dev/null
  "$bin" calibrate q$i.csv -o c$i.json --unit SN1 --records rm.sqlite --date 2026-01-0$i -q
done
/usr/bin/python3 -c "import sqlite3; c = sqlite3.connect('rm.sqlite'); c.execute('PRAGMA wal_checkpoint(TRUNCATE)'); c.close()"
"$bin" simulate -o q9.csv --preset random --unit-seed 2 --seed 9 > /dev/null
if /usr/bin/python3 "$here/../../scripts/mutations.py" --bin "$bin" --records rm.sqlite --procedure q9.csv --runs "$count" --seed 46 > report3.txt; then
  ok "$(tail -n 1 report3.txt)"
else
  cat report3.txt
  ko "a records mutation crashed, refused in more than a line, or a file was changed"
fi
finish
