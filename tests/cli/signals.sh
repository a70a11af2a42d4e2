# Sourced by the CLI tests that interrupt a command: signal it once it has its input open.
# signal_when_open FILE SIGNAL PID: waits (at most 10 s) until PID has FILE open — it is then
# past its start-up and its signal handler is installed, however slow the start (a sanitizer
# build under load takes a third of a second) — and sends SIGNAL.
signal_when_open() {
  local file=$1 sig=$2 pid=$3 i
  for i in $(seq 1 500); do
    ls -l "/proc/$pid/fd" 2>/dev/null | grep -q -- "$file" && break
    sleep 0.02
  done
  kill "-$sig" "$pid"
}
