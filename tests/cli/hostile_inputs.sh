#!/usr/bin/env bash
# Hostile inputs through the real command line: case files, --set values, PNGs, damaged run
# directories, usage errors, output locations that cannot be written and exhausted resources.
# Each row of the table below gives the exit code, a text the output must contain and the command;
# every failing row must also print one "sphmovie: error:" line, no C++ type name, and finish
# within the timeout (a FIFO or /dev/zero must not hang). The exit codes are those of
# `sphmovie help`: 0 ok, 1 images differ, 2 bad input or usage, 4 file-system fault, 6 resources.
# Usage: hostile_inputs.sh SPHMOVIE CASE OUTDIR
set -uo pipefail
S=$(realpath "$1") CASE=$(realpath "$2") OUT=$3
umount "$OUT/read_only" 2> /dev/null # left mounted by an interrupted run
rm -rf "$OUT" && mkdir -p "$OUT" && cd "$OUT" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v python3 > /dev/null || fail "python3 is needed to write the fixtures (scripts/setup.sh installs it)"

# --- fixtures ------------------------------------------------------------------------------
TINY=(--set time.end=0.02 --set time.relax=0 --set particles.dx=0.05 --set 'output.times=[0.02]'
      --set output.movie=false --set output.vtk=false -q)
"$S" run "$CASE" "${TINY[@]}" -o good_run > good_run.log 2>&1 || { cat good_run.log; fail "tiny run"; }
SNAP=good_run/snapshots/00000.sphsnap
[ -f "$SNAP" ] || fail "the tiny run wrote no $SNAP"
for d in zero_count huge_count nan_time inf_bounds nan_x kind7 truncated bad_magic no_snapshot \
         no_case; do
    cp -r good_run "run_$d"
done
rm run_no_snapshot/snapshots/00000.sphsnap run_no_case/case.toml

mkfifo fifo.toml fifo.png
mkdir dir.toml dir.png
: > empty.png
echo "not an image" > text.png
touch a_file
python3 - "$CASE" "$SNAP" << 'EOF'
import struct, sys, zlib
case, snap = sys.argv[1], sys.argv[2]
text = open(case).read()
open("big.toml", "w").write(text + ("# padding\n" * 120000))       # > 1 MiB, valid TOML
open("nul.toml", "w").write(text + "\0\n")
open("garbage.toml", "wb").write(bytes(range(1, 256)) * 4)          # no NUL: the parser refuses it
open("misspelt_table.toml", "w").write(text + "\n[phsyics]\nalpha = 0.1\n")

def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
def png(w, h, colour, depth, rows, extra=b""):
    ihdr = struct.pack(">IIBBBBB", w, h, depth, colour, 0, 0, 0)
    raw = b"".join(b"\0" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + extra +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
W, H = 8, 6
grey = [[(17 * (x + y)) % 256 for x in range(W)] for y in range(H)]
rgb = [bytes(v for g in row for v in (g, g, g)) for row in grey]
open("rgb.png", "wb").write(png(W, H, 2, 8, rgb))
open("rgba.png", "wb").write(png(W, H, 6, 8, [bytes(v for g in row for v in (g, g, g, 255)) for row in grey]))
open("grey.png", "wb").write(png(W, H, 0, 8, [bytes(row) for row in grey]))
open("grey16.png", "wb").write(png(W, H, 0, 16, [b"".join(struct.pack(">H", g * 257) for g in row) for row in grey]))
levels = sorted({g for row in grey for g in row})
plte = chunk(b"PLTE", b"".join(bytes((g, g, g)) for g in levels))
open("palette.png", "wb").write(png(W, H, 3, 8, [bytes(levels.index(g) for g in row) for row in grey], plte))
open("small.png", "wb").write(png(4, 4, 2, 8, [bytes(12) for _ in range(4)]))
other = [bytes(255 - v for v in r) for r in rgb]
open("other.png", "wb").write(png(W, H, 2, 8, other))
# 30000 x 30000 in a file of about 74 bytes: the pixel count is refused from the header.
huge = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 30000, 30000, 8, 2, 0, 0, 0)) + \
    chunk(b"IDAT", zlib.compress(b"\0")) + chunk(b"IEND", b"")
open("huge.png", "wb").write(huge)
good = open("rgb.png", "rb").read()
open("truncated.png", "wb").write(good[: len(good) - 20])
bad = bytearray(good); bad[29] ^= 0xFF                                  # IHDR's CRC
open("bad_crc.png", "wb").write(bytes(bad))

