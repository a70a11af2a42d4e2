#!/usr/bin/env bash
# One check per item: every command refuses what it cannot trust. A refusal is one
# line on stderr, the documented exit code, no output and no temporary file left, an existing
# output and the input untouched.
set -u
here=$(cd "$(dirname "$0")" && pwd)
bin=$1; data=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
tr -d '\r' <"$data/paper-unit.procedure.csv" >p.csv
tr -d '\r' <"$data/paper-unit.tracking.csv" >t.csv
"$bin" calibrate p.csv -o cal.json -q
pass=0; fail=0
ok() { echo "ok   $1"; pass=$((pass + 1)); }
bad() { echo "FAIL $1"; fail=$((fail + 1)); }
no_temps() { [[ -z $(find . -name '.*.tmp*' -print -quit) ]]; }

# refused NAME CODE WORDS -- COMMAND...: exit CODE, one stderr line holding WORDS, no temp file.
refused() {
  local name=$1 code=$2 words=$3; shift 4
  "$@" >out.txt 2>err.txt; local rc=$?
  local lines; lines=$(wc -l <err.txt)
  if [[ $rc -eq $code && $lines -eq 1 ]] && grep -qF -- "$words" err.txt && no_temps; then
    ok "$name: $(cat err.txt)"
  else
    bad "$name: exit $rc (want $code), $lines lines: $(head -c 600 err.txt)"
  fi
}
same() { cmp -s "$1" "$2"; }

# --- item 1: two outputs, one fails: neither is written ------------------------------------
mkdir adir; echo '{"old": 1}' >ok.json; cp ok.json ok.keep
refused "item1 calibrate --report DIR" 2 "is a directory" -- "$bin" calibrate p.csv -o ok.json --report adir
same ok.json ok.keep && ok "item1 calibrate: the other output kept" || bad "item1 calibrate: ok.json replaced"
echo old >sim.csv; cp sim.csv sim.keep
refused "item1 simulate --truth DIR" 2 "is a directory" -- "$bin" simulate -o sim.csv --truth adir
same sim.csv sim.keep && ok "item1 simulate: the other output kept" || bad "item1 simulate: sim.csv replaced"
echo old >pos.csv; cp pos.csv pos.keep
refused "item1 track --report DIR" 2 "is a directory" -- "$bin" track t.csv --calibration cal.json -o pos.csv --report adir
same pos.csv pos.keep && ok "item1 track: the other output kept" || bad "item1 track: pos.csv replaced"

# --- item 2: an output that is an input ---------------------------------------------------
cp p.csv p.keep
refused "item2 calibrate -o INPUT" 2 "would overwrite the input" -- "$bin" calibrate p.csv -o p.csv
same p.csv p.keep && ok "item2 calibrate: input untouched" || bad "item2 calibrate: input modified"
refused "item2 survey -o INPUT" 2 "would overwrite the input" -- "$bin" survey p.csv -o ./p.csv
ln -s p.csv link.csv
refused "item2 survey -o LINK-TO-INPUT" 2 "would overwrite the input" -- "$bin" survey p.csv -o link.csv
refused "item2 segment -o INPUT" 2 "would overwrite the input" -- "$bin" segment p.csv -o p.csv --plan roll:24
refused "item2 calibrate -o X --report X" 2 "named twice" -- "$bin" calibrate p.csv -o same.out --report same.out
same p.csv p.keep && ok "item2: input untouched throughout" || bad "item2: input modified"

# --- item 3: absurd single readings; the solver never speaks ------------------------------
sed '5s/^\([^,]*,[^,]*,[^,]*\),[^,]*/\1,-4e165/' p.csv >huge.csv
refused "item3 a reading of -4e165 (paper)" 2 "huge.csv:5:" -- "$bin" calibrate huge.csv -o x.json --method paper
awk -F, -v OFS=, '!/^#/ && NR > 3 && !done && $1 == "static" { $8 = "2147483648"; done = 1 } { print }' \
  "$data/sap6/HC.procedure.csv" >hc.csv
