#!/usr/bin/env bash
# The main job: the default exhibit (launch/synthetic.yaml: living_room with the vase; four
# synthetic camera drivers, the foreground nodes, the merger, the reflection tracer and the
# compositor, each its own process), headless. Writes
#   out/views/display_*.png   the four pyramid views laid out for the screen under the pyramid, one
#                             PNG per WRITE_EVERY (default 10) displayed frames
#   out/timing.txt            per node: frames and rate over the measured window, then the
#                             launcher's full report (state, rate, drops, per-step milliseconds)
#   out/launch.log            every node's log, prefixed with its name
# Order: `holo scene cache` renders the synthetic cameras' frames first (once per exhibit, with a
# progress line; later runs find the cache complete), then the graph starts; the measured window
# of RUN_SECONDS (default 20) begins when every camera driver publishes and the first view is
# written (at most START_TIMEOUT, default 300 s, after the launch). The run fails, naming the
# node, when any node delivered nothing in the window.
# Extra arguments go to the launch file, e.g. method:=ibl, exhibit:=configs/exhibits/kitchen.yaml,
# display:=window, eye_tracking:=true (four eye trackers, views follow the eyes).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${OUT_DIR:-out}"
seconds="${RUN_SECONDS:-20}"
start_timeout="${START_TIMEOUT:-300}"
name="main_job_$$"
holo=build/bin/holo

exhibit=configs/exhibits/living_room.yaml
start_frame=0
frames=0
for a in "$@"; do
  case "$a" in
    exhibit:=*) exhibit="${a#exhibit:=}" ;;
    start_frame:=*) start_frame="${a#start_frame:=}" ;;
    frames:=*) frames="${a#frames:=}" ;;
  esac
done
cache_args=(--start "$start_frame")
[ "$frames" != 0 ] && cache_args+=(--frames "$frames")
t0=$(date +%s)
"$holo" scene cache "$exhibit" "${cache_args[@]}"

rm -rf "$out"
mkdir -p "$out/views"
views_dir="$(cd "$out/views" && pwd)"
# Live run: the merger pairs the cameras' frames by capture stamp (seq pairing is for lockstep
# replay) and waits at most 40 ms for a late camera, as launch/living_room.yaml does; the cameras
# are paced on the tracer's output, so no node works on frames no view will use; a PNG of every
# WRITE_EVERY-th displayed frame (encoding the 1536x1536 canvas is most of the compositor's CPU
# when it writes every frame: docs/perf/graph.md).
"$holo" launch launch/synthetic.yaml output_dir:="$views_dir" loop:=true merge_sync:=stamp merge_deadline_ms:=40 \
    pace_topic:=tracer/views write_every:="${WRITE_EVERY:-10}" "$@" \
    --name "$name" > "$out/launch.log" 2>&1 &
launcher=$!
trap 'kill -INT $launcher 2>/dev/null || true' INT TERM EXIT

list() { "$holo" node list --launch "$name" --timeout 5 2>/dev/null || true; }
views() { find "$out/views" -name '*.png' | wc -l; }
# Every camera_driver row with a rate above 0, and exactly four of them.
cameras_live() { list | awk '$1 ~ /^camera_driver/ { n++; if ($5 + 0 > 0) live++ } END { exit !(n == 4 && live == 4) }'; }
waited=0
until [ "$(views)" -gt 0 ] && cameras_live; do
  if ! kill -0 "$launcher" 2>/dev/null; then
    echo "the launch ended before its first view; see $out/launch.log" >&2
    tail -20 "$out/launch.log" >&2
    exit 1
  fi
  if [ "$waited" -ge "$start_timeout" ]; then
    echo "no view and four live cameras within ${start_timeout} s of the launch; see $out/launch.log" >&2
    list >&2
    exit 1
  fi
  sleep 1
  waited=$((waited + 1))
done
echo "graph live ${waited} s after the launch; measuring ${seconds} s"
before="$(list)"
sleep "$seconds"
after="$("$holo" node list -v --launch "$name" --timeout 5 2>&1 || true)"
kill -INT "$launcher" 2>/dev/null || true
status=0
wait "$launcher" || status=$?
trap - INT TERM EXIT

# Frames and rate of every node over the window: the FRAMES column at its end minus at its start.
# Node rows start with a lower-case name (the header and the step/port lines do not).
window="$(awk -v s="$seconds" 'NR == FNR { if ($1 ~ /^[a-z]/) f[$1] = $6; next }
    ($1 in f) { printf "%-24s %10d %10.1f\n", $1, $6 - f[$1], ($6 - f[$1]) / s }' \
    <(echo "$before") <(echo "$after" | grep -E '^[a-z]'))"
{
  echo "measured window: ${seconds} s, from ${waited} s after the launch; $(date -u +%FT%TZ)"
  printf '%-24s %10s %10s\n' NODE FRAMES RATE_HZ
  echo "$window"
  echo
  echo "$after"
} > "$out/timing.txt"
# The cameras' spread: paced on the tracer's views, the four publish at one rate.
cameras="$(echo "$window" | awk '$1 ~ /^camera_driver/ { n++; r = $3 + 0; if (n == 1 || r < lo) lo = r; if (n == 1 || r > hi) hi = r }
    END { if (!n) exit; s = 0; if (hi > 0) s = 100 * (hi - lo) / hi
          printf "%d cameras, %.1f to %.1f Hz (spread %.0f %% of the fastest)", n, lo, hi, s }')"
starved=$(echo "$window" | awk '$2 + 0 == 0 { printf "%s ", $1 }')
nodes=$(echo "$window" | grep -c . || true)

views=$(views)
echo "views written: $views PNG in $out/views/ (launch exit $status); total $(( $(date +%s) - t0 )) s"
echo "timing report: $out/timing.txt"
sed -n '2,/^$/p' "$out/timing.txt"
echo "$cameras"
if [ "$nodes" -eq 0 ]; then
  echo "the launcher reported no node at the end of the window; see $out/launch.log" >&2
  exit 1
fi
if [ -n "$starved" ]; then
  echo "these nodes delivered no frame in the measured window: $starved(see $out/launch.log)" >&2
  exit 1
fi
if [ "$status" -ne 0 ] || [ "$views" -eq 0 ]; then
  echo "the exhibit did not produce its views; see $out/launch.log" >&2
  exit 1
fi