# The table's out-of-memory row (below): 11 M particles at dx = 0.00015 m peak at 890 MB, beyond
# the 600 MB it allows (dx = 0.0002 m, 6.25 M particles, peaks at 520 MB once FFmpeg is no longer
# mapped at start: too close to the limit to test it).
# Damaged snapshots (docs/FORMATS.md, version 2): header fields at fixed offsets (h and the
# kernel after the bounds), then two strings, n, arrays.
data = bytearray(open(snap, "rb").read())
off = 89
for _ in range(2):
    off += 4 + struct.unpack_from("<I", data, off)[0]
n_at = off
n = struct.unpack_from("<Q", data, n_at)[0]
x_at = n_at + 8
kind_at = x_at + 6 * 8 * n
def damaged(name, edit):
    d = bytearray(data); edit(d)
    open(f"run_{name}/snapshots/00000.sphsnap", "wb").write(bytes(d))
damaged("zero_count", lambda d: struct.pack_into("<Q", d, n_at, 0))
damaged("huge_count", lambda d: struct.pack_into("<Q", d, n_at, 1 << 40))
damaged("nan_time", lambda d: struct.pack_into("<d", d, 8, float("nan")))
damaged("inf_bounds", lambda d: struct.pack_into("<d", d, 64, float("inf")))
damaged("nan_x", lambda d: struct.pack_into("<d", d, x_at + 8 * 3, float("nan")))
damaged("kind7", lambda d: d.__setitem__(kind_at + 1, 7))
damaged("truncated", lambda d: d.__delitem__(slice(len(d) - 100, len(d))))
damaged("bad_magic", lambda d: d.__setitem__(slice(0, 8), b"NOTASNAP"))
EOF
[ $? = 0 ] || fail "fixtures"

# An interrupted run (SIGINT once its checkpoints have started; a checkpoint every 0.01 s) and
# copies of it whose files do not belong with the checkpoint: a metrics row cut short, an index
# that lost its last snapshot, another case's metrics columns, another run's run.json, a
# checkpoint that is a directory or a FIFO.
SLOW=(--set time.end=5 --set time.relax=0 --set particles.dx=0.02 --set output.movie=false
      --set output.vtk=false --set output.checkpoint_interval=0.01
      --set 'output.times=[0.01,0.02,0.03,4]' -q)
"$S" run "$CASE" "${SLOW[@]}" -o stopped > stopped.log 2>&1 &
pid=$!
for _ in $(seq 300); do
    grep -q '^0.05,' stopped/metrics.csv 2> /dev/null && break
    sleep 0.1
done
kill -INT $pid
wait $pid
[ $? = 130 ] && [ -f stopped/checkpoint.sphchk ] || { cat stopped.log; fail "the interrupted fixture run"; }
for d in torn_row short_index other_columns other_json checkpoint_dir checkpoint_fifo; do
    cp -r stopped "resume_$d"
done
python3 - << 'PYEOF'
import json
t = open("resume_torn_row/metrics.csv").read().rstrip("\n")
open("resume_torn_row/metrics.csv", "w").write(t[: t.rindex(",")] + "\n")   # the last cell gone
open("torn_line.txt", "w").write(str(len(t.splitlines())))                      # its line number
lines = open("resume_short_index/snapshots/index.csv").read().splitlines()
open("resume_short_index/snapshots/index.csv", "w").write("\n".join(lines[:-1]) + "\n")
head, rest = open("resume_other_columns/metrics.csv").read().split("\n", 1)
open("resume_other_columns/metrics.csv", "w").write(head.replace("front_x", "bore_x") + "\n" + rest)
j = json.load(open("good_run/run.json"))
j["status"] = "interrupted"
json.dump(j, open("resume_other_json/run.json", "w"))
PYEOF
[ $? = 0 ] || fail "the resume fixtures"
TORN_LINE=$(cat torn_line.txt)
rm resume_checkpoint_dir/checkpoint.sphchk resume_checkpoint_fifo/checkpoint.sphchk
mkdir resume_checkpoint_dir/checkpoint.sphchk
mkfifo resume_checkpoint_fifo/checkpoint.sphchk
# A planned sweep run whose case.toml was edited after planning, then run: --collect must not
# report it under its planned settings.
"$S" sweep "$CASE" --vary time.cfl=0.2 --set time.end=0.02 --set time.relax=0 \
    --set particles.dx=0.05 --plan edited_plan -q > /dev/null 2>&1 || fail "the sweep plan"
sed -i 's/^cfl = .*/cfl = 0.25/' edited_plan/runs/*/case.toml
grep -q '^cfl = 0.25$' edited_plan/runs/*/case.toml || fail "could not edit the planned case.toml"
SPHMOVIE_PYTHON=false "$S" sweep --plan edited_plan --task 1 -q > /dev/null 2>&1 ||
    fail "the edited plan's run"
