#!/usr/bin/env bash
# Without FFmpeg (its libavutil hidden by a bind mount in a user namespace of its own), `run`
# with the case's movie stops before its first step with exit 4 (a file-system fault, as for any
# library or file that cannot be read), a message naming the library and the fixes, and
# run.json saying "failed"; the same run without a movie or GIF still runs. Skipped (77) where
# user namespaces or mounts are not allowed.
# Usage: no_ffmpeg_test.sh SPHMOVIE CASE OUTDIR
set -u
T=$1
CASE=$2
OUT=$3
rm -rf "$OUT"
mkdir -p "$OUT"
fail() { echo "FAIL: $*"; exit 1; }
RUN=(run "$CASE" --force -q --quality draft --set time.end=0.02)
# The library the program opens, and the file behind it.
soname=$(LD_DEBUG=files "$T" "${RUN[@]}" -o "$OUT/probe" 2>&1 | grep -o 'file=libavutil\.so\.[0-9]*' |
    head -1 | cut -d= -f2)
[ -n "$soname" ] || fail "a run with a movie did not open libavutil"
lib=$(ldconfig -p | sed -n "s/^[[:space:]]*$soname (.*) => //p" | head -1)
lib=$(readlink -f "$lib")
[ -f "$lib" ] || fail "no file for $soname"
unshare -rm true 2> /dev/null || { echo "unshare -rm is not allowed here: skipped"; exit 77; }
hidden() { unshare -rm sh -c 'mount --bind /dev/null "$1" && shift && exec "$@"' sh "$lib" "$@"; }

out=$(hidden "$T" "${RUN[@]}" -o "$OUT/movie" 2>&1)
rc=$?
echo "$out"
[ $rc = 4 ] || fail "exit $rc, expected 4"
for text in "sphmovie: error: cannot load FFmpeg's $soname" "output.movie = false"; do
    grep -qF "$text" <<< "$out" || fail "no '$text' in the output"
done
grep -q '"status": "failed"' "$OUT/movie/run.json" || fail "run.json does not say failed"
[ ! -e "$OUT/movie/movie.mp4" ] || fail "a movie was written"

hidden "$T" "${RUN[@]}" -o "$OUT/no_movie" --set output.movie=false > /dev/null 2>&1 ||
    fail "the run without a movie failed without FFmpeg"
echo "ok: without $soname a movie is refused with its fixes, and a run without one runs"
