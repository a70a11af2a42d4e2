#!/usr/bin/env bash
# One check per item of what mutation fuzzing of the commands got through. A refusal
# is one line on stderr naming the file and where, the documented exit code (2 bad input, 64
# options), no output and no temporary file left, within a few seconds and 100 MB (measured by
# GNU time where it is installed, else bounded by timeout alone). The time bound catches a
# refusal that reads on or hangs, with room for a loaded CI machine (a refusal takes 0.2–0.7 s
# alone, up to 1.4 s with the suite running beside it); it is not a speed claim.
set -u
here=$(cd "$(dirname "$0")" && pwd)
bin=$1; data=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
tr -d '\r' <"$data/paper-unit.procedure.csv" >p.csv
tr -d '\r' <"$data/paper-unit.tracking.csv" >t.csv
tr -d '\r' <"$data/paper-unit.tracklog.csv" >log.csv
"$bin" calibrate p.csv -o cal.json -q
pass=0; fail=0
ok() { echo "ok   $1"; pass=$((pass + 1)); }
bad() { echo "FAIL $1"; fail=$((fail + 1)); }
no_temps() { [[ -z $(find . -name '.*.tmp*' -print -quit) ]]; }
timer=(); [[ -x /usr/bin/time ]] && timer=(/usr/bin/time -f '%e %M' -o res.txt)
# The memory a run of the binary takes anyway (an ASan build maps ~100 MB of shadow): the
# 100 MB limit is on top of it.
base_kb=0
if [[ ${#timer[@]} -gt 0 ]]; then "${timer[@]}" "$bin" --version >/dev/null; read -r _ base_kb < <(tail -1 res.txt); fi
# A sanitizer build (that shadow) is several times slower: its runs are not timed, only bounded.
sanitized=0; [[ $base_kb -gt $((50 * 1024)) ]] && sanitized=1

# refused NAME CODE WORDS(grep -E) -- COMMAND...: exit CODE within 10 s (120 sanitized), one stderr line matching
# WORDS, no x.* output, no temp file; with GNU time also under LIMIT_S (default 3) s and 100 MB
# beyond what the binary takes to start.
refused() {
  local name=$1 code=$2 words=$3; shift 4
  rm -f x.* res.txt
  "${timer[@]}" timeout -k 1 $((sanitized ? 120 : 10)) "$@" >out.txt 2>err.txt; local rc=$?
  local lines; lines=$(wc -l <err.txt)
  local cost="" within=1
  if [[ -s res.txt ]]; then
    read -r secs kb < <(tail -1 res.txt)
    cost=" [${secs} s, $(((kb - base_kb) / 1024)) MB beyond the start]"
    /usr/bin/python3 -c "import sys; sys.exit(0 if ($sanitized or float('$secs') < ${LIMIT_S:-3}) and $kb - $base_kb < 100 * 1024 else 1)" || within=0
  fi
  if [[ $rc -eq $code && $lines -eq 1 && $within -eq 1 ]] && grep -qE -e "$words" err.txt && no_temps && ! compgen -G 'x.*' >/dev/null; then
    ok "$name: $(cat err.txt)$cost"
  else
    bad "$name: exit $rc (want $code), $lines lines$cost: $(head -c 600 err.txt)"
  fi
}
col() { head -1 "$1" | tr ',' '\n' | grep -nx "$2" | cut -d: -f1; }  # the column number of a name

# --- item 1: nothing is read before the checks; every read bounded ------------------------
ln -s /dev/zero zero.csv
refused "item1 track a link to /dev/zero" 2 "zero.csv: cannot read: not a regular file" -- "$bin" track zero.csv -o x.csv
mkfifo fifo.csv
refused "item1 track a FIFO" 2 "fifo.csv: cannot read: not a regular file" -- "$bin" track fifo.csv -o x.csv
head -c 300000000 /dev/zero | tr '\0' 'a' >long.csv
refused "item1 track 300 MB without a newline" 2 "long.csv:1: a line longer than 65536 bytes" -- "$bin" track long.csv -o x.csv
refused "item1 survey 300 MB without a newline" 2 "long.csv:1: a line longer than 65536 bytes" -- "$bin" survey long.csv -o x.csv
rm -f long.csv
# SIGTERM during a long read: exit 143 (128 + SIGTERM) at once, nothing written.
for k in $(seq 1 60); do tail -n +2 log.csv; done | awk -F, -v OFS=, -v n="$(($(wc -l <log.csv) - 1))" \
  'BEGIN { getline h < "log.csv"; print h } { $1 = sprintf("%.5f", (NR - 1) * 0.005); $2 = int((NR - 1) / 1000); print }' >big.log.csv
source "$here/signals.sh"
"$bin" track big.log.csv -o x.csv >/dev/null 2>err.txt & pid=$!
signal_when_open big.log.csv TERM $pid; wait $pid; rc=$?
[[ $rc -eq 143 && ! -e x.csv ]] && no_temps && ok "item1 SIGTERM stops a log read (exit 143)" || bad "item1 SIGTERM: exit $rc"
rm -f big.log.csv

# --- item 2: segment checks every reading, and names the line ------------------------------
"$bin" simulate -o sp.csv --log slog.csv >/dev/null
awk -F, -v OFS=, 'NR == 1 { print; next } { $3 *= 0.001; $4 *= 0.001; $5 *= 0.001; print }' slog.csv >g.csv
refused "item2 segment, accelerometer in g" 2 "g.csv:2:[0-9]+: accelerometer 'acc' samples .*it looks like g" -- "$bin" segment g.csv -o x.csv --marker-column label
awk -F, -v OFS=, 'NR == 1 { print; next } { $6 *= 1000; $7 *= 1000; $8 *= 1000; print }' slog.csv >k.csv
refused "item2 segment, a magnetometer ×1000" 2 "k.csv:2:[0-9]+: magnetometer 'mag1' samples have a median" -- "$bin" segment k.csv -o x.csv --marker-column label
awk -F, -v OFS=, 'NR == 1 { print; next } { t = $3; $3 = $6; $6 = t; print }' slog.csv >sw.csv
refused "item2 segment, acc_x and mag1_x swapped" 2 "sw.csv:[0-9]+:[0-9]+: acc reading" -- "$bin" segment sw.csv -o x.csv --marker-column label
sed '1s/acc_x/tmp_/; 1s/mag1_x/acc_x/; 1s/tmp_/mag1_x/' slog.csv >swh.csv
refused "item2 segment, acc_x and mag1_x names swapped" 2 "swh.csv:[0-9]+:[0-9]+: acc reading" -- "$bin" segment swh.csv -o x.csv --marker-column label
for v in -1e308 1e30; do
  awk -F, -v OFS=, -v v="$v" 'NR == 5000 { $7 = v } { print }' slog.csv >one.csv
  refused "item2 segment, one sample of $v" 2 "one.csv:5000:[0-9]+: mag1 reading" -- "$bin" segment one.csv -o x.csv --marker-column label
done
awk -F, -v OFS=, 'NR >= 5000 { $1 = sprintf("%.4f", $1 + 1e6) } { print }' slog.csv >jump.csv
refused "item2 segment, a time jump of 1e6 s" 2 "jump.csv:5000:1: time_s jumps by 1e\+06 s" -- "$bin" segment jump.csv -o x.csv --marker-column label

# --- item 3: one axis in another unit is bad input, naming the axis ------------------------
c=$(col p.csv mag1_z)
awk -F, -v OFS=, -v c="$c" 'NR == 1 || /^#/ { print; next } { $c = sprintf("%.6f", $c * 0.001); print }' p.csv >uz.csv
refused "item3 mag1_z in µT (ml)" 2 "uz.csv: mag1_z: .* steps of a turn lie beyond" -- "$bin" calibrate uz.csv -o x.json
refused "item3 mag1_z in µT (paper)" 2 "uz.csv: mag1_z: the calibration finds an offset of" -- "$bin" calibrate uz.csv -o x.json --method paper
hc=$data/sap6/HC.procedure.csv
awk -F, -v OFS=, '/^#/ { print; next } !h { for (i = 1; i <= NF; i++) if ($i == "mag1_z") c = i; h = 1; print; next }
                  { $c = sprintf("%.6f", $c * 0.001); print }' "$hc" >hcz.csv
# A calibration of a real recording, not an input check: it is refused once fitted (≤ 5 s).
LIMIT_S=5 refused "item3 mag1_z in µT (a real recording)" 2 "hcz.csv: mag1_z: the calibration finds a sensitivity of" -- "$bin" calibrate hcz.csv -o x.json

# --- item 4: the calibration JSON's σ and covariance ---------------------------------------
py=/usr/bin/python3
edit() { $py - "$@" <<'PY'
import json, sys
c = json.load(open("cal.json")); exec(sys.argv[2]); open(sys.argv[1], "w").write(json.dumps(c).replace('"NaN"', '"NaN"'))
PY
}
edit s1.json 'c["sensors"]["mag1"]["sigma_deg"]["azimuth"] = -0.5'
refused "item4 σ −0.5 beside a covariance" 2 "s1.json: sensors.mag1.sigma_deg: a standard deviation must be ≥ 0" -- "$bin" export s1.json --format json -o x.json
edit s2.json 'c["sensors"]["mag1"]["sigma_deg"]["azimuth"] = 1e308'
refused "item4 σ 1e308" 2 "s2.json: sensors.mag1.sigma_deg: a standard deviation beyond 180°" -- "$bin" report s2.json p.csv -o x.html
edit s3.json 'c["sensors"]["mag1"]["sigma_deg"]["azimuth"] = "NaN"'
refused "item4 σ \"NaN\"" 2 "s3.json: sensors.mag1.sigma_deg.azimuth: expected a number" -- "$bin" survey t.csv --calibration s3.json -o x.csv
edit s4.json 'c["sensors"]["mag1"]["sigma_deg"]["pitch"] *= 2'
refused "item4 σ not the covariance's" 2 "s4.json: sensors.mag1.sigma_deg: pitch σ .* disagrees with the covariance" -- "$bin" track t.csv --calibration s4.json -o x.csv
edit c1.json 'm = c["sensors"]["acc"]["covariance"]["matrix"]; m[0][1] += 1e-3'
refused "item4 covariance not symmetric" 2 "c1.json: sensors.acc.covariance.matrix\[1\]\[0\]: the covariance is not symmetric" -- "$bin" survey t.csv --calibration c1.json -o x.csv
edit c2.json 'm = c["sensors"]["acc"]["covariance"]["matrix"]; v = (m[0][0] * m[1][1]) ** 0.5 * 3; m[0][1] = m[1][0] = v'
refused "item4 covariance not positive semi-definite" 2 "c2.json: sensors.acc.covariance.matrix: the covariance is not positive semi-definite" -- "$bin" survey t.csv --calibration c2.json -o x.csv

# --- item 5: a number beyond a double names its key and place ------------------------------
sed '0,/"offset": \[/s/"offset": \[/"offset": [1e400, /' cal.json >j5.json
refused "item5 1e400" 2 "j5.json:[0-9]+:[0-9]+: 'offset': a number too large for a double: '1e400'" -- "$bin" survey t.csv --calibration j5.json -o x.csv

# --- item 6: every row's coil moment in a raw log -----------------------------------------
m=$(col log.csv coil_m_n)
for v in NaN inf 1e308 '' text; do
  awk -F, -v OFS=, -v c="$m" -v v="$v" 'NR == 300 { $c = v } { print }' log.csv >m6.csv
  refused "item6 coil_m_n '$v' on row 300" 2 "m6.csv:300:[0-9]+: (coil moment|a coil moment)" -- "$bin" track m6.csv -o x.csv
done

# --- item 7: bad input, not a solver failure ----------------------------------------------
m=$(col t.csv coil_m_n)
awk -F, -v OFS=, -v c="$m" 'NR == 3 { $c = "1e308" } { print }' t.csv >m7.csv
refused "item7 coil_m_n 1e308 in a half-sum recording" 2 "m7.csv:3:[0-9]+: a coil moment" -- "$bin" track m7.csv -o x.csv
refused "item7 --coil-moment nan,0,0" 64 "--coil-moment: the coil moment" -- "$bin" track t.csv -o x.csv --coil-moment nan,0,0
refused "item7 --coil-moment 1e308,0,0" 64 "--coil-moment: the coil moment" -- "$bin" track t.csv -o x.csv --coil-moment 1e308,0,0
refused "item7 --mag-positions nan" 64 "--mag-positions" -- "$bin" track t.csv -o x.csv --mag-positions nan,0,0,-0.5,0,0

# --- item 8: error-model tables -----------------------------------------------------------
w=$data/iscwsa/mwd-rev5.example-1
for v in 1e160 1.8e308; do
  sed "s/,0.004,m\/s2,/,$v,m\/s2,/" "$w.model.csv" >mag.model.csv
  refused "item8 magnitude $v" 2 "mag.model.csv:5:92: (a magnitude of $v m/s2 is beyond|magnitude: '$v' is not a finite number)" -- "$bin" path "$w.wellpath.csv" --model mag.model.csv --reference "$w.reference.json" -o x.csv
done
printf 'Code,Magnitude,Units,Prop.,Depth Formula,Inclination Formula,Azimuth Formula\nZ,1,deg,S,0,1/Cos(pi/2),0\n' >div1.model.csv
refused "item8 1/Cos(pi/2)" 2 "div1.model.csv:2:13: term Z: its inclination formula is 1.6.*e\+16" -- "$bin" path "$w.wellpath.csv" --model div1.model.csv --reference "$w.reference.json" -o x.csv
printf 'Code,Magnitude,Units,Prop.,Depth Formula,Inclination Formula,Azimuth Formula\nZ,1,deg,S,0,0,1/(AzT-AzT)\n' >div2.model.csv
refused "item8 1/(AzT-AzT)" 2 "div2.model.csv:2:15: term Z: its azimuth formula is (inf|nan)" -- "$bin" path "$w.wellpath.csv" --model div2.model.csv --reference "$w.reference.json" -o x.csv
printf 'Code,Magnitude,Units,Prop.,Depth Formula,Inclination Formula,Azimuth Formula\n"a,b",0.1,deg,S,0,1,0\n"q""x",0.1,deg,S,0,0,1\n' >q.model.csv
"$bin" path "$w.wellpath.csv" --model q.model.csv --reference "$w.reference.json" -o q.csv --per-source qs.csv >/dev/null
if $py - <<'PY'
import csv
rows = list(csv.reader(open("qs.csv")))
assert all(len(r) == 8 for r in rows), {len(r) for r in rows}
assert {r[1] for r in rows[1:]} == {"a,b", 'q"x', "TOTAL"}, {r[1] for r in rows[1:]}
PY
then ok "item8 --per-source quotes codes; a doubled quote is read as one"; else bad "item8 quoted codes"; fi

# --- item 9: messages cut to 40 characters ------------------------------------------------
long=$($py -c "print('Sin(Inc)+' * 6000 + 'Sin(Incl)')")
printf 'Code,Magnitude,Units,Prop.,Depth Formula,Inclination Formula,Azimuth Formula\nZ,1,deg,S,0,%s,0\n' "$long" >wide.model.csv
refused "item9 a 54 KB formula" 2 "wide.model.csv:2:[0-9]+: .*characters\)" -- "$bin" path "$w.wellpath.csv" --model wide.model.csv --reference "$w.reference.json" -o x.csv
[[ $(wc -c <err.txt) -lt 400 ]] && ok "item9 the formula is cut ($(wc -c <err.txt) bytes)" || bad "item9 the formula is echoed ($(wc -c <err.txt) bytes)"
refused "item9 --unit of 100 KB" 64 "the unit identity must be at most 64 characters, not 'a{40}… \(100000 characters\)'" -- "$bin" export cal.json --format c-header -o x.h --unit "$(head -c 100000 /dev/zero | tr '\0' a)"
awk -F, -v OFS=, 'NR == 1 { print; next } { $2 = ""; print }' slog.csv >nolabel.csv
refused "item9 segment's interval mismatch fits a line" 2 "found [0-9]+ static intervals, the plan has 5 steps \(from .* … .*\)" -- "$bin" segment slog.csv -o x.csv --plan roll:5
[[ $(wc -c <err.txt) -lt 300 ]] && ok "item9 the mismatch line is short ($(wc -c <err.txt) bytes)" || bad "item9 the mismatch lists every interval"
refused "item9 --tortuosity 1e308" 64 "^hddcal: --tortuosity: 1e\+308°/100 ft is beyond" -- "$bin" path "$w.wellpath.csv" --model "$w.model.csv" --reference "$w.reference.json" -o x.csv --tortuosity 1e308

# --- item 10: identifiers, references, gravity --------------------------------------------
awk -F, -v OFS=, 'NR == 3 { $1 = "NaN" } { print }' "$data/paper-unit.stations.csv" >st.csv
refused "item10 station NaN" 2 "st.csv:3:1: station 'NaN' is not a finite number" -- "$bin" survey st.csv -o x.csv
e=$(col t.csv epoch)
awk -F, -v OFS=, -v c="$e" 'NR == 3 { $c = "infinity" } { print }' t.csv >ep.csv
refused "item10 epoch infinity" 2 "ep.csv:3:[0-9]+: epoch 'infinity' is not a finite number" -- "$bin" track ep.csv -o x.csv
refused "item10 track --reference nan,65" 64 "--reference: the total field nan nT is outside" -- "$bin" track t.csv -o x.csv --reference nan,65
refused "item10 calibrate --gravity 1e-300" 64 "1e-300 mg is outside 500 to 2000 mg" -- "$bin" calibrate p.csv -o x.json --scalar on --gravity 1e-300

# SIGTERM during a long calibration (20 000 static shots, ~6 s): every solve polls the flag
# between iterations, so it stops within an iteration (0.2–0.7 s measured with the suite running
# beside it); the bound is 3 s, room for a machine loaded further (2.5 s seen with a build
# beside the suite), 10 s for a sanitizer build, whose iterations are slower. Exit 143, nothing
# written.
"$bin" simulate -o bigcal.csv --preset random --static-shots 20000 --seed 3 >/dev/null
"$bin" calibrate bigcal.csv -o x.json -q 2>err.txt & pid=$!
sleep 1.5; start=$(date +%s%N); kill -TERM $pid; wait $pid; rc=$?; ms=$((($(date +%s%N) - start) / 1000000))
[[ $rc -eq 143 && ! -e x.json && $ms -lt $((sanitized ? 10000 : 3000)) ]] && no_temps && ok "SIGTERM stops a long calibration (exit 143 after $ms ms)" ||
  bad "SIGTERM during calibrate: exit $rc after $ms ms"
rm -f bigcal.csv

# --- imperfect inputs at the joints: sizes, unused options, FIFOs --------------------------
# Sizes no simulation needs: refused at once, within a second and 100 MB.
refused "simulate --static-shots 1e8" 64 "static shots: 1e\+08 is beyond the simulator's limit of 1e\+06" -- "$bin" simulate -o x.csv --static-shots 100000000
refused "simulate --epochs 1e8" 64 "the tracking log.s samples .epochs × window × rate.: 1e\+11 is beyond" -- "$bin" simulate -o x.csv --tracking-log x.log.csv --epochs 100000000
refused "simulate --stations-per-temperature 1e7" 64 "the stations: 4e\+07 is beyond" -- "$bin" simulate --thermal x --stations-per-temperature 10000000
refused "simulate --coil-every 1e-6" 64 "the coils: [0-9.e+]+ is beyond the simulator's limit of 10000" -- "$bin" simulate --crossing x --coil-every 1e-6
# Options the mode asked for does not use: refused, as the rest of the CLI does.
refused "simulate --crossing --site" 64 "--site does nothing with --crossing" -- "$bin" simulate --crossing x --site 50,14,0 --date 2027-01-01
refused "simulate --crossing --bha" 64 "--bha does nothing with --crossing" -- "$bin" simulate --crossing x --bha x.json
refused "simulate --crossing --poles" 64 "--poles does nothing with --crossing" -- "$bin" simulate --crossing x --poles 100
refused "simulate --crossing --preset" 64 "--preset does nothing with --crossing" -- "$bin" simulate --crossing x --preset random
refused "simulate --bore --site --declination" 64 "--declination does nothing with --site" -- "$bin" simulate -o x.csv --bore x.st.csv --site 50,14,0 --date 2027-01-01 --declination 3
refused "simulate --log-rate without --log" 64 "--log-rate does nothing" -- "$bin" simulate -o x.csv --log-rate 50
refused "simulate --epochs without --tracking-log" 64 "--epochs does nothing with -o" -- "$bin" simulate -o x.csv --epochs 10
# A station's md_m that is no depth; a date that is no date, named with its option.
awk -F, -v OFS=, 'NR == 1 { print "md_m," $0; next } { print (NR == 3 ? "abc" : NR * 9.6) "," $0 }' "$data/paper-unit.stations.csv" >md1.csv
refused "survey md_m abc" 2 "md1.csv:3:1: .*md_m" -- "$bin" survey md1.csv -o x.csv
awk -F, -v OFS=, 'NR == 1 { print "md_m," $0; next } { print (NR == 3 ? "1e308" : NR * 9.6) "," $0 }' "$data/paper-unit.stations.csv" >md2.csv
refused "survey md_m 1e308" 2 "md2.csv:3:1: md_m 1e308 lies outside 0 to 100 km" -- "$bin" survey md2.csv -o x.csv
refused "reference --date 0000-01-01" 64 "^hddcal: --date: must be a date YYYY-MM-DD, found .0000-01-01." -- "$bin" reference --site 50,14,0 --date 0000-01-01 --extrapolate -o x.json
# report on a FIFO: refused as every reader does, not blocked in open().
mkfifo fifo.json
refused "report a FIFO calibration" 2 "fifo.json: cannot read: not a regular file" -- "$bin" report fifo.json p.csv -o x.html
refused "report a FIFO procedure" 2 "fifo.csv: cannot read: not a regular file" -- "$bin" report cal.json fifo.csv -o x.html

echo "$pass passed, $fail failed"
[[ $fail -eq 0 ]]
