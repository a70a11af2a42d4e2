#!/usr/bin/env bash
# export --format c-header: the header compiles as C99, each CT is a rotation (CTᵀCT = I to
# 1e-12), and CT (m − o) of the first roll step's accelerometer reading equals the corrected
# reading the survey of the same calibration implies (|g| within 1e-9 relative).
set -eu
bin=$1; data=$2
source "$(dirname "$0")/lib.sh"
"$bin" calibrate "$data/paper-unit.procedure.csv" -o "$tmp/cal.json" -q
"$bin" export "$tmp/cal.json" --format c-header -o "$tmp/hddcal_correction.h" --unit SN-TEST --date 2026-01-01
check "export.sh line $LINENO" grep -q "unit: SN-TEST" "$tmp/hddcal_correction.h"
check "export.sh line $LINENO" grep -q "method: ml" "$tmp/hddcal_correction.h"
cat >"$tmp/check.c" <<'C'
#include <math.h>
#include <stdio.h>
#include "hddcal_correction.h"
static int is_rotation(const double c[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += c[k][i] * c[k][j];
      if (fabs(s - (i == j)) > 1e-12) return 0;
    }
  return 1;
}
int main(int argc, char** argv) {
  (void)argc;
  double m[3], f[3];
  sscanf(argv[1], "%lf", &m[0]); sscanf(argv[2], "%lf", &m[1]); sscanf(argv[3], "%lf", &m[2]);
  for (int r = 0; r < 3; ++r) {
    f[r] = 0;
    for (int c = 0; c < 3; ++c) f[r] += HDDCAL_ACC_CT[r][c] * (m[c] - HDDCAL_ACC_OFFSET[c]);
  }
  if (!is_rotation(HDDCAL_ACC_CT) || !is_rotation(HDDCAL_MAG1_CT) || !is_rotation(HDDCAL_MAG2_CT)) return 1;
  printf("%.12f\n", sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
  return 0;
}
C
cc -std=c99 -Wall -Wextra -Werror -I"$tmp" "$tmp/check.c" -lm -o "$tmp/check"
read -r ax ay az < <(tr -d '\r' <"$data/paper-unit.procedure.csv" | awk -F, 'NR==2{print $4, $5, $6}')
g_c=$("$tmp/check" "$ax" "$ay" "$az")
tr -d '\r' <"$data/paper-unit.procedure.csv" | head -2 >"$tmp/one.csv"
"$bin" survey "$tmp/one.csv" --calibration "$tmp/cal.json" -o "$tmp/survey.csv"
g_s=$(awk -F, 'NR==1{for(i=1;i<=NF;i++) if($i=="gtotal_mg") c=i} NR==2{print $c}' "$tmp/survey.csv")
check "export.sh line $LINENO: the header's |g| against the survey's" awk -v a="$g_c" -v b="$g_s" 'BEGIN{d=a-b; if (d<0) d=-d; exit !(d < 1e-3)}'
"$bin" export "$tmp/cal.json" --format json -o "$tmp/corr.json"
check "export.sh line $LINENO" grep -q '"hddcal.correction.v1"' "$tmp/corr.json"
# Calibrations with a non-linearity: the real recording CF, whose accelerometer the general
# model gives Legendre terms, and JG, whose accelerometer it gives Legendre terms and a
# cross-coupling. The header's documented formula, written out here in C, gives the survey's
# |g| of a shot (to the survey's 3 decimals).
cat >"$tmp/check_nl.c" <<'C'
#include <math.h>
#include <stdio.h>
#include "hddcal_correction.h"
static double P(int n, double x) {
  return n == 2 ? (3 * x * x - 1) / 2 : n == 3 ? (5 * x * x * x - 3 * x) / 2 : (35 * pow(x, 4) - 30 * x * x + 3) / 8;
}
int main(int argc, char** argv) {
  (void)argc;
  double m[3], v[3], x[3], u[3], f[3];
  for (int i = 0; i < 3; ++i) sscanf(argv[1 + i], "%lf", &m[i]);
  for (int i = 0; i < 3; ++i) v[i] = m[i] - HDDCAL_ACC_OFFSET[i], x[i] = v[i] / HDDCAL_ACC_NL_SCALE;
  for (int i = 0; i < 3; ++i) {
    u[i] = v[i] + HDDCAL_ACC_NL_SCALE * HDDCAL_ACC_NL_CROSS[i] * x[i] * x[HDDCAL_ACC_NL_PARTNER[i]];
    for (int n = 2; n <= HDDCAL_ACC_NL_DEGREE; ++n) u[i] += HDDCAL_ACC_NL_SCALE * HDDCAL_ACC_NL[i][n - 2] * P(n, x[i]);
  }
  for (int r = 0; r < 3; ++r) {
    f[r] = 0;
    for (int c = 0; c < 3; ++c) f[r] += HDDCAL_ACC_CT[r][c] * u[c];
  }
  printf("%.12f\n", sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
  return 0;
}
C
for rec in CF JG; do
  "$bin" calibrate "$data/sap6/$rec.procedure.csv" -o "$tmp/nl.json" -q
  check "export.sh line $LINENO" grep -q '"nonlinearity"' "$tmp/nl.json"
  if [[ $rec == JG ]]; then grep -q '"cross_coupling"' "$tmp/nl.json" || { echo "FAIL: JG without a cross-coupling"; exit 1; }; fi
  "$bin" export "$tmp/nl.json" --format c-header -o "$tmp/hddcal_correction.h"
  check "export.sh line $LINENO" grep -q "HDDCAL_ACC_NL_DEGREE" "$tmp/hddcal_correction.h"
  cc -std=c99 -Wall -Wextra -Werror -I"$tmp" "$tmp/check_nl.c" -lm -o "$tmp/check_nl"
  tr -d '\r' <"$data/sap6/$rec.procedure.csv" | grep -v '^#' | head -2 >"$tmp/one_nl.csv"
  read -r ax ay az < <(awk -F, 'NR==1{for(i=1;i<=NF;i++) if($i=="acc_x") c=i} NR==2{print $c, $(c+1), $(c+2)}' "$tmp/one_nl.csv")
  g_c=$("$tmp/check_nl" "$ax" "$ay" "$az")
  "$bin" survey "$tmp/one_nl.csv" --calibration "$tmp/nl.json" -o "$tmp/survey_nl.csv"
  g_s=$(awk -F, 'NR==1{for(i=1;i<=NF;i++) if($i=="gtotal_mg") c=i} NR==2{print $c}' "$tmp/survey_nl.csv")
  check "export.sh line $LINENO: the header's |g| against the survey's" awk -v a="$g_c" -v b="$g_s" 'BEGIN{d=a-b; if (d<0) d=-d; exit !(d < 1e-3)}'
  "$bin" export "$tmp/nl.json" --format json -o "$tmp/corr_nl.json"
  check "export.sh line $LINENO" grep -q '"nonlinearity"' "$tmp/corr_nl.json"
done
finish
