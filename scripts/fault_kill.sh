#!/usr/bin/env bash
# Random SIGKILLs across the default exhibit's nodes (docs/reliability.md, "Launcher and
# supervisor"). Starts launch/synthetic.yaml as scripts/run_exhibit.sh does, measures the view
# rate for BASELINE_S, then KILLS times: picks a running node at random (one killed fewer than
# MAX_PER_MIN times in the last 60 s, below the respawn cap of 5 per 60 s), SIGKILLs it, and
# measures
#   delay_s  the respawn delay the launcher logged for that death (backoff doubles it when the
#            node is killed again within 11 s of its start)
#   ready_s  the new process's start-up, spawn to ready, as the launcher logged it; kill -> ready
#            is delay_s + ready_s (the launcher reaps the death at once)
#   seen_s   kill -> `holo node list` shows it running with a new pid (polled every 50 ms, so a
#            little later than the launcher saw it)
#   views    the view rate from 1 s to 3 s after it was seen running, / the baseline measured at
#            the start (2 s: at a few views per second a 1 s window is off by a whole frame)
#   local    the same rate / the median rate of the 5 kills before (the start baseline for the
#            first 5): the machine's load drifts over a long run (other work beside it), and the
#            views follow it; the median of the neighbouring windows is the rate of the moment
# It passes when every node is back within delay + 1 s (ready_s <= 1), the views are back to
# >= 80 % of the local rate within 2 s of the node's readiness, the readers refused no corrupt
# record (FAULTS), and /dev/shm is at its baseline after the launch stops. One line per kill on
# stdout, then a summary (which also counts the kills below 80 % of the start baseline).
#   scripts/fault_kill.sh                 # 1000 kills
#   KILLS=40 scripts/fault_kill.sh        # a short run
# Environment: KILLS (1000), GAP_S (pause between kills, 0.5), BASELINE_S (10), MAX_PER_MIN (4),
# SEED (random), OUT (fault_kill.tsv); extra arguments go to the launch file.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/fault_lib.sh
KILLS="${KILLS:-1000}"
GAP_S="${GAP_S:-0.5}"
BASELINE_S="${BASELINE_S:-10}"
MAX_PER_MIN="${MAX_PER_MIN:-4}"
OUT="${OUT:-fault_kill.tsv}"
RANDOM="${SEED:-$$}"
NAME="fault_kill_$$"
LOG="${LOG:-/tmp/holo-fault-kill-$$.log}"

shm_before="$(shm_snapshot)"
start_exhibit "$@"
trap 'kill -INT $LAUNCHER 2>/dev/null || true' INT TERM EXIT
nodes=$(node_count)
sleep 5  # past the first views' warm-up
baseline=$(views_rate "$BASELINE_S")
faults_before=$(faults_sum)
echo "exhibit up: $nodes nodes, views ${baseline}/s over ${BASELINE_S} s; log $LOG"
printf "kill\tnode\tdelay_s\tready_s\tseen_s\tviews_ratio\tlocal_ratio\n" > "$OUT"

declare -A kill_times
late=0 slow_views=0 slow_local=0 not_back=0 worst=0 done_kills=0
recent_rates=()
# The median of the last 5 window rates (the start baseline until there are 5).
local_rate() {
  if [ "${#recent_rates[@]}" -lt 5 ]; then echo "$baseline"; return; fi
  printf "%s\n" "${recent_rates[@]: -5}" | sort -g | sed -n 3p
}
for ((k = 1; k <= KILLS; k++)); do
  # A random running node under the per-minute limit.
  t=$(date +%s)
  mapfile -t candidates < <(running_nodes)
  pick=()
  for n in "${candidates[@]}"; do
    recent=0
    for s in ${kill_times[$n]:-}; do [ $((t - s)) -lt 60 ] && recent=$((recent + 1)); done
    [ "$recent" -lt "$MAX_PER_MIN" ] && pick+=("$n")
  done
  if [ "${#pick[@]}" -eq 0 ]; then sleep 1; k=$((k - 1)); continue; fi
  node="${pick[$((RANDOM % ${#pick[@]}))]}"
  r=$(row "$node"); pid="${r##* }"
  [ -n "$pid" ] && [ "$pid" -gt 0 ] || { k=$((k - 1)); continue; }
  t0=$(now)
  kill -KILL "$pid" 2>/dev/null || { k=$((k - 1)); continue; }
  kill_times[$node]="${kill_times[$node]:-} $t"
  back_at=$(wait_back "$node" "$pid" 30)
  delay=$(logged_delay "$node")
  if [ -z "$back_at" ]; then
    not_back=$((not_back + 1))
    printf "%d\t%s\t%s\tnot back in 30 s\t-\t-\n" "$k" "$node" "$delay" | tee -a "$OUT"
    continue
  fi
  seen=$(elapsed "$t0" "$back_at")
  over=$(logged_ready "$node")
  sleep 1
  reference=$(local_rate)
  rate=$(views_rate 2)
  ratio=$(awk -v r="$rate" -v b="$baseline" 'BEGIN { printf "%.2f", (b > 0 ? r / b : 0) }')
  lratio=$(awk -v r="$rate" -v b="$reference" 'BEGIN { printf "%.2f", (b > 0 ? r / b : 0) }')
  recent_rates+=("$rate")
  printf "%d\t%s\t%s\t%s\t%s\t%s\t%s\n" "$k" "$node" "$delay" "$over" "$seen" "$ratio" "$lratio" | tee -a "$OUT"
  done_kills=$((done_kills + 1))
  awk -v o="$over" 'BEGIN { exit !(o == "?" || o + 0 > 1.0) }' && late=$((late + 1))
  awk -v r="$ratio" 'BEGIN { exit !(r + 0 < 0.8) }' && slow_views=$((slow_views + 1))
  awk -v r="$lratio" 'BEGIN { exit !(r + 0 < 0.8) }' && slow_local=$((slow_local + 1))
  worst=$(awk -v o="$over" -v w="$worst" 'BEGIN { if (o != "?" && o + 0 > w + 0) print o; else print w }')
  sleep "$GAP_S"
done

faults=$(( $(faults_sum) - faults_before ))
failed=$(node_list | awk 'NR > 1 && $2 == "failed" { print $1 }' | tr '\n' ' ')
stop_exhibit
trap - INT TERM EXIT
shm_after="$(shm_snapshot)"
shm_left=$(comm -13 <(echo "$shm_before") <(echo "$shm_after") | grep -F "$NAME" | tr '\n' ' ' || true)
echo "kills $((done_kills + not_back)) of $KILLS on $nodes nodes; not back within 30 s: $not_back; back later than delay + 1 s: $late;" \
     "worst ready_s: ${worst} s; views 1-3 s after below 80 % of the local rate: $slow_local, of the start baseline ${baseline}/s: $slow_views;" \
     "reader faults: $faults; failed at the end: ${failed:-none}; launcher exit $STATUS;" \
     "/dev/shm entries left: ${shm_left:-none}"
[ "$not_back" -eq 0 ] && [ "$late" -eq 0 ] && [ "$slow_local" -eq 0 ] && [ "$faults" -eq 0 ] && [ -z "$shm_left" ]