printf '[case]\nname = "no_walls"\n[[fluid]]\nmin = [0.0, 0.0]\nmax = [0.2, 0.2]\n' > no_walls.toml
cp -r good_run plot_no_metrics && rm plot_no_metrics/metrics.csv
cp -r good_run plot_binary && head -c 2000 /dev/urandom > plot_binary/metrics.csv

# Checksums of what the rows below may read but must not change.
tree_sum() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 sha256sum); }
GOOD_SUM=$(tree_sum good_run) STOPPED_SUM=$(tree_sum stopped)

# --- the table: exit code | text the output must contain | command ($T is sphmovie under a
# timeout; a command is evaluated in a subshell, so a ulimit limits its own row only) ----------
T="timeout 30 $S"
RUN_ARGS="--set time.end=0.02 --set time.relax=0 --set particles.dx=0.05 -q"
RUN="$T run $CASE $RUN_ARGS"
TABLE=$(cat << EOF
2 | not a regular file (a device, FIFO or socket) | $T check fifo.toml
2 | not a regular file (a device, FIFO or socket) | $T check /dev/zero
2 | not a regular file (a directory)              | $T check dir.toml
2 | more than the limit of 1048576 bytes          | $T check big.toml
2 | holds NUL bytes                               | $T check nul.toml
2 | TOML syntax error                             | $T check garbage.toml
2 | did you mean 'physics'                        | $T check misspelt_table.toml
2 | no such file                                  | $T check no_such_case.toml
2 | is not a plain file name                      | $T check $CASE --set case.name=/abs/path
2 | is not a plain file name                      | $T check $CASE --set case.name=../..
2 | is not a plain file name                      | $T check $CASE --set case.name=a/b
2 | is not a plain file name                      | $T run $CASE --set case.name=.. -q
2 | particles.dx = nan is out of range            | $T check $CASE --set particles.dx=nan
2 | time.end = inf is out of range                | $T check $CASE --set time.end=inf
2 | must be a number                              | $T check $CASE --set time.cfl=abc
2 | expected key=value                            | $T check $CASE --set nokey
2 | did you mean 'physics.alpha'                  | $T check $CASE --set physics.alpah=0.1
2 | must be an array of numbers                   | $T check $CASE --set 'output.times=[0.1,"x"]'
2 | more than 2e+07 is not supported              | $T check $CASE --set particles.dx=0.0001
2 | fluid.0 lies outside the walls                | $T check $CASE --set 'fluid.0.min=[1.6,0.0]' --set 'fluid.0.max=[2.0,0.4]'
2 | more than the 5e+07 supported                 | $RUN --set 'wall.0.points=[[0,0.6],[0,0],[2e5,0],[2e5,0.6]]' --set particles.boundary_spacing=1 -o huge_domain
2 | refused before decoding                       | $T diff huge.png huge.png
2 | not a readable PNG                            | $T diff truncated.png rgb.png
2 | not a readable PNG                            | $T diff rgb.png bad_crc.png
2 | not a PNG file                                | $T diff text.png rgb.png
2 | not a PNG file                                | $T diff empty.png rgb.png
2 | is a directory                                | $T diff dir.png rgb.png
2 | is not a regular file                         | $T diff fifo.png rgb.png
2 | is not a regular file                         | $T diff /dev/zero rgb.png
2 | image sizes differ                            | $T diff rgb.png small.png
2 | --threshold 2: must lie in [0, 1]             | $T diff rgb.png rgb.png --threshold 2
0 | metric 0                                      | $T diff rgb.png rgba.png
0 | metric 0                                      | $T diff grey.png palette.png
0 | metric 0                                      | $T diff grey16.png rgba.png
1 | images differ                                 | $T diff rgb.png other.png
4 | particle count 0                              | $T render run_zero_count -q
4 | does not fit the                              | $T render run_huge_count -q
4 | time nan is not finite                        | $T render run_nan_time -q
4 | are not a finite rectangle                    | $T render run_inf_bounds -q
4 | particle 3: x = nan is not finite             | $T render run_nan_x -q
4 | particle 1: kind 7                            | $T render run_kind7 -q
4 | run_truncated/snapshots/00000.sphsnap         | $T render run_truncated -q
4 | bad magic                                     | $T render run_bad_magic -q
4 | run_no_snapshot/snapshots/00000.sphsnap       | $T render run_no_snapshot -q
2 | is not a sphmovie run directory               | $T render run_no_case -q
2 | is not a sphmovie run directory               | $T render no_such_run -q
2 | unknown command 'rnu' (did you mean 'run'?)   | $T rnu $CASE
2 | did you mean '--quiet'                        | $T run $CASE --quite
2 | unknown option '--bogus' for 'sphmovie run'   | $T run --bogus
2 | did you mean '--threshold'                    | $T diff rgb.png rgb.png --treshold 0.1
2 | a command is required                         | $T
2 | needs a case file                             | $T run
2 | sphmovie diff: b is required                  | $T diff rgb.png
2 | unknown command 'rnu'                         | $T help rnu
2 | only bash is supported                        | $T completion zsh
2 | 0 is not a count in 1..1024                   | $RUN -j 0 -o j0
2 | 100000 is not a count in 1..1024              | $RUN -j 100000 -o j100000
2 | abc is not a count in 1..1024                 | $RUN -j abc -o jabc
2 | 5000 is not a count in 1..1024                | $T sweep $CASE --vary time.cfl=0.1,0.2 --jobs 5000 -o sweep_jobs
2 | OMP_NUM_THREADS=100000                        | OMP_NUM_THREADS=100000 $RUN -o omp100000
4 | Not a directory                               | $RUN -o a_file/run
4 | /dev/null                                     | $RUN -o /dev/null
4 | /proc/no_such_dir                             | $RUN -o /proc/no_such_dir/run
4 | cannot write PNG a_file/diff.png              | $T diff rgb.png other.png --out a_file/diff.png
6 | out of memory                                 | ulimit -v 600000 ; $T check $CASE --set particles.dx=0.00015
6 | out of resources                              | ulimit -v 800000; OMP_STACKSIZE=200M $RUN -j 16 -o threads --set 'output.times=[]' --set output.movie=false
2 | --set physics.A=1e300: the step is at most the boundary force's step | $RUN --set physics.A=1e300 -o hang_A
2 | change physics.c0, or lower time.end          | $RUN --set physics.c0=1e300 -o hang_c0
2 | change time.dt, or lower time.end             | $RUN --set time.adaptive=false --set time.dt=1e-12 -o hang_dt
2 | physics.rho0 = 1e-300 is out of range         | $T check $CASE --set physics.rho0=1e-300
2 | render.pressure_range = [1000, 1000.0000000000001] is too narrow to draw | $T render good_run -q --set 'render.pressure_range=[1000,1000.0000000000001]'
2 | render.speed_range = [1, 1.0000000000000002] is too narrow to draw | $T render good_run -q --set 'render.speed_range=[1,1.0000000000000002]'
2 | render.density_range = [1000, 1000.0000000000001] is too narrow to draw | $T render good_run -q --set 'render.density_range=[1000,1000.0000000000001]' -o narrow_render
2 | render.pressure_range = [1000, 1000.0000000000001] is too narrow to draw | $RUN --set 'render.pressure_range=[1000,1000.0000000000001]' -o narrow_run
2 | output.times lists 101 figure panels; a figure sheet holds at most 100 | $T check $CASE --set "output.times=[$(seq -s, 0 0.001 0.1)]"
2 | -o stopped holds another run (status interrupted); its figure and movie would be replaced | $T render good_run -q -o stopped
0 | wrote fw_render/figure.png                    | $T render good_run --set output.figure_width_cm=8.5 -o fw_render
2 | output.figure_width_cm = 1 cm at output.figure_dpi = 300 is 118 pixels | $T render good_run --set output.figure_width_cm=1 -o fw_small
2 | wall.0.points: points 1 and 2 are the same point | $T check $CASE --set 'wall.0.points=[[0,0],[0,0]]'
2 | obstacle.0.vertices: the polygon's 3 points repeat one another | $T check $CASE --set 'obstacle.0.vertices=[[1,0],[1,0],[1,0]]'
2 | obstacle.0.vertices: the edge from point 1 to point 2 crosses | $T check $CASE --set obstacle.0.shape=polygon --set 'obstacle.0.vertices=[[1,0],[1.2,0.2],[1.2,0],[1,0.2]]'
3 | The case has no walls around its fluid        | $T run no_walls.toml --set time.end=1 --set particles.dx=0.05 --set output.movie=false --set output.vtk=false -q -o no_walls_run
4 | resume_torn_row/metrics.csv: line $TORN_LINE is not a whole row | $T run --resume resume_torn_row -q
4 | resume_short_index/snapshots/index.csv: it lists 2 snapshots up to the checkpoint | $T run --resume resume_short_index -q
4 | resume_other_columns/metrics.csv: its columns  | $T run --resume resume_other_columns -q
4 | resume_other_json/run.json: its settings are not those of | $T run --resume resume_other_json -q
4 | checkpoint.sphchk is not a regular file (a directory) | $T run --resume resume_checkpoint_dir -q
4 | checkpoint.sphchk is not a regular file (a device, FIFO or socket) | $T run --resume resume_checkpoint_fifo -q
2 | --resume continues the run in stopped itself: give no -o | $T run --resume stopped -o elsewhere -q
2 | sweep --collect DIR reads the plan in DIR     | $T sweep --collect edited_plan --vary time.cfl=0.1
5 | ran a case.toml other than the planned one    | SPHMOVIE_PYTHON=false $T sweep --collect edited_plan -q
4 | cannot write the output to standard output (No space left on device) | $T keys > /dev/full
4 | cannot write the output to standard output    | $T help > /dev/full
4 | cannot write the output to standard output    | $T completion bash > /dev/full
4 | cannot write the output to standard output    | $T check $CASE > /dev/full
4 | cannot write the output to standard output    | $T --version > /dev/full
4 | cannot write the output to standard output    | $T run --help > /dev/full
EOF
)

