#!/usr/bin/env bash
# The HTML reports of calibrate, report, track, path, survey, job, intersect and demo, opened in headless Chromium
# (tests/report/check_report.py); screenshots kept in ARTIFACTS with HDDCAL_SCREENSHOTS=1. Also: a report that cannot
# be written leaves no output at all.
set -u
hddcal=$1; data=$2; artifacts=$3
check="$(dirname "$0")/../report/check_report.py"
py=$(command -v /usr/bin/python3 || command -v python3)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
mkdir -p "$artifacts"
pass=0; fail=0
ok() { echo "ok: $1"; pass=$((pass + 1)); }
bad() { echo "FAIL: $1"; fail=$((fail + 1)); }
# The screenshots are for a reader, not a check: taken only with HDDCAL_SCREENSHOTS=1 (a second
# Chromium run per page, a third of this test's time).
run_check() {  # report min_charts [screenshot]
  local shot=${3:-}
  [[ "${HDDCAL_SCREENSHOTS:-0}" == 1 ]] || shot=
  if "$py" "$check" "$1" --min-charts "$2" ${shot:+--screenshot "$shot"}; then pass=$((pass + 1)); else fail=$((fail + 1)); fi
}

proc="$data/paper-unit.procedure.csv"
# 3 triads × 2 turns × 2 charts + 3 residual charts = 15.
"$hddcal" calibrate "$proc" -o "$tmp/cal.json" --report "$tmp/calibrate.html" -q && ok "calibrate --report" || bad "calibrate --report"
run_check "$tmp/calibrate.html" 15 "$artifacts/report-calibrate.png"
"$hddcal" report "$tmp/cal.json" "$proc" -o "$tmp/report.html" && ok "report" || bad "report"
run_check "$tmp/report.html" 15
# The paper's method: no step angles, so turn plots without curves and no residual charts (12).
"$hddcal" calibrate "$data/unit-b.procedure.csv" --method paper -o "$tmp/paper.json" --report "$tmp/paper.html" -q \
  && ok "calibrate --method paper --report" || bad "calibrate --method paper --report"
run_check "$tmp/paper.html" 12
# The general model with a non-linear accelerometer (the real recording CF): 2 triads × the
# roll turn's 2 charts + the accelerometer's 3 non-linearity charts = 7.
"$hddcal" calibrate "$data/sap6/CF.procedure.csv" -o "$tmp/cf.json" --report "$tmp/cf.html" -q \
  && ok "calibrate --report (non-linear)" || bad "calibrate --report (non-linear)"
run_check "$tmp/cf.html" 7 "$artifacts/report-nonlinear.png"
# A thermal calibration: 3 triads × 2 turns × 2 charts + 3 residual charts = 15, and
# per drifting triad its offset and sensitivity against temperature with their 2σ bands and the
# chamber shots' magnitude before and after (3 × 3 = 9): 24.
(cd "$tmp" && "$hddcal" simulate --thermal th --preset random --seed 6 > /dev/null) && ok "simulate --thermal" || bad "simulate --thermal"
"$hddcal" calibrate "$tmp/th.procedure.csv" --thermal "$tmp/th.thermal.csv" -o "$tmp/th.json" --report "$tmp/thermal.html" -q \
  && ok "calibrate --thermal --report" || bad "calibrate --thermal --report"
run_check "$tmp/thermal.html" 24 "$artifacts/report-thermal.png"
# JG: the accelerometer also has a cross-coupling; its charts carry the whole correction at the
# shots and the coefficients with their σ (7 charts again).
"$hddcal" calibrate "$data/sap6/JG.procedure.csv" -o "$tmp/jg.json" --report "$tmp/jg.html" -q \
  && ok "calibrate --report (cross-coupling)" || bad "calibrate --report (cross-coupling)"
