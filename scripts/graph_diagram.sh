#!/usr/bin/env bash
# The node graph of the default launch file as docs/images/node_graph.{dot,svg}, drawn in
# docs/architecture.md. Needs a build (holo-launch and the node executables, default build/bin);
# the .svg needs Graphviz `dot`. --check compares with the committed files (CTest docs.node_graph).
#   scripts/graph_diagram.sh                       # regenerate, then commit docs/images/node_graph.*
#   scripts/graph_diagram.sh --check --bin-dir build/bin
# Options: scripts/graph_diagram.py --help.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
exec python3 "$here/graph_diagram.py" "$@"