# Where the machine allows it: a directory this user may not write (as root, through setpriv as
# nobody: root writes anywhere) and a read-only file system (a tmpfs mounted read-only).
# nobody may be unable to reach the build (a clone in a 0700 folder: exit 126), so that row runs
# copies of sphmovie and the case from a folder in /tmp that anyone may enter, no_write in it.
PUBLIC=""
cleanup() {
    umount read_only 2> /dev/null
    [ -z "$PUBLIC" ] || rm -rf "$PUBLIC"
}
trap cleanup EXIT
AS_OTHER=""
if [ "$(id -u)" = 0 ]; then
    command -v setpriv > /dev/null && AS_OTHER="setpriv --reuid=65534 --regid=65534 --clear-groups"
else
    AS_OTHER=" "
fi
if [ -n "$AS_OTHER" ]; then
    PUBLIC=$(mktemp -d /tmp/sphmovie_no_write.XXXXXX) && chmod 755 "$PUBLIC" &&
        cp "$S" "$PUBLIC/sphmovie" && cp "$CASE" "$PUBLIC/case.toml" &&
        mkdir "$PUBLIC/no_write" && chmod 555 "$PUBLIC/no_write" ||
        fail "cannot set up $PUBLIC for the unwritable-directory row"
    # A sanitized build's suppression files sit in the clone too: the row reads copies of them.
    SAN_ENV=""
    for var in ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS; do
        opts=${!var-} rewritten=""
        [ -n "$opts" ] || continue
        IFS=: read -ra fields <<< "$opts"
        for f in "${fields[@]}"; do
            if [[ $f == suppressions=* ]]; then
                copy=$PUBLIC/$var.supp
                cp "${f#suppressions=}" "$copy" && chmod 644 "$copy" ||
                    fail "cannot copy ${f#suppressions=} for the unwritable-directory row"
                f=suppressions=$copy
            fi
            rewritten+=${rewritten:+:}$f
        done
        SAN_ENV+=" $var=$rewritten"
    done
    TABLE+=$'\n'"4 | Permission denied | cd $PUBLIC && $AS_OTHER env$SAN_ENV timeout 30 ./sphmovie run case.toml $RUN_ARGS -o no_write/run"
