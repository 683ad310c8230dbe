#!/usr/bin/env bash
# Runs the whole test suite (unit, integration, golden) on the build in build/.
set -euo pipefail
cd "$(dirname "$0")/.."
ctest --test-dir build -j"$(nproc)" --output-on-failure --timeout 600 "$@"