refused "item3 mag1_x = 2147483648 in a real recording" 2 "value '2147483648'" -- "$bin" calibrate hc.csv -o x.json

# --- item 4: survey and track check their recordings --------------------------------------
awk -F, -v OFS=, 'NR > 1 { $2 *= 0.00980665; $3 *= 0.00980665; $4 *= 0.00980665 } { print }' t.csv >ms2.csv
refused "item4 track, accelerometer in m/s²" 2 "looks like m/s²" -- "$bin" track ms2.csv --calibration cal.json -o x.csv
awk -F, -v OFS=, 'NR > 1 { for (i = 5; i <= 10; ++i) $i /= 1000 } { print }' t.csv >ut.csv
refused "item4 track, magnetometers in µT" 2 "looks like µT" -- "$bin" track ut.csv --calibration cal.json -o x.csv
sed '3s/^\([^,]*\),[^,]*/\1,1e308/' t.csv >e308.csv
refused "item4 survey, a reading of 1e308" 2 "e308.csv:3:" -- "$bin" survey e308.csv --calibration cal.json -o x.csv
refused "item4 track, a reading of 1e308" 2 "e308.csv:3:" -- "$bin" track e308.csv --calibration cal.json -o x.csv

# --- item 5: the calibration JSON validated, errors name the file and the key -------------
py=/usr/bin/python3
edit() { $py - "$@" <<'PY'
import json, sys
c = json.load(open("cal.json")); exec(sys.argv[2]); json.dump(c, open(sys.argv[1], "w"))
PY
}
edit ut.json 'c["sensors"]["mag1"]["unit"] = "uT"'
refused "item5 unit uT" 2 "ut.json: sensors.mag1.unit: unit 'uT' is not mg or nT" -- "$bin" survey p.csv --calibration ut.json -o x.csv
edit big.json 'c["sensors"]["mag1"]["misalignment_deg"]["roll"] = 1e308'
refused "item5 a misalignment of 1e308" 2 "sensors.mag1.misalignment_deg" -- "$bin" export big.json --format c-header -o x.h
edit neg.json 'c["sensors"]["acc"]["sigma_deg"]["roll"] = -1; del c["sensors"]["acc"]["covariance"]'
refused "item5 a negative σ" 2 "sensors.acc.sigma_deg" -- "$bin" export neg.json --format json -o x.json
edit nooff.json 'del c["sensors"]["mag2"]["offset"]'
refused "item5 a missing key, named" 2 "sensors.mag2.offset: missing" -- "$bin" survey p.csv --calibration nooff.json -o x.csv
edit rr.json 'c["roll_reference"] = 720'
refused "item5 roll_reference 720 blames the JSON" 2 "rr.json: roll_reference" -- "$bin" survey p.csv --calibration rr.json -o x.csv
edit notriad.json 'del c["sensors"]["mag2"]'
refused "item5 a missing triad names the JSON" 2 "notriad.json: has no triad 'mag2'" -- "$bin" survey p.csv --calibration notriad.json -o x.csv

# --- item 6: the C header cannot be made invalid C ----------------------------------------
"$bin" export cal.json --format c-header -o hostile.h --unit $'x */ #error injected\n/*' 2>err.txt
printf '#include "hostile.h"\nint main(void) { return HDDCAL_ACC_CT[0][0] > 2.0; }\n' >h.c
if cc -std=c99 -Wall -Wextra -Werror -I. h.c -o h && ./h; then ok "item6 a hostile --unit stays in the comment, the header compiles"; else bad "item6 hostile --unit"; fi
edit dash.json 'c["sensors"]["mag-1 x"] = c["sensors"].pop("mag1")'
refused "item6 triad name 'mag-1 x'" 2 "must be an identifier" -- "$bin" export dash.json --format c-header -o x.h
edit clash.json 'c["sensors"]["MAG1"] = c["sensors"]["mag2"]; del c["sensors"]["mag2"]'
refused "item6 MAG1 beside mag1" 2 "differ only in case" -- "$bin" export clash.json --format c-header -o x.h