else
    echo "note: running as root without setpriv: the unwritable-directory row is left out"
fi
mkdir read_only
if mount -t tmpfs -o ro,size=64k tmpfs read_only 2> /dev/null; then
    TABLE+=$'\n'"4 | Read-only file system | $RUN -o read_only/run"
else
    echo "note: cannot mount a tmpfs here: the read-only file-system row is left out"
fi

# plot passes the plot script's exit code on (2 bad input, 4 a file it cannot read or write), and
# every format it lists writes; where sphmovie's Python (numpy, pandas, matplotlib) draws a plot.
if "$S" plot good_run -o plot_probe.png > /dev/null 2>&1; then
    TABLE+=$'\n'"4 | plot_no_metrics: no metrics.csv | $T plot plot_no_metrics"
    TABLE+=$'\n'"2 | plot_binary/metrics.csv: not a text file | $T plot plot_binary"
    TABLE+=$'\n'"2 | the profile compares a bore | $T plot good_run --bore-profile -o plot_bore.png"
    TABLE+=$'\n'"2 | unknown image format 'jpg' | $T plot good_run -o plot.jpg"
    for ext in png pdf svg svgz eps ps; do
        TABLE+=$'\n'"0 | wrote plot_formats.$ext | $T plot good_run -o plot_formats.$ext"
    done
else
    echo "note: sphmovie plot draws nothing here (no Python with numpy, pandas and matplotlib): the plot rows are left out"
fi

# A case file where the run would write its expanded case.toml: refused, the file kept as it was.
mkdir own_case && cp "$CASE" own_case/case.toml
TABLE+=$'\n'"2 | it would replace the case file | $T run own_case/case.toml $RUN_ARGS -o own_case"
# -o at a symbolic link to nothing: the message names the link, not "exists".
ln -s no_such_target dangling
TABLE+=$'\n'"4 | -o dangling: a symbolic link to no_such_target, which does not exist | $RUN -o dangling"