run_check "$tmp/jg.html" 7 "$artifacts/report-cross-coupling.png"
if grep -q '"cross":\[{' "$tmp/jg.html" && grep -q '"total":\[-\?[0-9]' "$tmp/jg.html"; then ok "cross-coupling in the report"; else bad "report without the cross-coupling"; fi
# Tracking with the truth: error against range and the positions (2 charts).
"$hddcal" track "$data/paper-unit.tracking.csv" --calibration "$tmp/cal.json" -o "$tmp/pos.csv" \
  --truth "$data/paper-unit.tracking.truth.json" --report "$tmp/track.html" && ok "track --report" || bad "track --report"
run_check "$tmp/track.html" 2 "$artifacts/report-track.png"
# The demo: calibration (15) and tracking (2).
"$hddcal" demo --epochs 120 --report "$tmp/demo.html" >/dev/null && ok "demo --report" || bad "demo --report"
run_check "$tmp/demo.html" 17 "$artifacts/report-demo.png"

# A raw tracking log with its truth: errors with the 2σ band, fixes with ellipses.
"$hddcal" track "$data/paper-unit.tracklog.csv" --calibration "$tmp/cal.json" -o "$tmp/log.csv" \
  --truth "$data/paper-unit.tracklog.truth.json" --report "$tmp/tracklog.html" && ok "track LOG --report" || bad "track LOG --report"
run_check "$tmp/tracklog.html" 2 "$artifacts/report-tracklog.png"
if grep -q '"sigma_m":\[[0-9]' "$tmp/tracklog.html" && grep -q '"ellipses":\[\[\[' "$tmp/tracklog.html"; then ok "tracklog report carries σ and ellipses"; else bad "tracklog report without σ or ellipses"; fi
# A bore path: plan view and vertical section with the ellipses (2 charts).
"$hddcal" path "$data/hdd/crossing.stations.csv" --model "$data/iscwsa/mwd-rev5.example-1.model.csv" \
  --reference "$data/hdd/reference.json" --plan "$data/hdd/crossing.stations.csv" -o "$tmp/path.csv" \
  --report "$tmp/path.html" >/dev/null && ok "path --report" || bad "path --report"
run_check "$tmp/path.html" 2 "$artifacts/report-path.png"
# With a plan the driller's left/right and up/down are read against it (the plan is the survey
# itself here: every offset 0).
if grep -q '"against":"the plan"' "$tmp/path.html" && grep -q '"right":0.0,' "$tmp/path.html"; then
  ok "the path's bands against the plan"; else bad "the path's bands not against the plan"; fi
# A path fused with coil fixes: the same 2 charts, with the fused path, its ellipses
# and the coils (one left out) drawn beside the survey's.
"$hddcal" simulate --crossing "$tmp/x" --seed 3 --bad-fix 2,3.5 >/dev/null
"$hddcal" path "$tmp/x.stations.csv" --model "$tmp/x.model.csv" --reference "$tmp/x.reference.json" \
  --tie-on 0,78,90,0,0,0 --fixes "$tmp/x.fixes.csv" -o "$tmp/fused.csv" --report "$tmp/fused.html" >/dev/null \
  && ok "path --fixes --report" || bad "path --fixes --report"
run_check "$tmp/fused.html" 2 "$artifacts/report-path-fused.png"
if grep -q '"fused_plan_ellipses":\[{' "$tmp/fused.html" && grep -q '"used":false' "$tmp/fused.html"; then
  ok "the fused path and the coil left out in the report"; else bad "report without the fused path or the coil left out"; fi

# A survey run with the drill string's interference: |B| and dip before and after
# (2 charts) and the estimate's table. The aligned unit needs no calibration.
printf '{"format": "hddcal.bha.v1", "mag_positions_m": {"mag1": 0.5, "mag2": -0.5}, "steel_behind_m": -2.5}\n' > "$tmp/bha.json"
"$hddcal" simulate --preset aligned -o "$tmp/al.csv" --bore "$tmp/run.csv" --bha "$tmp/bha.json" --poles 2000 \
  && "$hddcal" survey "$tmp/run.csv" --reference 48332,65.556 --bha "$tmp/bha.json" --interference auto --mag-sigma 10 \
       --acc-sigma 0.3 -o "$tmp/run.sv.csv" --report "$tmp/run.html" >/dev/null && ok "survey --report" || bad "survey --report"
