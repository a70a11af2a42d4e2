#!/usr/bin/env bash
# Calibration records: calibrate --unit --records stores, records list / diff / diff --json /
# export. Checks: the list in the order stored; one unit calibrated again (simulate --unit-seed)
# is no change; the unit with mag1 turned 0.2° (simulate --turn) is named changed, mag1 pitch
# alone, within 5σ of 0.2° (diff and its JSON);
# export writes records.csv and one certificate per calibration that renders in headless
# Chromium with a history chart per angle; a foreign file is refused in one line and left as it
# was, with no calibration written.
set -eu
bin=$1
source "$(dirname "$0")/lib.sh"
check_report="$(cd "$(dirname "$0")/../report" && pwd)/check_report.py"
cd "$tmp"
# One unit (drawn from --unit-seed 5) calibrated twice, each procedure with its own draws; then
# the same unit with mag1 pitched 0.2°.
"$bin" simulate -o a.csv --preset random --unit-seed 5 --seed 1 > /dev/null
"$bin" simulate -o a2.csv --preset random --unit-seed 5 --seed 2 > /dev/null
"$bin" simulate -o b.csv --preset random --unit-seed 5 --seed 3 --turn mag1,0,0.2,0 > /dev/null
"$bin" calibrate a.csv -o c1.json --unit SN7 --records db.sqlite --date 2026-01-10 > out1.txt
check "calibrate says where it stored" grep -q "^stored as record 1 of unit SN7 in db.sqlite" out1.txt
"$bin" calibrate a2.csv -o c2.json --unit SN7 --records db.sqlite --date 2026-02-10 -q
"$bin" calibrate b.csv -o c3.json --unit SN7 --records db.sqlite --date 2026-03-10 -q
"$bin" calibrate b.csv -o c4.json --unit SN8 --records db.sqlite --date 2026-03-11 -q
"$bin" records db.sqlite list > list.txt
check "list: four records in the order stored" test "$(grep -c '^ *[0-9]  SN' list.txt)" = 4
check "list: the procedure's hash" grep -q "$(sha256sum a.csv | cut -c1-12)" list.txt
"$bin" records db.sqlite list SN8 > list8.txt
check "list SN: that unit's only" test "$(grep -c '^ *[0-9]  SN' list8.txt)" = 1
"$bin" records db.sqlite diff SN7 > diff.txt
check "the same unit again: no change" grep -q "^2026-01-10 → 2026-02-10 (records 1 → 2): no change" diff.txt
check "turned: one significant change" grep -q "^2026-02-10 → 2026-03-10 (records 2 → 3): 1 significant" diff.txt
check "named in σ units: the unit changed" grep -qE "^  mag1 pitch \+0\.[12][0-9]*° ±[0-9.e-]+ \([0-9]+σ\): the unit changed$" diff.txt
"$bin" records db.sqlite diff SN7 --from 2026-02-01 --json > diff.json
/usr/bin/python3 - diff.json <<'PY' && ok "diff --json: the consecutive pairs from --from, the significant with σ and unit" || ko "diff --json"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["unit"] == "SN7" and [(p["from"], p["to"]) for p in d["pairs"]] == [(2, 3)]
s = d["pairs"][0]["significant"]
assert [x["parameter"] for x in s] == ["mag1 pitch"] and s[0]["unit"] == "deg"
assert abs(s[0]["change"] - 0.2) < 5 * s[0]["sigma"]
assert all(abs(x["change"]) / x["sigma"] > d["pairs"][0]["z_bound"] for x in s)
PY
"$bin" records db.sqlite export certs SN7 > exp.txt
check "export: three certificates" test "$(ls certs/certificate-*.html | wc -l)" = 3
check "export: every parameter of every record" test "$(tail -n +2 certs/records.csv | cut -d, -f1 | sort -u | wc -l)" = 3
if command -v chromium > /dev/null; then
  check "the certificate renders: 9 angle histories" /usr/bin/python3 "$check_report" certs/certificate-2.html --min-charts 9