# diff: --threshold text, inputs that would be outputs, --out at a folder; diff --against with
# references that are missing, the run itself, a run directory or a folder of the user's under
# --update, and --frames text (good_run has a figure and no movie). Checked after the table: the
# inputs, good_run and my_refs are as they were.
mkdir my_refs && echo "mine" > my_refs/notes.txt
TABLE+=$'\n'"2 | --threshold -5: must lie in [0, 1] | $T diff rgb.png rgb.png --threshold -5"
TABLE+=$'\n'"2 | --threshold '': not a number; give a number in [0, 1] | $T diff rgb.png rgb.png --threshold ''"
TABLE+=$'\n'"2 | --threshold '0.5x': not a number | $T diff rgb.png rgb.png --threshold 0.5x"
TABLE+=$'\n'"2 | --out 'rgb.png' is the input image 'rgb.png' | $T diff rgb.png other.png --out rgb.png"
TABLE+=$'\n'"2 | --out 'dir.png' is a directory; name the PNG file to write | $T diff rgb.png other.png --out dir.png"
TABLE+=$'\n'"2 | --against 'no_refs': no such folder | $T diff --against no_refs good_run"
TABLE+=$'\n'"2 | is the run 'good_run' itself | $T diff --against good_run good_run"
TABLE+=$'\n'"2 | 'rgb.png' is not a run directory | $T diff --against good_run rgb.png"
TABLE+=$'\n'"2 | give the reference (a run or a folder of PNGs) and one run directory | $T diff --against good_run run_kind7 good_run"
TABLE+=$'\n'"2 | is a run directory (case.toml, snapshots/index.csv) | $T diff --against run_kind7 good_run --update"
TABLE+=$'\n'"2 | never writes into the run tested | $T diff --against good_run/refs good_run --update"
TABLE+=$'\n'"2 | add --force to write into it | $T diff --against my_refs good_run --update"
TABLE+=$'\n'"2 | --frames: 'good_run' has no movie.mp4 | $T diff --against my_refs good_run --frames 0.02"
TABLE+=$'\n'"2 | --frames '0.1,,0.2': '' is not a time in seconds | $T diff --against my_refs good_run --frames 0.1,,0.2"
TABLE+=$'\n'"2 | --frames, --update and --force go with --against | $T diff rgb.png other.png --update"
DIFF_BEFORE=$(find rgb.png other.png dir.png good_run run_kind7 my_refs -type f -print0 | sort -z | xargs -0 sha256sum)

# Under AddressSanitizer (scripts/ci_sanitize.sh) the binary reserves terabytes of address space
# for its shadow memory and reports a failed operator new instead of throwing std::bad_alloc, so
# the rows that limit memory with ulimit -v cannot run there; the Release build runs them.
ASAN=""
grep -q __asan_init "$S" && ASAN=1
rows=0 failed=0
while IFS='|' read -r rc text cmd; do
    rc=$(echo "$rc" | xargs) text=$(echo "$text" | sed 's/^ *//; s/ *$//')
    [ -z "$rc" ] && continue
    if [ -n "$ASAN" ] && [[ $cmd == *"ulimit -v"* ]]; then
        echo "skip [$rc] $cmd (AddressSanitizer build: ulimit -v cannot apply)"
        continue
    fi
    rows=$((rows + 1))
    ( eval "$cmd" ) > row.out 2>&1
    got=$?
    problem=""
    [ "$got" = "$rc" ] || problem="exit $got, expected $rc"
    grep -qF -- "$text" row.out || problem="${problem:+$problem; }no '$text' in the output"
    if [ "$rc" != 0 ] && [ "$rc" != 1 ] && [ "$rc" != 5 ]; then # 5: a line per failed sweep run
        grep -q '^sphmovie: error: ' row.out || problem="${problem:+$problem; }no 'sphmovie: error:' line"
        [ "$(grep -c '^sphmovie: error: ' row.out)" -le 1 ] || problem="${problem:+$problem; }more than one error line"
    fi
    if grep -qE 'std::|basic_string|what\(\)|terminate called|_M_' row.out; then
        problem="${problem:+$problem; }a C++ name in the output"
    fi
    if [ -n "$problem" ]; then
        failed=$((failed + 1))
        echo "FAIL [$cmd]: $problem"
        sed 's/^/    /' row.out | head -5
    else
        echo "ok   [$rc] $cmd"
    fi
done <<< "$TABLE"

# Bad -j values are refused before anything is written.
for d in j0 j100000 jabc sweep_jobs omp100000; do
    [ ! -e "$d" ] || { echo "FAIL: '$d' was created although the thread count was refused"; failed=$((failed + 1)); }