run_check "$tmp/run.html" 2 "$artifacts/report-survey-run.png"
if grep -q '"name":"pole behind"' "$tmp/run.html"; then ok "the run's page carries the estimate"; else bad "the run's page without the estimate"; fi

# A job's page (job --report): it leads with the path — left/right and up/down of the line
# entry–exit with their 95 % bands, survey alone and fused (2), the plan view and the section
# (2) — then the calibration (3 triads × 2 turns × 2 + 3 residual charts = 15) and the run's
# interference (|B|, dip and the azimuth correction along md: 3): 22.
"$hddcal" simulate --job "$tmp/job" --seed 3 >/dev/null && "$hddcal" job "$tmp/job/job.json" -o "$tmp/job-out" --report -q \
  && ok "job --report" || bad "job --report"
run_check "$tmp/job-out/report.html" 22 "$artifacts/report-job.png"
if grep -q '"lead":"path"' "$tmp/job-out/report.html" && grep -q '"right95":' "$tmp/job-out/report.html" && grep -q '"daz":' "$tmp/job-out/report.html"; then
  ok "the job's page leads with the path's bands and carries the azimuth correction"; else bad "the job's page without its driller's view"; fi

# Two bores meeting (intersect --report): each bore's left/right and up/down bands, plan view and
# section (2 × 4), then the meeting in plan and section (2): 10; a fix left out drawn apart.
tie=$("$hddcal" simulate --intersect "$tmp/ix" --seed 7 --length 1100 --gap 9 --bad-fix 1,1.5 | grep -o -- '--tie-on-a [^ ]* --tie-on-b [^;]*')
# shellcheck disable=SC2086
"$hddcal" intersect "$tmp/ix.a.stations.csv" "$tmp/ix.b.stations.csv" --model "$tmp/ix.model.csv" \
  --reference "$tmp/ix.reference.json" $tie --ranging "$tmp/ix.ranging.csv" -o "$tmp/ix.a.csv" --path-b "$tmp/ix.b.csv" \
  --meeting "$tmp/ix.json" --report "$tmp/intersect.html" >/dev/null && ok "intersect --report" || bad "intersect --report"
run_check "$tmp/intersect.html" 10 "$artifacts/report-intersect.png"
if grep -q '"meeting":{' "$tmp/intersect.html" && grep -q '"used":false' "$tmp/intersect.html"; then
  ok "the meeting and the fix left out in the report"; else bad "report without the meeting or the fix left out"; fi

# All or none: an unwritable report leaves no calibration either.
"$hddcal" calibrate "$proc" -o "$tmp/none.json" --report "$tmp/no/such/dir/r.html" -q 2>"$tmp/err"
rc=$?
if [[ $rc -ne 0 && ! -e "$tmp/none.json" && $(wc -l <"$tmp/err") -eq 1 ]]; then ok "unwritable report: exit $rc, no output, one line"; else bad "unwritable report (exit $rc)"; fi
# A bad calibration file: one line naming it, no report.
printf '{"format": "hddcal.calibration.v1", "sensors": [' >"$tmp/broken.json"
"$hddcal" report "$tmp/broken.json" "$proc" -o "$tmp/broken.html" 2>"$tmp/err"
rc=$?
if [[ $rc -eq 2 && ! -e "$tmp/broken.html" ]] && grep -q "broken.json:1:" "$tmp/err"; then ok "broken calibration: $(cat "$tmp/err")"; else bad "broken calibration (exit $rc: $(cat "$tmp/err"))"; fi
# The checker itself refuses a page that logs to the console or shows an empty chart.
printf '<!DOCTYPE html><body data-status="rendered" data-errors="0" data-charts="1"><canvas data-points="0"></canvas><script>console.error("boom")</script></body>' >"$tmp/fake.html"
if "$py" "$check" "$tmp/fake.html" --min-charts 1 >"$tmp/out"; then bad "checker accepted a broken page"; else ok "checker refuses a broken page: $(cat "$tmp/out")"; fi
echo "$pass passed, $fail failed"
[[ $fail -eq 0 ]]
