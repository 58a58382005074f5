#!/usr/bin/env bash
# Disk full: a run writing into a 200 KiB tmpfs must stop with exit 4 naming the file, keep
# metrics.csv whole (every row complete: no record cut mid-number) and leave no temporary file.
# Needs permission to mount a tmpfs (root); elsewhere it says so and passes as skipped (ctest
# SKIP_RETURN_CODE 77). Usage: disk_full_test.sh SPHMOVIE CASE
set -uo pipefail
EXE=$1 CASE=$2
MNT=$(mktemp -d)
if ! mount -t tmpfs -o size=200k tmpfs "$MNT" 2> /dev/null; then
    echo "SKIPPED: cannot mount a tmpfs here (needs root); the disk-full test did not run"
    rmdir "$MNT"
    exit 77
fi
trap 'umount "$MNT"; rmdir "$MNT"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$EXE" run "$CASE" -o "$MNT/run" -q -j 1 --set particles.dx=0.02 --set time.relax=0 \
    --set output.movie=false --set output.vtk=false --set output.frame_interval=0 \
    --set 'output.times=[0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]' --set output.metrics_interval=0.0005 \
    2> "$MNT/err.txt" && fail "a full disk was not noticed"
rc=$?
cat "$MNT/err.txt" >&2
[ $rc = 4 ] || fail "exit $rc, expected 4"
grep -q 'disk full' "$MNT/err.txt" || fail "the message does not say disk full"
[ -z "$(find "$MNT/run" -name '*.tmp')" ] || fail "temporary files left: $(find "$MNT/run" -name '*.tmp')"
python3 - "$MNT/run/metrics.csv" <<'PY' || fail "metrics.csv has a torn row"
import sys
text = open(sys.argv[1]).read()
rows = text.split("\n")
assert text.endswith("\n"), "last row cut"
n = len(rows[0].split(","))
assert all(len(r.split(",")) == n for r in rows[1:-1]), "a row with missing fields"
print(f"metrics.csv: {len(rows) - 2} whole rows")
PY
echo "disk-full test passed"
