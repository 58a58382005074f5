#!/usr/bin/env bash
# The progress line of `sphmovie run` on a terminal (a pseudo-terminal from script(1)): cursor
# codes only where TERM supports them (TERM=dumb or unset: plain lines), and no rate or ETA until
# one can be measured (never "1000000000 steps/s, ETA 0 s" on the first update).
# Usage: progress_test.sh SPHMOVIE CASE OUTDIR
set -uo pipefail
S=$(realpath "$1") CASE=$(realpath "$2") OUT=$3
rm -rf "$OUT" && mkdir -p "$OUT" && cd "$OUT" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
if ! command -v script > /dev/null; then
    echo "script(1) (util-linux) is not installed: progress on a terminal not tested"
    exit 0
fi
ARGS="--set time.end=0.05 --set time.relax=0 --set particles.dx=0.05 --set output.times=[] --set output.movie=false"
for term in dumb unset xterm; do
    if [ $term = unset ]; then
        env -u TERM script -qec "$S run $CASE $ARGS -o run_$term" /dev/null > $term.txt || fail "TERM=$term: exit $?"
    else
        TERM=$term script -qec "$S run $CASE $ARGS -o run_$term" /dev/null > $term.txt || fail "TERM=$term: exit $?"
    fi
    grep -q 't = 0' $term.txt || fail "TERM=$term: no progress line: $(cat -A $term.txt)"
    first=$(tr '\r' '\n' < $term.txt | grep -m1 't = ')
    echo "TERM=$term, first update: $first"
    case $first in *"measuring the rate"*) ;; *) fail "TERM=$term: the first update shows a rate: $first" ;; esac
    if [ $term = xterm ]; then
        grep -q $'\033\\[K' $term.txt || fail "TERM=xterm: the line is not rewritten in place"
    else
        ! grep -q $'\033' $term.txt || fail "TERM=$term: ANSI control codes in the output: $(cat -A $term.txt | head -5)"
    fi
done
! grep -q '[0-9]\{9,\} steps/s' ./*.txt || fail "an unmeasured rate (1e9 steps/s)"
echo "progress tests passed"
