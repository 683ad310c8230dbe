#!/usr/bin/env bash
# Idle control clients against a running launch (docs/reliability.md, "Launcher and supervisor"):
# CLIENTS connections that never send a request, reopened as the launcher closes them (after its
# 1 s request deadline), must not delay a respawn or SIGINT by more than 100 ms. Runs the launch
# twice, without and with the clients; per run: SAMPLES SIGKILLs of NODE timed kill -> running
# again, `holo node list` answered, then SIGINT timed to the launcher's exit.
#   scripts/fault_clients.sh                                   # the default exhibit
#   LAUNCH_FILE=launch/demo.yaml NODE=relay scripts/fault_clients.sh
# Environment: CLIENTS (100), SAMPLES (10), NODE (point_cloud_merger), LAUNCH_FILE; extra arguments
# go to the launch file.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/fault_lib.sh
CLIENTS="${CLIENTS:-100}"
SAMPLES="${SAMPLES:-10}"
NODE="${NODE:-point_cloud_merger}"

# idle_clients SOCKET COUNT: holds COUNT idle connections until killed.
idle_clients() {
  python3 - "$1" "$2" <<'EOF'
import socket, sys, time
path, n = sys.argv[1], int(sys.argv[2])
def conn():
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    s.connect(path)
    s.setblocking(False)
    return s
socks = [conn() for _ in range(n)]
while True:
    for i, s in enumerate(socks):
        try:
            if s.recv(1, socket.MSG_PEEK) == b"":
                s.close(); socks[i] = conn()
        except BlockingIOError:
            pass
    time.sleep(0.02)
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
  local times=() k r pid t0 back
  for ((k = 0; k < SAMPLES; k++)); do
    until all_running; do sleep 0.2; done
    r=$(row "$NODE"); pid="${r##* }"
    t0=$(now)
    kill -KILL "$pid"
    back=$(wait_back "$NODE" "$pid" 30)
    times+=("$(elapsed "$t0" "${back:-$(now)}")")
    sleep 1
  done
  t0=$(now); node_list > /dev/null; local list_s; list_s=$(elapsed "$t0")
  t0=$(now)
  kill -INT "$LAUNCHER"
  wait "$LAUNCHER" || true
  local sigint_s; sigint_s=$(elapsed "$t0")
  [ -n "$idle" ] && kill "$idle" 2>/dev/null && wait "$idle" 2>/dev/null || true
  echo "$1 $(printf "%s\n" "${times[@]}" | median) $list_s $sigint_s"
}

EXTRA=("$@")
read -r _ r0 l0 s0 < <(run normal 0)
read -r _ r1 l1 s1 < <(run idle 1)
echo "respawn of $NODE (median of $SAMPLES, kill -> running): ${r0} s normally, ${r1} s with $CLIENTS idle clients"
echo "holo node list: ${l0} s / ${l1} s; SIGINT -> launcher exit: ${s0} s / ${s1} s"
awk -v a="$r0" -v b="$r1" -v c="$s0" -v d="$s1" 'BEGIN { exit !(b <= a + 0.1 && d <= c + 0.1) }'
