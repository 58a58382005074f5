#!/usr/bin/env bash
# `sphmovie completion bash`: the script it prints loads in bash and completes commands, options,
# --quality presets and case keys after --set/--vary (from `sphmovie keys`), as a user's TAB
# would. Usage: completion_test.sh SPHMOVIE OUTDIR
set -uo pipefail
S=$(realpath "$1") OUT=$2
rm -rf "$OUT" && mkdir -p "$OUT" && cd "$OUT" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }

"$S" completion bash > sphmovie-completion.bash || fail "completion bash: exit $?"
bash -n sphmovie-completion.bash || fail "the script is not valid bash"
grep -q 'source <(sphmovie completion bash)' sphmovie-completion.bash || fail "no install note in the header"
# shellcheck disable=SC1091
source ./sphmovie-completion.bash
complete -p sphmovie | grep -q _sphmovie || fail "no 'complete' registration"

# complete WORD...: COMPREPLY for the command line "WORD..." with the cursor on the last word.
complete_line() {
    COMP_WORDS=("$S" "$@")
    COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
    COMPREPLY=()
    _sphmovie 2> /dev/null
    printf '%s\n' "${COMPREPLY[@]}"
}
# (The completions are captured first: grep -q closing the pipe early would fail under pipefail.)
expect() { # expect WORD LINE...: WORD is among the completions of LINE
    local want=$1 got; shift
    got=$(complete_line "$@")
    grep -qxF -- "$want" <<< "$got" || fail "'$*' does not complete to '$want' (got: $(tr '\n' ' ' <<< "$got"))"
}
expect_not() {
    local unwanted=$1 got; shift
    got=$(complete_line "$@")
    ! grep -qxF -- "$unwanted" <<< "$got" || fail "'$*' completes to '$unwanted'"
}

expect run r
expect render r
expect sweep ""
expect completion comp
expect --version --ver
expect --quiet run --q
expect --threads run x.toml --th
expect --threshold diff --thr
expect --vary sweep --va
expect_not --vary run --va
expect physics.alpha= run x.toml --set physics.al
expect time.cfl= sweep x.toml --vary time.c
expect fluid.0.min= check x.toml --set fluid.0.m
expect paper run x.toml --quality p
expect bash completion b
expect diff help d
mkdir -p cases_dir && : > cases_dir/a.toml && : > cases_dir/b.png
expect cases_dir/a.toml run cases_dir/
expect_not cases_dir/b.png run cases_dir/
expect cases_dir/b.png diff cases_dir/
echo "completion tests passed"
