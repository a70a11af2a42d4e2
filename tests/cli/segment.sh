#!/usr/bin/env bash
# hddcal segment end to end: a simulated 100 Hz log → procedure → calibration; bad input gives
# one line, a non-zero exit and no output.
set -u
hddcal=$1
source "$(dirname "$0")/lib.sh"

"$hddcal" simulate -o "$tmp/steps.csv" --log "$tmp/log.csv" && ok "simulate --log" || bad "simulate --log"
out=$("$hddcal" segment "$tmp/log.csv" -o "$tmp/proc.csv" --plan roll:24,azimuth:24)
if [[ $? -eq 0 && "$out" == *"48 static intervals"* ]]; then ok "segment: $(echo "$out" | tail -1)"; else bad "segment: $out"; fi
"$hddcal" calibrate "$tmp/proc.csv" -o "$tmp/cal.json" -q && ok "calibrate the segmented procedure" || bad "calibrate the segmented procedure"
"$hddcal" segment "$tmp/log.csv" -o "$tmp/by_marker.csv" --marker-column label -q && ok "segment --marker-column" || bad "segment --marker-column"

# Plan mismatch: one line naming the file, exit 2, no output.
"$hddcal" segment "$tmp/log.csv" -o "$tmp/none.csv" --plan roll:24,azimuth:20 2>"$tmp/err"
rc=$?
if [[ $rc -eq 2 && ! -e "$tmp/none.csv" && $(wc -l <"$tmp/err") -eq 1 ]] && grep -q "found 48 static intervals, the plan has 44" "$tmp/err"; then
  ok "plan mismatch: exit $rc, one line"; else bad "plan mismatch (exit $rc): $(cat "$tmp/err")"; fi
# A bad number: file:line:column.
awk -F, -v OFS=, 'NR == 10 { $3 = "x" } { print }' "$tmp/log.csv" >"$tmp/badnum.csv"
"$hddcal" segment "$tmp/badnum.csv" -o "$tmp/none.csv" --plan roll:24,azimuth:24 2>"$tmp/err"
rc=$?
if [[ $rc -eq 2 && ! -e "$tmp/none.csv" ]] && grep -q "badnum.csv:10:" "$tmp/err"; then ok "bad number: $(cat "$tmp/err")"; else bad "bad number (exit $rc): $(cat "$tmp/err")"; fi
# Neither plan nor marker.
"$hddcal" segment "$tmp/log.csv" -o "$tmp/none.csv" 2>"$tmp/err"
rc=$?
if [[ $rc -ne 0 && ! -e "$tmp/none.csv" && $(wc -l <"$tmp/err") -eq 1 ]]; then ok "no plan: $(cat "$tmp/err")"; else bad "no plan (exit $rc)"; fi
finish
[[ $fail -eq 0 ]]
