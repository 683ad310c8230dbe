# Shared by scripts/fault_*.sh (sourced, not run): start the default exhibit as
# scripts/run_exhibit.sh runs it (launch/synthetic.yaml, live, cameras paced on tracer/views),
# read its node table and view counter, stop it, compare /dev/shm with its baseline.
# Needs: HOLO (default build/bin/holo), NAME (launch name), LOG (launch log file).

HOLO="${HOLO:-build/bin/holo}"
LAUNCH_FILE="${LAUNCH_FILE:-launch/synthetic.yaml}"

now() { date +%s.%N; }
# elapsed T0 [T1]: seconds from T0 to T1 (default now), 3 decimals.
elapsed() { awk -v a="$1" -v b="${2:-$(now)}" 'BEGIN { printf "%.3f", b - a }'; }

node_list() { "$HOLO" node list --launch "$NAME" --timeout 5 2>/dev/null || true; }
# row NODE: "state pid" of NODE in the node table (empty when it cannot be read).
row() { node_list | awk -v n="$1" '$1 == n { print $2, $3 }'; }
# The names of the nodes in state running.
running_nodes() { node_list | awk 'NR > 1 && $2 == "running" { print $1 }'; }
node_count() { node_list | awk 'NR > 1 { n++ } END { print n + 0 }'; }
all_running() { node_list | awk 'NR > 1 { n++; if ($2 == "running") r++ } END { exit !(n > 0 && n == r) }'; }
# Frames published on TOPIC since the launch (the ring's counter survives writer restarts).
published() { "$HOLO" topic list --launch "$NAME" 2>/dev/null | awk -v t="$1" '$1 == t { print $6 }'; }
# Sum of a node-table column (7 = DROPPED) over every node.
column_sum() { node_list | awk -v c="$1" 'NR > 1 { s += $c } END { print s + 0 }'; }
faults_sum() { "$HOLO" topic list --launch "$NAME" 2>/dev/null | awk 'NR > 1 { s += $10 } END { print s + 0 }'; }

# /dev/shm now (other programs' entries come and go: compare only this launch's, named by NAME).
shm_snapshot() { ls /dev/shm | sort; }

# start_exhibit ARGS...: renders the camera caches, starts the launch in the background
# (LAUNCHER = its pid) and waits until every node runs and views are published.
start_exhibit() {
  "$HOLO" scene cache configs/exhibits/living_room.yaml >/dev/null
  "$HOLO" launch "$LAUNCH_FILE" loop:=true merge_sync:=stamp merge_deadline_ms:=40 pace_topic:=tracer/views \
      "$@" --name "$NAME" > "$LOG" 2>&1 &
  LAUNCHER=$!
  local waited=0
  until all_running && [ "$(published tracer/views)" -gt 0 ] 2>/dev/null; do
    if ! kill -0 "$LAUNCHER" 2>/dev/null; then echo "the launch ended; see $LOG" >&2; tail -20 "$LOG" >&2; exit 1; fi
    if [ "$waited" -ge "${START_TIMEOUT:-600}" ]; then echo "not every node running within ${START_TIMEOUT:-600} s" >&2; node_list >&2; exit 1; fi
    sleep 1
    waited=$((waited + 1))
  done
}

# views_rate SECONDS: frames per second on tracer/views over the next SECONDS.
views_rate() {
  local a b t0
  t0=$(now); a=$(published tracer/views)
  sleep "$1"
  b=$(published tracer/views)
  awk -v a="$a" -v b="$b" -v t="$(elapsed "$t0")" 'BEGIN { printf "%.2f", (b - a) / t }'
}

# wait_back NODE OLD_PID TIMEOUT: waits until NODE runs with another pid; prints the time it was
# seen running (epoch seconds) or nothing after TIMEOUT seconds.
wait_back() {
  local node="$1" old="$2" end r
  end=$(awk -v t="$(now)" -v d="$3" 'BEGIN { printf "%.3f", t + d }')
  while awk -v t="$(now)" -v e="$end" 'BEGIN { exit !(t < e) }'; do
    r=$(row "$node")
    if [ "${r%% *}" = running ] && [ "${r##* }" != "$old" ]; then now; return; fi
    sleep 0.05
  done
}

# The respawn delay the launcher logged for NODE's latest death (seconds), or "?".
logged_delay() {
  grep -o "launch: $1 died ([^;]*); respawning in [0-9.]* s" "$LOG" | tail -1 |
    sed -n 's/.*respawning in \([0-9.]*\) s/\1/p' | grep . || echo "?"
}

# logged_ready NODE: the start-up time the launcher logged for NODE's latest start ("ready after
# X s": spawn to ready), or "?".
logged_ready() {
  grep -o "launch: $1 ready after [0-9.]* s" "$LOG" | tail -1 | sed -n 's/.*ready after \([0-9.]*\) s/\1/p' | grep . || echo "?"
}

# stop_exhibit: SIGINT, then waits for the launcher; STATUS = its exit code. (Not in a command
# substitution: the launcher is a child of this shell only.)
stop_exhibit() {
  kill -INT "$LAUNCHER" 2>/dev/null || true
  STATUS=0
  wait "$LAUNCHER" || STATUS=$?
}
