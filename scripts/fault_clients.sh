#!/usr/bin/env bash
# Idle control clients against a running launch (docs/reliability.md, "Launcher and supervisor"):
# CLIENTS connections that never send a request, reopened as the launcher closes them (after its
# 1 s request deadline), must not delay a respawn or SIGINT by more than 100 ms. Runs the launch
# twice, without and with the clients; per run: a SIGKILL of each node of NODES timed kill ->
# running again (its first respawn delay, 0.5 s, included) and a `holo node list` timed after each,
# then SIGINT timed to the launcher's reaction (its "stopping all nodes" line) and to its exit
# (which includes every node's own stop). Medians are compared.
#   scripts/fault_clients.sh                                   # the default exhibit
#   LAUNCH_FILE=launch/demo.yaml NODES="publisher relay subscriber" scripts/fault_clients.sh
# Environment: CLIENTS (100), NODES (the foreground nodes, the merger and the compositor),
# LAUNCH_FILE; extra arguments go to the launch file.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/fault_lib.sh
CLIENTS="${CLIENTS:-100}"
NODES="${NODES:-background_subtractor0 background_subtractor1 background_subtractor2 background_subtractor3 temporal_depth_filter0 temporal_depth_filter1 temporal_depth_filter2 temporal_depth_filter3 point_cloud_merger compositor}"

# idle_clients SOCKET COUNT: holds COUNT idle connections until killed (run it in the background:
# exec makes the background job the python process itself, so killing its pid ends the clients).
idle_clients() {
  exec python3 - "$1" "$2" <<'EOF'
import socket, sys, time
path, n = sys.argv[1], int(sys.argv[2])
def conn():
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        s.connect(path)
    except OSError:  # the launch is stopping: its socket is gone
        s.close()
        return None
    s.setblocking(False)
    return s
socks = [conn() for _ in range(n)]
while True:
    for i, s in enumerate(socks):
        try:
            if s is None or s.recv(1, socket.MSG_PEEK) == b"":
                if s is not None:
                    s.close()
                socks[i] = conn()
        except BlockingIOError:
            pass  # open and idle
        except OSError:  # reset by the launcher: open another
            s.close()
            socks[i] = conn()
    time.sleep(0.05)
EOF
}

median() { sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }

# run LABEL WITH_CLIENTS: prints "LABEL respawn_median list_s sigint_s".
run() {
  NAME="fault_clients_$1_$$"
  LOG="/tmp/holo-fault-clients-$1-$$.log"
  if [ "$LAUNCH_FILE" = launch/synthetic.yaml ]; then start_exhibit "${EXTRA[@]}"; else
    "$HOLO" launch "$LAUNCH_FILE" "${EXTRA[@]}" --name "$NAME" > "$LOG" 2>&1 &
    LAUNCHER=$!
    until all_running; do sleep 0.2; done
  fi
  local idle=""
  if [ "$2" = 1 ]; then
    local sock
    sock=$("$HOLO" node launches | awk -v n="$NAME" '$1 == n { print $2 }')
    idle_clients "$sock" "$CLIENTS" &
    idle=$!
    sleep 2  # the launcher has closed the first ones (1 s deadline) and they were reopened
  fi
  # One kill per node of NODES, so no node is killed twice within its backoff reset (11 s) and
  # every sample has the first respawn delay (0.5 s).
  local times=() lists=() node r pid t0 back
  for node in $NODES; do
    until all_running; do sleep 0.2; done
    r=$(row "$node"); pid="${r##* }"
    t0=$(now)
    kill -KILL "$pid"
    back=$(wait_back "$node" "$pid" 30)
    times+=("$(elapsed "$t0" "${back:-$(now)}")")
    sleep 1
    t0=$(now); node_list > /dev/null; lists+=("$(elapsed "$t0")")
  done
  local list_s; list_s=$(printf "%s\n" "${lists[@]}" | median)
  # SIGINT -> the launcher logs "stopping all nodes" (it has handled the signal and sent every
  # node SIGTERM), then -> its exit (every node stopped, segments removed).
  local seen_s="" lines
  lines=$(wc -l < "$LOG")
  t0=$(now)
  kill -INT "$LAUNCHER"
  for ((k = 0; k < 2000; k++)); do
    if tail -n +"$((lines + 1))" "$LOG" | grep -q "launch: stopping all nodes (signal Interrupt)"; then
      seen_s=$(elapsed "$t0"); break
    fi
    sleep 0.005
  done
  wait "$LAUNCHER" || true
  local sigint_s; sigint_s=$(elapsed "$t0")
  [ -n "$idle" ] && kill "$idle" 2>/dev/null && wait "$idle" 2>/dev/null || true
  echo "$1 $(printf "%s\n" "${times[@]}" | median) $list_s ${seen_s:-?} $sigint_s"
}

EXTRA=("$@")
read -r _ r0 l0 h0 s0 < <(run normal 0)
read -r _ r1 l1 h1 s1 < <(run idle 1)
n=$(echo $NODES | wc -w)
echo "respawn (median of $n nodes, kill -> running, 0.5 s delay included): ${r0} s normally, ${r1} s with $CLIENTS idle clients"
echo "holo node list (median of $n): ${l0} s / ${l1} s; SIGINT -> 'stopping all nodes' logged: ${h0} s / ${h1} s;" \
     "SIGINT -> launcher exit (every node stopped): ${s0} s / ${s1} s"
awk -v a="$r0" -v b="$r1" -v c="$h0" -v d="$h1" -v e="$l0" -v f="$l1" \
  'BEGIN { exit !(b <= a + 0.1 && d <= c + 0.1 && f <= e + 0.1) }'
