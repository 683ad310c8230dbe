# bash completion for holo (shared/cli/README.md, "Bash completion"). Load it with
#   source build/share/bash-completion/completions/holo
# or install it as /usr/share/bash-completion/completions/holo (cmake --install does).
# The words come from the programs themselves, so they never drift from the parsers: `holo
# --complete` lists the verbs, `holo VERB --complete [SUB_VERB]` a verb's sub-verbs and options
# (shared/cli/common/args.hpp). Topic and node names come from the running launch (`holo topic
# list`, `holo node list`, one second at most); paths complete as files.

_holo_column1() {
    # The first column of a table without its header line.
    "$@" 2>/dev/null | awk 'NR > 1 && $1 !~ /^-/ { print $1 }'
}

_holo() {
    local cur=${COMP_WORDS[COMP_CWORD]}
    local holo=${COMP_WORDS[0]}
    COMPREPLY=()
    if ((COMP_CWORD == 1)); then
        COMPREPLY=($(compgen -W "$("$holo" --complete 2>/dev/null)" -- "$cur"))
        return 0
    fi
    local verb=${COMP_WORDS[1]} sub=""
    ((COMP_CWORD >= 3)) && sub=${COMP_WORDS[2]}
    local words
    words=$("$holo" "$verb" --complete "$sub" 2>/dev/null)
    local subverbs
    subverbs=$(grep -v '^-' <<<"$words")
    if [[ $cur == -* ]]; then
        COMPREPLY=($(compgen -W "$(grep '^-' <<<"$words")" -- "$cur"))
        return 0
    fi
    if ((COMP_CWORD == 2)) && [[ -n $subverbs ]]; then
        COMPREPLY=($(compgen -W "$subverbs" -- "$cur"))
        return 0
    fi
    if ((COMP_CWORD == 3)); then
        case "$verb $sub" in
            "topic info" | "topic hz" | "topic bw" | "topic echo")
                COMPREPLY=($(compgen -W "$(_holo_column1 "$holo" topic --timeout 1 list)" -- "$cur"))
                return 0
                ;;
            "node info" | "node restart" | "node stop" | "node start" | "param list" | "param get" | "param set")
                COMPREPLY=($(compgen -W "$(_holo_column1 "$holo" node --timeout 1 list)" -- "$cur"))
                return 0
                ;;
        esac
    fi
    COMPREPLY=($(compgen -f -- "$cur"))
    return 0
}

complete -o filenames -F _holo holo build/bin/holo ./build/bin/holo
