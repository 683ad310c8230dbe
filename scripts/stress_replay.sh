#!/usr/bin/env bash
# Stress test of the lockstep bag replay (tests/eval/replay_test.cpp): RUNS runs of the replay
# case (default 20), JOBS at a time (default 4), all starting from one cold cache (a fresh
# $HOLO_CACHE_DIR, so the tracers of parallel runs render and cache the same panorama at once),
# while HOGS busy loops (default: one per core) keep the CPUs busy. Each run replays the bag twice
# and checks that every frame is delivered and bit-identical between its two replays; this script
# then checks that the per-frame digests are identical across all runs.
# Prints one line per run and a summary; exits non-zero unless every run passed with one digest set.
#   scripts/stress_replay.sh            # the defaults above, on build/ (or $BUILD_DIR)
#   RUNS=8 JOBS=2 HOGS=0 scripts/stress_replay.sh
set -euo pipefail
cd "$(dirname "$0")/.."
build="${BUILD_DIR:-build}"
runs="${RUNS:-20}"
jobs="${JOBS:-4}"
hogs="${HOGS:-$(nproc)}"
bin="$(find "$build" -type f -name test_eval_replay -perm -u+x | head -1)"
if [ -z "$bin" ]; then
  echo "stress_replay: no test_eval_replay under $build (build the target test_eval_replay first)" >&2
  exit 2
fi
work="$(mktemp -d "${TMPDIR:-/tmp}/holo-stress-replay.XXXXXX")"
hog_pids=()
cleanup() {
  for p in "${hog_pids[@]}"; do kill "$p" 2>/dev/null || true; done
  if [ -z "${KEEP:-}" ]; then rm -rf "$work"; else echo "stress_replay: kept $work"; fi
}
trap cleanup EXIT
for _ in $(seq 1 "$hogs"); do
  ( while :; do :; done ) &
  hog_pids+=($!)
done

export HOLO_CACHE_DIR="$work/cache" STRESS_BIN="$bin" STRESS_WORK="$work"
run_one() {
  local i=$1 t0 rc
  t0=$(date +%s)
  set +e
  HOLO_REPLAY_DIGEST_FILE="$STRESS_WORK/digest_$i.txt" timeout 900 "$STRESS_BIN" \
    --gtest_filter='Replay.EveryFrameDeliveredAndBitIdenticalAcrossReplays' >"$STRESS_WORK/run_$i.log" 2>&1
  rc=$?
  set -e
  echo "$rc" >"$STRESS_WORK/rc_$i"
  echo "run $i: exit $rc, $(( $(date +%s) - t0 )) s"
}
export -f run_one

start=$(date +%s)
seq 1 "$runs" | xargs -P "$jobs" -I{} bash -c 'run_one {}'
wall=$(( $(date +%s) - start ))

passed=0
for i in $(seq 1 "$runs"); do
  if [ "$(cat "$work/rc_$i" 2>/dev/null)" = 0 ] && [ -s "$work/digest_$i.txt" ]; then
    passed=$((passed + 1))
  else
    echo "--- run $i failed; the end of its log:" >&2
    tail -20 "$work/run_$i.log" >&2 || true
  fi
done
sets=$(for f in "$work"/digest_*.txt; do [ -s "$f" ] && md5sum <"$f"; done | sort -u | wc -l)
echo "stress_replay: $passed of $runs runs delivered every frame bit-identically ($jobs at a time," \
     "$hogs CPU hog(s), cold cache), $sets distinct digest set(s) across runs, wall ${wall} s"
[ "$passed" -eq "$runs" ] && [ "$sets" -eq 1 ]
