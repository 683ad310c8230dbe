#!/usr/bin/env bash
# Configures (Release, Ninja, with the libFuzzer targets that the suite runs for a bounded time)
# and builds everything into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DHOLO_BUILD_FUZZERS=ON "$@"
cmake --build build -j"$(nproc)"
