# Shared by the CLI test scripts (sourced): a temporary directory removed at exit, and checks
# that are counted, so that a script reports how many ran and fails when one did.
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
ok() { pass=$((pass + 1)); if [ -n "${1:-}" ]; then echo "ok: $*"; fi; }
ko() { echo "FAIL: $*"; fail=$((fail + 1)); }
bad() { ko "$@"; }
# finish: the counts, and the exit status: non-zero when a check failed or none ran.
finish() { echo "$pass passed, $fail failed"; [ "$fail" = 0 ] && [ "$pass" -gt 0 ]; }
# check WHAT CMD...: runs CMD, counted as passed or as failed (named WHAT).
check() { local what=$1; shift; if "$@"; then ok; else ko "$what"; fi; }
