#!/usr/bin/env bash
# FFmpeg is opened when a movie or GIF is made (media/src/av_api.hpp), not at start: commands
# that write none (--version, check) succeed without loading it and the ~90 libraries it
# brings, and `run` with the case's movie loads it. glibc's loader names every library it opens
# under LD_DEBUG=files.
# Usage: ffmpeg_on_use_test.sh SPHMOVIE CASE OUTDIR
set -u
T=$1
CASE=$2
OUT=$3
fail() { echo "FAIL: $*"; exit 1; }
loads() { # loads WHAT COMMAND...: runs it (it must succeed); true when it opened libavcodec
    local what=$1 log
    shift
    log=$(LD_DEBUG=files "$@" 2>&1) || fail "$what failed: $log"
    grep -q 'file=libavcodec' <<< "$log"
}
loads "--version" "$T" --version && fail "--version loaded libavcodec"
loads "check" "$T" check "$CASE" && fail "check loaded libavcodec"
loads "run" "$T" run "$CASE" -o "$OUT" --force -q --quality draft --set time.end=0.02 ||
    fail "a run with a movie did not load libavcodec"
echo "ok: libavcodec only for the run with a movie"