# --- item 7: readable messages ------------------------------------------------------------
sed '1s/mag1_x/mag99999999999999_x/' p.csv >digits.csv
refused "item7 header mag99999999999999_x" 2 "at most 4 digits" -- "$bin" calibrate digits.csv -o x.json
$py -c "import sys; l = open('p.csv').read().split('\n'); f = l[4].split(','); f[4] = 'x' * 1000000; l[4] = ','.join(f); open('wide.csv', 'w').write('\n'.join(l))"
refused "item7 a 1 MB field (a line beyond 64 KiB)" 2 "wide.csv:5: a line longer than 65536 bytes" -- "$bin" calibrate wide.csv -o x.json
[[ $(wc -c <err.txt) -lt 300 ]] && ok "item7 the 1 MB field is cut ($(wc -c <err.txt) bytes)" || bad "item7 the 1 MB field is echoed"
refused "item7 montecarlo --runs 0" 64 "--runs: must be a whole number ≥ 1, found '0'" -- "$bin" montecarlo --runs 0
refused "item7 demo --epochs 0" 64 "--epochs: must be a whole number ≥ 1" -- "$bin" demo --epochs 0
refused "item7 montecarlo --gravity 0" 64 "--gravity: must be a positive number" -- "$bin" montecarlo --gravity 0
sed '5s/^roll,[0-9]*,/roll,1000001,/' p.csv >step.csv
refused "item7 step 1000001" 2 "step must be an integer from 0 to 1000000" -- "$bin" calibrate step.csv -o x.json

# --- item 8: montecarlo counts failed runs ------------------------------------------------
refused "item8 every run fails" 3 "every one of the 5 runs of ml failed" -- "$bin" montecarlo --runs 5 --roll-steps 2 -o mc.json
[[ ! -e mc.json ]] && ok "item8 no table written when every run failed" || bad "item8 a table of zeros written"
grep -q "runs failed" out.txt && ok "item8 the table says so" || bad "item8 the table hides the failures"
"$bin" montecarlo --runs 3 -o mc.json >/dev/null && $py -c "import json; j = json.load(open('mc.json')); assert j['failures'] == {'ml': 0, 'paper': 0}, j['failures']" \
  && ok "item8 the JSON counts failures" || bad "item8 no failure count in the JSON"

# --- item 9: SIGINT: no partial output, no temp file, the old output kept, exit 130 -------
source "$here/signals.sh"
interrupt() {  # name, seconds or the file it reads, command...: SIGINT after the delay, or once it reads the file
  local name=$1 delay=$2; shift 2
  "$@" >/dev/null 2>err.txt & local pid=$!
  if [[ -e $delay ]]; then signal_when_open "$delay" INT $pid; else sleep "$delay"; kill -INT $pid; fi
  wait $pid; local rc=$?
  if [[ $rc -eq 130 ]] && no_temps; then ok "$name: exit 130, $(cat err.txt)"; else bad "$name: exit $rc, $(cat err.txt)"; fi
}
echo '{"old": 1}' >mc.json; cp mc.json mc.keep
interrupt "item9 montecarlo" 1 "$bin" montecarlo --runs 1000000 -o mc.json
same mc.json mc.keep && ok "item9 montecarlo: the old output kept" || bad "item9 montecarlo: the old output replaced"
"$bin" simulate -o s.csv --log big.log --log-rate 5000 >/dev/null  # ~110 MB: ~1 s to segment
echo old >seg.csv; cp seg.csv seg.keep
interrupt "item9 segment" big.log "$bin" segment big.log -o seg.csv --plan roll:24,azimuth:24
same seg.csv seg.keep && ok "item9 segment: the old output kept" || bad "item9 segment: the old output replaced"
rm -f big.log
interrupt "item9 simulate --log" 0.5 "$bin" simulate -o s2.csv --log big2.log --log-rate 10000
[[ ! -e s2.csv && ! -e big2.log ]] && ok "item9 simulate: no output" || bad "item9 simulate: output left"