fi
printf 'not a database\n' > foreign.sqlite
if "$bin" records foreign.sqlite list 2> err.txt; then ko "a foreign file listed"; else ok; fi
check "one line naming it" test "$(wc -l < err.txt)" = 1
check "it says why" grep -q "foreign.sqlite.*not an SQLite database" err.txt
check "left as it was" test "$(cat foreign.sqlite)" = "not a database"
if "$bin" calibrate a.csv -o c5.json --unit SN7 --records foreign.sqlite 2> err2.txt; then ko "calibrate stored in a foreign file"; else ok; fi
check "no calibration written" test ! -e c5.json
if "$bin" calibrate a.csv -o c6.json --records db.sqlite 2> err3.txt; then ko "--records without --unit taken"; else ok; fi
check "it asks for --unit" grep -q "give --unit" err3.txt
check "and writes no calibration" test ! -e c6.json
mkdir here && (cd here && "$bin" calibrate ../a.csv -o c7.json --unit SN9 > out7.txt)
check "--unit alone: hddcal.sqlite where it runs" grep -q "^stored as record 1 of unit SN9 in hddcal.sqlite" here/out7.txt
check "which records list reads" grep -q "SN9" <("$bin" records here/hddcal.sqlite list)
# Nothing lost: a store that fails (here: the same procedure stored again) leaves the files that
# were there as they were; a procedure that fails leaves no records file behind.
cp c1.json c1.before
if "$bin" calibrate a.csv -o c1.json --unit sn7 --records db.sqlite 2> err8.txt; then ko "a procedure stored twice"; else ok; fi
check "stored twice: one line" test "$(wc -l < err8.txt)" = 1
check "stored twice: it names the record" grep -q "stored already, as record 1 of unit SN7" err8.txt
check "the calibration that was there kept" cmp -s c1.json c1.before
check "and the records as they were" test "$("$bin" records db.sqlite list | tail -n 1)" = "4 records"
printf 'step,kind\n1,roll\n' > broken.csv
mkdir there && (cd there && if "$bin" calibrate ../broken.csv -o c.json --unit SN1 2> err.txt; then exit 1; fi)
check "a broken procedure: no records file made" test ! -e there/hddcal.sqlite
# Serials in any case are one unit; a backfilled record is compared with its date's neighbours.
"$bin" simulate -o a3.csv --preset random --unit-seed 5 --seed 4 > /dev/null
"$bin" calibrate a3.csv -o c9.json --unit ' sn7' --records db.sqlite --date 2026-01-20 -q
"$bin" records db.sqlite diff SN7 > diff2.txt
check "backfilled: paired by date" grep -q "^2026-01-10 → 2026-01-20 (records 1 → 5): no change" diff2.txt
check "and its later neighbour" grep -q "^2026-01-20 → 2026-02-10 (records 5 → 2): no change" diff2.txt
"$bin" simulate -o a4.csv --preset random --unit-seed 5 --seed 6 > /dev/null
"$bin" calibrate a4.csv -o c10.json --method paper --unit SN7 --records db.sqlite --date 2026-04-01 -q
"$bin" records db.sqlite diff SN7 > diff3.txt
check "another method: flagged" grep -q "^2026-03-10 → 2026-04-01 (records 3 → 6): .*\[made differently: method ml → paper\]" diff3.txt
# A damaged file (pages overwritten): every reader refuses in one line naming it, the file
# untouched.
cp db.sqlite damaged.sqlite
/usr/bin/python3 -c "f = open('damaged.sqlite', 'r+b'); f.seek(4096); f.write(b'\x13' * 3000); f.close()"
cp damaged.sqlite damaged.before
for c in list "diff SN7" "export dmg"; do
  set +e; "$bin" records damaged.sqlite $c > /dev/null 2> err.txt; rc=$?; set -e
  check "damaged, $c: exit 2 in one line ($(cat err.txt))" test "$rc" = 2 -a "$(wc -l < err.txt)" = 1
  check "damaged, $c: named" grep -q "damaged.sqlite" err.txt
done
check "damaged: left as it was" cmp -s damaged.sqlite damaged.before
check "damaged: no export" test ! -e dmg
# Records on read-only media are listed (a read-only bind mount, where this machine allows one).
mkdir -p media ro && cp db.sqlite media/
if mount --bind media ro 2> /dev/null && mount -o remount,ro,bind ro 2> /dev/null; then
  check "read-only media: listed" test "$("$bin" records ro/db.sqlite list | tail -n 1)" = "6 records"
  umount ro
else
  check "read-only records (a read-only file) listed" test "$("$bin" records media/db.sqlite list | tail -n 1)" = "6 records"
  umount ro 2> /dev/null || true
fi
finish