done
cmp -s "$CASE" own_case/case.toml || { echo "FAIL: the case file in the output directory was changed"; failed=$((failed + 1)); }
[ "$(find rgb.png other.png dir.png good_run run_kind7 my_refs -type f -print0 | sort -z | xargs -0 sha256sum)" = "$DIFF_BEFORE" ] ||
    { echo "FAIL: a refused diff changed an input, a run or my_refs"; failed=$((failed + 1)); }
# Refused runs wrote nothing; the runs the rows read are as they were.
for d in hang_A hang_c0 hang_dt narrow_render narrow_run; do
    [ ! -e "$d" ] || { echo "FAIL: '$d' was created although its case was refused"; failed=$((failed + 1)); }
done
[ "$(tree_sum good_run)" = "$GOOD_SUM" ] || { echo "FAIL: a row changed good_run"; failed=$((failed + 1)); }
[ "$(tree_sum stopped)" = "$STOPPED_SUM" ] || { echo "FAIL: a row changed the interrupted run"; failed=$((failed + 1)); }
for ext in png pdf svg svgz eps ps; do
    [ ! -e plot_formats.png ] || [ -s "plot_formats.$ext" ] ||
        { echo "FAIL: plot -o plot_formats.$ext wrote nothing"; failed=$((failed + 1)); }
done
check() { # check DESCRIPTION CONDITION...: one more row, failed unless CONDITION holds
    local what=$1
    shift
    rows=$((rows + 1))
    if "$@"; then
        echo "ok   $what"
    else
        echo "FAIL $what"
        failed=$((failed + 1))
    fi
}

# One process per run directory: two runs into one directory started together (other settings)
# leave one run, the other refused naming the holder's pid; a resume or a render while a run
# goes is refused the same way; after a SIGKILL no stale lock stops the resume.
LONG=(--set time.end=1 --set time.relax=0 --set particles.dx=0.02 --set output.movie=false
      --set output.vtk=false --set output.checkpoint_interval=0.01 -q)
"$S" run "$CASE" "${LONG[@]}" -o locked --force > lock_a.log 2>&1 &
pa=$!
"$S" run "$CASE" "${LONG[@]}" --set time.cfl=0.1 -o locked --force > lock_b.log 2>&1 &
pb=$!
wait $pa
ra=$?
wait $pb
rb=$?
if [ $ra = 2 ]; then loser=lock_a.log winner=$pb; else loser=lock_b.log winner=$pa; fi
check "two runs into one directory: exits $ra and $rb, one refused naming the other's pid" \
    bash -c "[ \$(( $ra + $rb )) = 2 ] && grep -q 'locked is in use by another sphmovie process (pid $winner)' $loser"
check "the run that held the directory finished whole" \
    bash -c "grep -q '\"status\": \"completed\"' locked/run.json && [ ! -e locked/sphmovie.lock ]"
# A reader's shared lock (as a render or a compare holds on a run it reads: flock(1) stands in for
# it, held long enough to be seen) keeps a run out, and the refusal names the reader's pid.
flock -s locked/sphmovie.lock sleep 20 &
pr=$!
for _ in $(seq 100); do
    grep -q "FLOCK.* $pr " /proc/locks && break
    sleep 0.05
done
timeout 30 "$S" run "$CASE" "${LONG[@]}" -o locked --force > lock_reader.log 2>&1
rc=$?
kill $pr
wait $pr 2> /dev/null
check "a run into a directory a reader holds: exit $rc, the reader's pid named" \
    bash -c "[ $rc = 2 ] && grep -q 'locked is in use by another sphmovie process (pid $pr)' lock_reader.log &&
             grep -q '\"status\": \"completed\"' locked/run.json"
"$S" run "$CASE" "${LONG[@]}" -o killed > /dev/null 2>&1 &
pk=$!
for _ in $(seq 300); do
    [ -f killed/checkpoint.sphchk ] && break
    sleep 0.1
done
timeout 30 "$S" run --resume killed -q > lock_resume.log 2>&1
rc_resume=$?
timeout 30 "$S" render killed -q > lock_render.log 2>&1
rc_render=$?
timeout 30 "$S" compare locked killed -o lock_compare -q > lock_compare.log 2>&1
rc_compare=$?
timeout 30 "$S" report killed -q > lock_report.log 2>&1
rc_report=$?
kill -KILL $pk
wait $pk 2> /dev/null
check "a resume while the run goes: exit $rc_resume, the holder's pid named" \
    grep -q "killed is in use by another sphmovie process (pid $pk)" lock_resume.log
