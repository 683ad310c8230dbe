#!/usr/bin/env bash
# Random SIGKILLs across the default exhibit's nodes (docs/reliability.md, "Launcher and
# supervisor"). Starts launch/synthetic.yaml as scripts/run_exhibit.sh does, records the publish
# time of every view set (`holo topic hz tracer/views --each`, which maps no payload), and kills
# KILLS times: picks a running node at random (one killed fewer than MAX_PER_MIN times in the last
# 60 s, below the respawn cap of 5 per 60 s), SIGKILLs it and takes from the launch log
#   delay_s  the respawn delay the launcher logged for that death (backoff doubles it when the
#            node is killed again within 11 s of its start)
#   ready_s  the new process's start-up, spawn to ready, as the launcher logged it
#   back_s   kill -> the new ready line in the launch log (the log is polled every 20 ms)
# then checks that `holo node list` shows the node running with a new pid, and waits WINDOW_S
# after its readiness and GAP_S more before the next kill. Every QUIET_EVERY kills it kills nothing
# for QUIET_S seconds (the rate of the machine without kills, for comparison). With CONTROL_S it
# first records that many seconds without kills: scripts/fault_views.py scores that stretch as if
# a node had been killed every 4 s, which measures how often the views' own spread (the visitor's
# reflection grows and shrinks over the exhibit's loop) fails the criterion without any fault.
# scripts/fault_views.py then reads the view record: for each kill, the first moment from the
# node's readiness on at which the views of the last second reach >= 80 % of their rate over the
# 1.5 s before the kill (recover_s; the readiness is the earlier of the log's and kill + delay_s +
# ready_s; WINDOW_S + GAP_S keep that 1.5 s clear of the previous kill's first 2 s after ready).
# It passes when every node is back within delay + 1 s (ready_s <= 1 and back_s <= delay_s + 1),
# the views are back within 2 s of the node's readiness after every kill, the readers refused no
# corrupt record, no node is failed at the end, and /dev/shm is at its baseline after the launch
# stops. One line per kill on stdout, then the summary of scripts/fault_views.py.
#   scripts/fault_kill.sh                 # 1000 kills
#   KILLS=40 scripts/fault_kill.sh        # a short run
#   KILLS=0 CONTROL_S=600 scripts/fault_kill.sh   # no kills: the criterion's false failures
# Environment: KILLS (1000), GAP_S (pause after a kill's window, 0.6), WINDOW_S (2.1),
# QUIET_EVERY (100), QUIET_S (8), CONTROL_S (0), MAX_PER_MIN (4), SEED (random), OUT (fault_kill.tsv; the view
# record and the event list go beside it as OUT.views and OUT.events); extra arguments go to the
# launch file.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/fault_lib.sh
KILLS="${KILLS:-1000}"
GAP_S="${GAP_S:-0.6}"
WINDOW_S="${WINDOW_S:-2.1}"
QUIET_EVERY="${QUIET_EVERY:-100}"
QUIET_S="${QUIET_S:-8}"
CONTROL_S="${CONTROL_S:-0}"
MAX_PER_MIN="${MAX_PER_MIN:-4}"
OUT="${OUT:-fault_kill.tsv}"
RANDOM="${SEED:-$$}"
NAME="fault_kill_$$"
LOG="${LOG:-/tmp/holo-fault-kill-$$.log}"
VIEWS="$OUT.views"
EVENTS="$OUT.events"

shm_before="$(shm_snapshot)"
start_exhibit "$@"
"$HOLO" topic hz tracer/views --each --launch "$NAME" > "$VIEWS" &
RECORDER=$!
# SIGTERM (or SIGINT from a terminal) ends the run: the launcher stops every node and cleans up.
trap 'kill $RECORDER 2>/dev/null || true; kill -INT $LAUNCHER 2>/dev/null || true' EXIT
trap 'exit 143' INT TERM
nodes=$(node_count)
faults_before=$(faults_sum)
: > "$EVENTS"
# quiet: no kill for QUIET_S seconds, recorded as the reference window.
quiet() {
  sleep 2
  local a; a=$(now); sleep "$QUIET_S"
  printf "quiet\t%s\t%s\n" "$a" "$(now)" >> "$EVENTS"
}
sleep 3  # past the first views' warm-up
quiet
if [ "$CONTROL_S" != 0 ]; then  # the same exhibit without kills, for the views' own spread
  a=$(now); sleep "$CONTROL_S"
  printf "control\t%s\t%s\n" "$a" "$(now)" >> "$EVENTS"
