#!/bin/sh
# The quality governor's chart (docs/perf/governor.md): runs the governor test in its tracing mode
# (longer phases, plus the calibrated level without the governor under the same hog) and plots
# frame time and chosen level over time. Run from the repository root after a build:
#   scripts/perf/governor_chart.sh [build]
set -e
build=${1:-build}
HOLO_GOVERNOR_TRACE=docs/perf/governor_trace.csv "$build/tests/test_governor_graph"
/usr/bin/python3 scripts/perf/governor_chart.py docs/perf/governor_trace.csv docs/perf/governor.png
echo "docs/perf/governor_trace.csv, docs/perf/governor.png"