check "a render while the run goes: exit $rc_render, the holder's pid named" \
    bash -c "[ $rc_render = 2 ] && [ $rc_resume = 2 ] && grep -q 'pid $pk' lock_render.log"
check "a compare or a report reading the run while it goes: exits $rc_compare and $rc_report, the holder's pid named, nothing written" \
    bash -c "[ $rc_compare = 2 ] && [ $rc_report = 2 ] && grep -q 'pid $pk' lock_compare.log &&
             grep -q 'pid $pk' lock_report.log && [ ! -e lock_compare ] && [ ! -e killed/report ]"
timeout 120 "$S" run --resume killed -q > lock_after_kill.log 2>&1
rc=$?
check "after SIGKILL the resume is not locked out: exit $rc" \
    bash -c "[ $rc = 0 ] && grep -q '\"status\": \"completed\"' killed/run.json"

# Signals to a sweep: SIGTERM reaches its running runs, which stop with checkpoints; the sweep
# writes its tables and exits 143; the same command again resumes both runs, which then hold the
# uninterrupted run's metrics bit for bit.
SWEEP=(sweep "$CASE" --vary time.cfl=0.2,0.15 --jobs 2 --set time.end=1.5 --set time.relax=0
       --set particles.dx=0.02 --set output.checkpoint_interval=0.01 -o signalled)
SPHMOVIE_PYTHON=false "$S" "${SWEEP[@]}" > sweep_term.log 2>&1 &
ps=$!
for _ in $(seq 300); do
    [ "$(ls signalled/runs/*/checkpoint.sphchk 2> /dev/null | wc -l)" = 2 ] && break
    sleep 0.1
done
kill -TERM $ps
wait $ps
rc=$?
check "SIGTERM to a sweep: exit $rc (143), both runs interrupted with checkpoints, tables written" \
    bash -c "[ $rc = 143 ] && [ \$(grep -l '\"status\": \"interrupted\"' signalled/runs/*/run.json | wc -l) = 2 ] &&
             [ \$(ls signalled/runs/*/checkpoint.sphchk | wc -l) = 2 ] && [ -f signalled/sweep.csv ] &&
             grep -q 'sweep interrupted by SIGTERM' sweep_term.log"
left=$(pgrep -fc "[r]un $(pwd -P)/signalled/runs") # this directory's: others may run the table too
check "no run of the sweep left behind: $left running" [ "$left" = 0 ]
SPHMOVIE_PYTHON=false timeout 300 "$S" "${SWEEP[@]}" > sweep_again.log 2>&1
rc=$?
check "the sweep again: exit $rc, both runs resumed from their checkpoints and completed" \
    bash -c "[ $rc = 0 ] && grep -q '(2 resumed from their checkpoints)' sweep_again.log &&
             [ \$(grep -l '\"status\": \"completed\"' signalled/runs/*/run.json | wc -l) = 2 ]"
run1=$(ls -d signalled/runs/001-*)
"$S" run "$run1/case.toml" -o uninterrupted -q -j 1 > /dev/null 2>&1
check "the resumed sweep run's metrics.csv is the uninterrupted run's" \
    cmp -s "$run1/metrics.csv" uninterrupted/metrics.csv

# OMP_THREAD_LIMIT caps the team: run.json and the header give the threads that ran.
OMP_THREAD_LIMIT=1 timeout 60 "$S" run "$CASE" "${TINY[@]}" -o thread_limit > /dev/null 2>&1
check "OMP_THREAD_LIMIT=1: run.json records 1 thread" grep -q '"threads": 1,' thread_limit/run.json

# A signal during render stops it between snapshots: exit 130, no movie.mp4.tmp left, the run's
# movie as it was.
timeout 120 "$S" run "$CASE" --set time.end=1 --set time.relax=0 --set particles.dx=0.05 \
    --set output.vtk=false -q -o with_movie > /dev/null 2>&1 || fail "the run with a movie"
MOVIE_SUM=$(sha256sum < with_movie/movie.mp4)
"$S" render with_movie -q > render_int.log 2>&1 &
pr=$!
for _ in $(seq 300); do
    [ -e with_movie/movie.mp4.tmp ] && break
    sleep 0.05
done
kill -INT $pr
wait $pr
rc=$?
check "SIGINT during render: exit $rc (130), no movie.mp4.tmp, the movie as it was" \
    bash -c "[ $rc = 130 ] && [ ! -e with_movie/movie.mp4.tmp ] && grep -q 'render interrupted by SIGINT' render_int.log &&
             [ \"\$(sha256sum < with_movie/movie.mp4)\" = '$MOVIE_SUM' ]"

echo "$rows hostile inputs, $failed failed"
[ "$rows" -ge 30 ] || fail "the table has fewer than 30 rows"
[ "$failed" = 0 ]