# --- item 10: reads bounded --------------------------------------------------------------
refused "item10 calibrate /dev/zero" 2 "not a regular file" -- timeout 5 "$bin" calibrate /dev/zero -o x.json
refused "item10 segment /dev/zero" 2 "not a regular file" -- timeout 5 "$bin" segment /dev/zero -o x.csv --plan roll:1

# --- item 11: segment refuses a 5 Hz log and a marked step that gives no interval ---------
"$bin" simulate -o s.csv --log slow.log --log-rate 5 >/dev/null
refused "item11 a 5 Hz log" 2 "fewer than 5 samples" -- "$bin" segment slow.log -o x.csv --plan roll:24,azimuth:24
"$bin" simulate -o s.csv --log m.log >/dev/null
# Cut the 10th roll dwell to 0.3 s (a step that never settled).
$py - m.log cut.log <<'PY'
import sys
rows = open(sys.argv[1]).read().splitlines()
out, run, prev, kept = [rows[0]], 0, "", 0
for r in rows[1:]:
    label = r.split(",")[1]
    if label and label != prev: run += 1; kept = 0
    prev = label
    if label == "roll" and run == 10:
        kept += 1
        if kept > 30: r = r.split(",", 2); r[1] = ""; r = ",".join(r)
    out.append(r)
open(sys.argv[2], "w").write("\n".join(out) + "\n")
PY
refused "item11 a marked step without a static interval" 2 "give no static interval" -- "$bin" segment cut.log -o x.csv --marker-column label

# --- item 12: options validated -----------------------------------------------------------
refused "item12 simulate --acc-noise -1" 64 "--acc-noise: must be a number ≥ 0" -- "$bin" simulate -o x.csv --acc-noise -1
refused "item12 simulate --gravity -1" 64 "--gravity: must be a positive number" -- "$bin" simulate -o x.csv --gravity -1
refused "item12 survey --reference nan,nan" 64 "--reference" -- "$bin" survey p.csv -o x.csv --reference nan,nan
refused "item12 track --coil-noise -1" 64 "--coil-noise: must be a positive number" -- "$bin" track t.csv -o x.csv --coil-noise -1
refused "item12 survey --max-field-error -1" 64 "--max-field-error: must be a number ≥ 0" -- "$bin" survey p.csv -o x.csv --max-field-error -1
refused "item12 export --date yesterday" 64 "--date: must be a date YYYY-MM-DD" -- "$bin" export cal.json -o x.h --date yesterday
refused "item12 --method paper --acc-sigma" 64 "--acc-sigma does nothing with --method paper" -- "$bin" calibrate p.csv -o x.json --method paper --acc-sigma 1
refused "item12 --plan with --marker-column" 64 "excludes" -- "$bin" segment m.log -o x.csv --plan roll:24 --marker-column label
echo old >mode.json; chmod 600 mode.json
"$bin" calibrate p.csv -o mode.json -q
[[ $(stat -c %a mode.json) == 600 ]] && ok "item12 a 600 output stays 600" || bad "item12 mode changed to $(stat -c %a mode.json)"
echo old >target.json; ln -s target.json out-link.json
"$bin" calibrate p.csv -o out-link.json -q
[[ -L out-link.json ]] && grep -q hddcal.calibration target.json && ok "item12 a symlink kept, written through" || bad "item12 symlink replaced"
echo old >ro.json; chmod 444 ro.json
refused "item12 a read-only output" 2 "read-only" -- "$bin" calibrate p.csv -o ro.json
grep -q old ro.json && ok "item12 the read-only file untouched" || bad "item12 the read-only file replaced"

echo "$pass passed, $fail failed"
((fail == 0))
