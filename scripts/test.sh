#!/usr/bin/env bash
# Runs the whole test suite (unit, integration, golden) on the build in build/ (or $BUILD_DIR).
# A skip is not a pass: the set-up installs every input, so any skipped test fails the run, listed
# by name. The last line counts passed, failed and skipped tests.
set -uo pipefail
cd "$(dirname "$0")/.."
build="${BUILD_DIR:-build}"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
ctest --test-dir "$build" -j"$(nproc)" --output-on-failure --timeout 600 "$@" 2>&1 | tee "$log"
status=${PIPESTATUS[0]}

total=$(sed -nE 's/.*tests passed, ([0-9]+) tests failed out of ([0-9]+).*/\2/p' "$log" | tail -1)
failed=$(sed -nE 's/.*tests passed, ([0-9]+) tests failed out of ([0-9]+).*/\1/p' "$log" | tail -1)
skipped=$(grep -cE '^[[:space:]]*[0-9]+ - .*\(Skipped\)$' "$log" || true)
if [ -z "$total" ]; then
  echo "scripts/test.sh: ctest printed no summary (exit $status)" >&2
  exit 1
fi
if [ "$skipped" -gt 0 ]; then
  echo "scripts/test.sh: $skipped test(s) skipped; a skip is not a pass (the set-up installs every input):" >&2
  grep -E '^[[:space:]]*[0-9]+ - .*\(Skipped\)$' "$log" >&2
  [ "$status" -eq 0 ] && status=1
fi
# ctest's pass count includes skipped tests.
echo "tests: $((total - failed - skipped)) passed, $failed failed, $skipped skipped"
exit "$status"