fi
echo "exhibit up: $nodes nodes; log $LOG; views $VIEWS"
printf "kill\tnode\tdelay_s\tready_s\tback_s\n" > "$OUT"

# ready_lines NODE: how many ready lines the launch log has for NODE.
ready_lines() { grep -c "launch: $1 ready after " "$LOG" || true; }

declare -A kill_times
not_back=0 not_running=0 done_kills=0
for ((k = 1; k <= KILLS; k++)); do
  if [ "$done_kills" -gt 0 ] && [ $((done_kills % QUIET_EVERY)) -eq 0 ] && [ "${last_quiet:-}" != "$done_kills" ]; then
    quiet; last_quiet=$done_kills
  fi
  # A random running node under the per-minute limit.
  t=$(date +%s)
  mapfile -t table < <(node_list | awk 'NR > 1 && $2 == "running" { print $1, $3 }')
  pick=()
  for line in "${table[@]}"; do
    n="${line%% *}" recent=0
    for s in ${kill_times[$n]:-}; do [ $((t - s)) -lt 60 ] && recent=$((recent + 1)); done
    [ "$recent" -lt "$MAX_PER_MIN" ] && pick+=("$line")
  done
  if [ "${#pick[@]}" -eq 0 ]; then sleep 1; k=$((k - 1)); continue; fi
  line="${pick[$((RANDOM % ${#pick[@]}))]}"
  node="${line%% *}" pid="${line##* }"
  [ -n "$pid" ] && [ "$pid" -gt 0 ] || { k=$((k - 1)); continue; }
  before=$(ready_lines "$node")
  t0=$(now)
  kill -KILL "$pid" 2>/dev/null || { k=$((k - 1)); continue; }
  kill_times[$node]="${kill_times[$node]:-} $t"
  seen=""
  for ((i = 0; i < 1500; i++)); do  # 30 s
    if [ "$(ready_lines "$node")" -gt "$before" ]; then seen=$(now); break; fi
    sleep 0.02
  done
  delay=$(logged_delay "$node")
  if [ -z "$seen" ]; then
    not_back=$((not_back + 1))
    printf "%d\t%s\t%s\tnot back in 30 s\t-\n" "$k" "$node" "$delay" | tee -a "$OUT"
    printf "kill\t%d\t%s\t%s\t%s\t-\t-\n" "$k" "$node" "$t0" "$delay" >> "$EVENTS"
    continue
  fi
  over=$(logged_ready "$node")
  back=$(elapsed "$t0" "$seen")
  printf "kill\t%d\t%s\t%s\t%s\t%s\t%s\n" "$k" "$node" "$t0" "$delay" "$over" "$seen" >> "$EVENTS"
  printf "%d\t%s\t%s\t%s\t%s\n" "$k" "$node" "$delay" "$over" "$back" | tee -a "$OUT"
  done_kills=$((done_kills + 1))
  r=$(row "$node")
  if [ "${r%% *}" != running ] || [ "${r##* }" = "$pid" ]; then
    not_running=$((not_running + 1)); echo "  $node ready in the log but the node table says: $r"
  fi
  sleep "$WINDOW_S"
  sleep "$GAP_S"
done
quiet

faults=$(( $(faults_sum) - faults_before ))
failed=$(node_list | awk 'NR > 1 && $2 == "failed" { print $1 }' | tr '\n' ' ')
kill "$RECORDER" 2>/dev/null || true
stop_exhibit
trap - INT TERM EXIT
shm_after="$(shm_snapshot)"
shm_left=$(comm -13 <(echo "$shm_before") <(echo "$shm_after") | grep -F "$NAME" | tr '\n' ' ' || true)
echo "kills $((done_kills + not_back)) of $KILLS on $nodes nodes; not back within 30 s: $not_back;" \
     "ready in the log but not running in the node table: $not_running; reader faults: $faults;" \
     "failed at the end: ${failed:-none}; launcher exit $STATUS; /dev/shm entries left: ${shm_left:-none}"
views_ok=0
python3 scripts/fault_views.py "$EVENTS" "$VIEWS" > "$OUT.recovery" || views_ok=$?
cat "$OUT.recovery"
[ "$not_back" -eq 0 ] && [ "$not_running" -eq 0 ] && [ "$faults" -eq 0 ] && [ -z "$failed" ] &&
  [ "$STATUS" -eq 0 ] && [ -z "$shm_left" ] && [ "$views_ok" -eq 0 ]
