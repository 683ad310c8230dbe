#!/usr/bin/env bash
# SIGSTOP of each node of the default exhibit for STOP_S seconds (docs/reliability.md, "Launcher
# and supervisor"): the launcher's watchdog (watchdog_s 10 in launch/include/*.yaml) must kill and
# respawn it while it is stopped, and the views must come back. Per node:
#   restarted_s  SIGSTOP -> the launcher shows it running with a new pid (blank: not within STOP_S)
#   views        the view rate from 1 s to 3 s after that (the views ring's publish counter),
#                / the baseline measured at the start
#   local        the same rate / the rate over the 3 s before this node's SIGSTOP (the machine's
#                load drifts while other work runs beside it)
# then SIGCONT to the old pid (a no-op when the watchdog ended it).
#   scripts/fault_stop.sh                                  # every node, 15 s each
#   NODES="reflection_tracer point_cloud_merger" scripts/fault_stop.sh
# Environment: NODES (all), STOP_S (15), BASELINE_S (10), OUT (fault_stop.tsv); extra arguments go
# to the launch file.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/fault_lib.sh
STOP_S="${STOP_S:-15}"
BASELINE_S="${BASELINE_S:-10}"
OUT="${OUT:-fault_stop.tsv}"
NAME="fault_stop_$$"
LOG="${LOG:-/tmp/holo-fault-stop-$$.log}"

shm_before="$(shm_snapshot)"
start_exhibit "$@"
trap 'kill -INT $LAUNCHER 2>/dev/null || true' EXIT
trap 'exit 143' INT TERM
nodes="${NODES:-$(node_list | awk 'NR > 1 { print $1 }' | tr '\n' ' ')}"
sleep 5
baseline=$(views_rate "$BASELINE_S")
echo "exhibit up, views ${baseline}/s over ${BASELINE_S} s; log $LOG"
printf "node\trestarted_s\tviews_ratio\tlocal_ratio\n" > "$OUT"
missed=0 slow=0 slow_local=0
for node in $nodes; do
  until all_running; do sleep 0.5; done
  before=$(views_rate 3)
  r=$(row "$node"); pid="${r##* }"
  t0=$(now)
  kill -STOP "$pid"
  back_at=$(wait_back "$node" "$pid" "$STOP_S")
  kill -CONT "$pid" 2>/dev/null || true
  if [ -z "$back_at" ]; then
    missed=$((missed + 1))
    printf "%s\tnot within %s s\t-\n" "$node" "$STOP_S" | tee -a "$OUT"
    continue
  fi
  sleep 1
  rate=$(views_rate 2)
  ratio=$(awk -v r="$rate" -v b="$baseline" 'BEGIN { printf "%.2f", (b > 0 ? r / b : 0) }')
  lratio=$(awk -v r="$rate" -v b="$before" 'BEGIN { printf "%.2f", (b > 0 ? r / b : 0) }')
  printf "%s\t%s\t%s\t%s\n" "$node" "$(elapsed "$t0" "$back_at")" "$ratio" "$lratio" | tee -a "$OUT"
  awk -v r="$ratio" 'BEGIN { exit !(r + 0 < 0.8) }' && slow=$((slow + 1))
  awk -v r="$lratio" 'BEGIN { exit !(r + 0 < 0.8) }' && slow_local=$((slow_local + 1))
done
stop_exhibit
trap - INT TERM EXIT
shm_left=$(comm -13 <(echo "$shm_before") <(shm_snapshot) | grep -F "$NAME" | tr '\n' ' ' || true)
echo "stopped $(echo $nodes | wc -w) nodes for up to ${STOP_S} s each; not restarted while stopped: $missed;" \
     "views 1-3 s after below 80 % of the rate before the SIGSTOP: $slow_local, of the start baseline ${baseline}/s: $slow;" \
     "launcher exit $STATUS; /dev/shm entries left: ${shm_left:-none}"
[ "$missed" -eq 0 ] && [ "$slow_local" -eq 0 ] && [ -z "$shm_left" ]
