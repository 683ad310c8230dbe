#!/usr/bin/env bash
# CTest cli.completion: the bash completion script (shared/cli/completion/holo.bash, as the build
# copies it) completes holo's verbs, sub-verbs and options from the real binaries.
#   completion_test.sh BUILD/bin/holo BUILD/share/bash-completion/completions/holo
set -u
holo=$1
script=$2
# shellcheck source=/dev/null
source "$script" || { echo "cannot source $script"; exit 1; }
failures=0

# complete WORDS... : COMPREPLY for the command line "WORDS" with the cursor on the last word.
complete_line() {
    COMP_WORDS=("$holo" "$@")
    COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
    COMPREPLY=()
    _holo
    printf '%s\n' "${COMPREPLY[@]}" | sort | tr '\n' ' ' | sed 's/ $//'
}

expect() {  # expect "WANTED" WORDS... : every word of WANTED is offered
    local wanted=$1
    shift
    local got
    got=$(complete_line "$@")
    for w in $wanted; do
        if ! grep -qw -- "$w" <<<"$got"; then
            echo "FAIL: 'holo $*<TAB>' offers [$got], missing '$w'"
            failures=$((failures + 1))
        fi
    done
}

expect_exactly() {  # expect_exactly "WANTED" WORDS...
    local wanted=$1
    shift
    local got
    got=$(complete_line "$@")
    if [[ $got != "$wanted" ]]; then
        echo "FAIL: 'holo $*<TAB>' offers [$got], expected [$wanted]"
        failures=$((failures + 1))
    fi
}

expect "bag calibrate eval launch node param scene topic zed2" ""
expect_exactly "topic" to
expect_exactly "bw echo hz info list" topic ""
expect_exactly "info launches list restart start stop" node ""
expect_exactly "get list set" param ""
expect_exactly "export info play record recover" bag ""
expect_exactly "--count" topic echo --c
expect "--duration --all --output --profile --attach" bag record --
expect "--launch --socket --timeout" node --
expect "--launch --socket --timeout --duration" topic hz demo/pattern --
expect "--check --print --clean --name --prefix --duration" launch --
expect "--reload-params --socket" node restart relay --
# A launch file completes as a path.
here=$(mktemp -d)
touch "$here/demo_graph.yaml"
expect_exactly "$here/demo_graph.yaml" launch "$here/demo_g"
rm -rf "$here"

if ((failures)); then
    echo "$failures completion check(s) failed"
    exit 1
fi
echo "completion: all checks passed"
