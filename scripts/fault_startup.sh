#!/usr/bin/env bash
# Start-up of the nodes whose respawn is slowest (docs/reliability.md, "Start-up"): the camera
# driver, the reflection tracer and the compositor of the default exhibit (launch/synthetic.yaml
# as scripts/run_exhibit.sh runs it). ROUNDS times each: SIGKILL under the graph's load (every
# node running), then, with every other node stopped, `holo node restart` on a quiet graph. Per
# start, one line:
#   label  kill|restart  node  ready_s  cpu_ms  the node's own ready line
# ready_s is spawn -> ready as the launcher logs it; cpu_ms is the CPU the new process used until
# then, counted from `perf record -a -F 1000` samples (blank without perf); the ready line gives
# the node's own count (start-up CPU, the part before main, wall time since the fork).
#   scripts/fault_startup.sh                         # build/bin, 5 rounds
#   BIN=/path/to/other/build/bin LABEL=base scripts/fault_startup.sh
# Environment: BIN (build/bin), LABEL (new), ROUNDS (5), OUT (fault_startup.tsv), LOG.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="${BIN:-build/bin}"
LABEL="${LABEL:-new}"
ROUNDS="${ROUNDS:-5}"
OUT="${OUT:-fault_startup.tsv}"
HOLO="$BIN/holo"
NAME="fault_startup_$$"
LOG="${LOG:-/tmp/holo-fault-startup-$$.log}"
NODES="camera_driver0 reflection_tracer compositor"
PERF_DATA="$(mktemp -u /tmp/holo-fault-startup-XXXXXX.perf)"
have_perf=0
command -v perf >/dev/null && perf record -o "$PERF_DATA" -- true >/dev/null 2>&1 && have_perf=1

"$HOLO" scene cache configs/exhibits/living_room.yaml >/dev/null
"$HOLO" launch launch/synthetic.yaml loop:=true merge_sync:=stamp merge_deadline_ms:=40 pace_topic:=tracer/views \
    --name "$NAME" > "$LOG" 2>&1 &
launcher=$!
trap 'kill -INT $launcher 2>/dev/null || true; rm -f "$PERF_DATA"' INT TERM EXIT
list() { "$HOLO" node list --launch "$NAME" --timeout 5 2>/dev/null || true; }
pid_of() { list | awk -v n="$1" '$1 == n { print $3 }'; }
waited=0
until [ "$(list | awk 'NR > 1 && $2 == "running" { r++ } END { print r + 0 }')" -ge 15 ]; do
  sleep 1; waited=$((waited + 1))
  [ "$waited" -lt 600 ] || { echo "the exhibit did not start; see $LOG" >&2; exit 1; }
done
sleep 10  # past the first views

# measure NODE kill|restart: one start of NODE and its line.
measure() {
  local n="$1" how="$2" old new ready cpu="" line perf_pid=""
  old=$(pid_of "$n")
  if [ "$have_perf" = 1 ]; then
    perf record -a -F 1000 -o "$PERF_DATA" -- sleep 3.5 >/dev/null 2>&1 &
    perf_pid=$!
    sleep 0.3
  fi
  if [ "$how" = kill ]; then kill -KILL "$old"; else "$HOLO" node restart "$n" --launch "$NAME" --timeout 20 >/dev/null; fi
  if [ -n "$perf_pid" ]; then wait "$perf_pid"; else sleep 3; fi
  new=$(grep -o "started $n (pid [0-9]*)" "$LOG" | tail -1 | grep -o '[0-9]*)' | tr -d ')')
  ready=$(grep -o "launch: $n ready after [0-9.]* s" "$LOG" | tail -1 | awk '{ print $5 }')
  if [ -n "$perf_pid" ]; then
    # 1 kHz samples of the new process from its first to spawn + ready_s: milliseconds of CPU.
    cpu=$(perf script -i "$PERF_DATA" --pid "$new" -F time 2>/dev/null | tr -d ' :' |
          awk -v r="$ready" 'NR == 1 { t0 = $1 } $1 <= t0 + r { n++ } END { print n + 0 }')
  fi
  line=$(grep "^\[$n\].*ready (prefix" "$LOG" | tail -1 | grep -o 'start-up.*' || true)
  printf "%s\t%s\t%s\t%s\t%s\t%s\n" "$LABEL" "$how" "$n" "$ready" "$cpu" "$line" | tee -a "$OUT"
}

for n in $NODES; do measure "$n" restart > /dev/null; sleep 3; done  # warms every cache once
for ((i = 0; i < ROUNDS; i++)); do for n in $NODES; do measure "$n" kill; sleep 4; done; done
for n in $(list | awk 'NR > 1 { print $1 }'); do "$HOLO" node stop "$n" --launch "$NAME" --timeout 10 >/dev/null; done
sleep 2
for ((i = 0; i < ROUNDS; i++)); do
  for n in $NODES; do
    "$HOLO" node start "$n" --launch "$NAME" --timeout 20 >/dev/null
    sleep 2
    measure "$n" restart
    "$HOLO" node stop "$n" --launch "$NAME" --timeout 10 >/dev/null
    sleep 1
  done
done
kill -INT "$launcher"
wait "$launcher" || true
trap - INT TERM EXIT
rm -f "$PERF_DATA"
