#!/usr/bin/env bash
# Interrupt and resume, with real signals (issue "runs that lose nothing"): a dam break at
# dx = 0.01 m (0.1 s relaxation, 0.3 s) run whole, then stopped by SIGINT, SIGTERM and SIGKILL
# and resumed; every snapshot, metrics.csv, the VTK series and the movie must equal the uninterrupted run's byte
# for byte, the interrupted movie must decode, and a run directory must hold one run: the same run
# again replaces a finished one, anything else is refused with the way on (--resume where there is
# a checkpoint, --force), and neither a replacement nor --force removes a file of the user's.
# Then the same for a tank whose walls move (cases/accelerating_tank.toml beside CASE).
# Usage: resume_test.sh SPHMOVIE PROBE_MOVIE CASE OUTDIR
set -uo pipefail
EXE=$1 PROBE=$2 CASE=$3 OUT=$4
rm -rf "$OUT" && mkdir -p "$OUT"
# On failure, the evidence goes with the message (ctest --output-on-failure prints it): every
# run.json, the interrupted parts' copies and the captured stderr.
fail() {
    echo "FAIL: $*" >&2
    for f in "$OUT"/*/run.json "$OUT"/*_part.json "$OUT"/*.err; do
        [ -f "$f" ] && { echo "--- $f" >&2; cat "$f" >&2; }
    done
    exit 1
}
ARGS=(--set time.relax=0.1 --set time.end=0.3 -q -j 1)
status() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['status'])" "$1/run.json"; }
# Waits while process $4 runs until metrics.csv has more than $2 rows (one every 0.01 s) (so the
# run is past t = 0 and, from 7 rows on, past its first checkpoint at 0.05 s) and, when $5 is
# given, until that file exists, then sends signal $3 to the process. A periodic checkpoint is
# written by the output thread, which may be several frames behind the rows, so a SIGKILL waits
# for the file itself. No time limit but ctest's: a loaded machine only makes this slower.
signal_after_rows() {
    local dir=$1 rows=$2 sig=$3 pid=$4 file=${5:-}
    while kill -0 "$pid" 2> /dev/null; do
        [ -f "$dir/metrics.csv" ] && [ "$(wc -l < "$dir/metrics.csv")" -gt "$rows" ] &&
            { [ -z "$file" ] || [ -e "$dir/$file" ]; } && break
        sleep 0.05
    done
    kill "-$sig" "$pid" 2> /dev/null || true
}
# Runs the case into $1 in the background and stops it with signal $3 after $2 rows (arguments
# after $3: the run's own); stderr in $1.err; sets rc. A signal that arrives after the run's last
# step finds nothing to stop (the run completes, exit 0, as it should): then the run is done
# again, signalled at half the rows, so that the checks below see an interrupted run.
interrupt_run() {
    local dir=$1 rows=$2 sig=$3 pid
    shift 3
    for _ in 1 2 3; do
        "$EXE" run "$@" -o "$dir" 2> "$dir.err" & pid=$!
        signal_after_rows "$dir" "$rows" "$sig" $pid; wait $pid; rc=$?
        [ $rc = 0 ] && [ "$(status "$dir")" = completed ] || return 0
        echo "note: $sig arrived after the last step of $dir; again at $((rows / 2)) rows" >&2
        rows=$((rows / 2))
        rm -rf "$dir"
    done
}
same_as_whole() {
    local dir=$1 ref=${2:-$OUT/whole}
    for f in "$ref/snapshots/"*.sphsnap; do
        cmp -s "$f" "$dir/snapshots/$(basename "$f")" || fail "$dir: $(basename "$f") differs from the uninterrupted run"
    done
    [ "$(ls "$ref/snapshots" | grep -c sphsnap)" = "$(ls "$dir/snapshots" | grep -c sphsnap)" ] || fail "$dir: snapshot count"
    cmp -s "$ref/snapshots/index.csv" "$dir/snapshots/index.csv" || fail "$dir: index.csv differs"
    cmp -s "$ref/metrics.csv" "$dir/metrics.csv" || fail "$dir: metrics.csv differs"
    cmp -s "$ref/movie.mp4" "$dir/movie.mp4" || fail "$dir: movie.mp4 differs"
    cmp -s "$ref/figure.png" "$dir/figure.png" || fail "$dir: figure.png differs"
    cmp -s "$ref/series.pvd" "$dir/series.pvd" || fail "$dir: series.pvd differs"
    for f in "$ref/vtk/"*; do
        cmp -s "$f" "$dir/vtk/$(basename "$f")" || fail "$dir: vtk/$(basename "$f") differs"
    done
    [ ! -e "$dir/checkpoint.sphchk" ] || fail "$dir: a completed run keeps no checkpoint"
    # run.json describes the whole run, as the uninterrupted one's does (not the part before the
    # interruption), and keeps how it was asked for.
    python3 - "$ref/run.json" "$dir/run.json" <<'PY' || fail "$dir: run.json is not the whole run's"
import json, sys
whole, resumed = (json.load(open(f)) for f in sys.argv[1:])
assert resumed["status"] == "completed", resumed["status"]
for k in ("steps", "t_end", "relax_steps", "fluid_lost", "step_limits", "n_fluid", "case_sha256",
          "overrides", "settings"):
    assert resumed[k] == whole[k], (k, resumed[k], whole[k])
# The rows before the checkpoint come back from metrics.csv, which holds 9 significant digits:
# the error metrics agree to 1e-7 relative (the first part's alone differ by percents).
assert resumed["errors"].keys() == whole["errors"].keys()
for k, v in whole["errors"].items():
    assert (v is None) == (resumed["errors"][k] is None), k
    assert v is None or abs(resumed["errors"][k] - v) <= 1e-7 * max(abs(v), 1e-12), (k, resumed["errors"][k], v)
assert "pid" not in resumed and "interrupted_by" not in resumed
PY
}

# The resumed run's times total the whole run, compared with the interrupted part's checkpoint
# ($1, copied before the resume; FORMATS.md, "Checkpoint"), whose cost the resume adds: its
# run.json's wall_s more than the checkpoint's wall time (each process's times start before its
# solver steps), each solver phase and each phase's thread wait at least the checkpoint's, the
# solver's sum more. The interrupted process's own run.json ($2) agrees with its checkpoint on
# the solver (it stopped stepping at the checkpoint) and its wall time is at least the
# checkpoint's; it is not compared with the resumed run's wall time, since it holds what the
# process did after its checkpoint (the queued frames, the end of its movie, its figure), made
# again by the resumed run and counted once. For the same reason the output stages are not
# compared stage by stage. The steps by team size: the interrupted process's run.json as its
# checkpoint's; the resumed run's total every step of the run, relaxation included, and each team
# size at least the interrupted part's.
totals_grow() {
    python3 - "$1" "$2" "$3/run.json" <<'PY' || fail "$3: run.json's times are not the whole run's"
import json, struct, sys
names = ("neighbours", "pressure", "fluid_forces", "boundary_force", "integrate", "guards",
         "shepard", "shifting")
b = open(sys.argv[1], "rb").read()
assert b[:8] == b"SPHCHK04", b[:8]
at = 16 + struct.unpack_from("<Q", b, 8)[0]
def f64s(n):
    global at
    v = struct.unpack_from(f"<{n}d", b, at)
    at += 8 * n
    return v
def counted():
    global at
    n = struct.unpack_from("<I", b, at)[0]
    at += 4
    return f64s(n)
ck_wall = f64s(1)[0]
ck_solver = dict(zip(names, counted(), strict=True))
counted()  # output stages
ck_wait = dict(zip(names, counted(), strict=True))
n = struct.unpack_from("<I", b, at)[0]
ck_teams = {str(t): s for t, s in enumerate(struct.unpack_from(f"<{n}q", b, at + 4)) if s > 0}
part, whole = (json.load(open(f)) for f in sys.argv[2:])
assert part["solver_seconds"] == ck_solver, (part["solver_seconds"], ck_solver)
assert {k: part["thread_wait_seconds"][k] for k in names} == ck_wait, (part["thread_wait_seconds"], ck_wait)
assert part["wall_s"] >= ck_wall, (part["wall_s"], ck_wall)
assert whole["wall_s"] > ck_wall, (whole["wall_s"], ck_wall)
assert sum(whole["solver_seconds"].values()) > sum(ck_solver.values())
for k in names:
    assert whole["solver_seconds"][k] >= ck_solver[k], (k, whole["solver_seconds"][k], ck_solver[k])
    assert whole["thread_wait_seconds"][k] >= ck_wait[k], (k, whole["thread_wait_seconds"][k], ck_wait[k])
assert part["solver_teams"] == ck_teams, (part["solver_teams"], ck_teams)
assert sum(whole["solver_teams"].values()) == whole["steps"] + whole["relax_steps"], (whole["solver_teams"], whole["steps"], whole["relax_steps"])
for t, s in ck_teams.items():
    assert whole["solver_teams"].get(t, 0) >= s, (t, whole["solver_teams"], ck_teams)
PY
}

"$EXE" run "$CASE" -o "$OUT/whole" "${ARGS[@]}" || fail "uninterrupted run exit $?"
frames=$(grep -c ',1,[01]$' "$OUT/whole/snapshots/index.csv")
"$PROBE" "$OUT/whole/movie.mp4" | grep -q "^frames $frames " || fail "whole movie does not hold its $frames frames"

# SIGINT: stops at the end of the step, movie finished, checkpoint, exit 130, then resume.
interrupt_run "$OUT/int" 24 INT "$CASE" "${ARGS[@]}"
[ $rc = 130 ] || fail "SIGINT: exit $rc, expected 130"
[ "$(status "$OUT/int")" = interrupted ] || fail "SIGINT: run.json status $(status "$OUT/int")"
grep -q 'continue with: sphmovie run --resume' "$OUT/int.err" || fail "no resume hint: $(cat "$OUT/int.err")"
[ -s "$OUT/int/checkpoint.sphchk" ] || fail "SIGINT: no checkpoint"
"$EXE" run "$CASE" -o "$OUT/int" "${ARGS[@]}" 2> "$OUT/rerun_int.err"; rc=$?
[ $rc = 2 ] && grep -q -- "holds an interrupted run; continue it with \`sphmovie run --resume $OUT/int\`" "$OUT/rerun_int.err" &&
    grep -q -- '--force' "$OUT/rerun_int.err" || fail "the same run into an interrupted one: exit $rc: $(cat "$OUT/rerun_int.err")"
n=$(grep -c ',1,[01]$' "$OUT/int/snapshots/index.csv")
"$PROBE" "$OUT/int/movie.mp4" | grep -q "^frames $n " || fail "interrupted movie does not play its $n frames"
cp "$OUT/int/run.json" "$OUT/int_part.json"
cp "$OUT/int/checkpoint.sphchk" "$OUT/int_part.sphchk"
"$EXE" run --resume "$OUT/int" -q || fail "resume after SIGINT exit $?"
same_as_whole "$OUT/int"
totals_grow "$OUT/int_part.sphchk" "$OUT/int_part.json" "$OUT/int"

# SIGTERM: exit 143, resumable the same way.
interrupt_run "$OUT/term" 12 TERM "$CASE" "${ARGS[@]}"
[ $rc = 143 ] || fail "SIGTERM: exit $rc, expected 143"
cp "$OUT/term/run.json" "$OUT/term_part.json"
cp "$OUT/term/checkpoint.sphchk" "$OUT/term_part.sphchk"
"$EXE" run --resume "$OUT/term" -q || fail "resume after SIGTERM exit $?"
same_as_whole "$OUT/term"
totals_grow "$OUT/term_part.sphchk" "$OUT/term_part.json" "$OUT/term"

# SIGKILL: nothing runs at exit; the resume starts from the last periodic checkpoint and drops
# what was written after it.
"$EXE" run "$CASE" -o "$OUT/kill" "${ARGS[@]}" & pid=$!
signal_after_rows "$OUT/kill" 15 KILL $pid checkpoint.sphchk; wait $pid 2> /dev/null
[ "$(status "$OUT/kill")" = running ] || fail "SIGKILL: run.json should still say running"
[ ! -e "$OUT/kill/movie.mp4" ] || fail "SIGKILL: a movie under its final name"
"$EXE" run "$CASE" -o "$OUT/kill" "${ARGS[@]}" 2> "$OUT/rerun_kill.err"; rc=$?
[ $rc = 2 ] && grep -q -- '--resume' "$OUT/rerun_kill.err" || fail "the same run into a killed one: exit $rc"
"$EXE" run --resume "$OUT/kill" -q || fail "resume after SIGKILL exit $?"
same_as_whole "$OUT/kill"

# A run directory holds one run. The same run again replaces a finished one (exit 0, one line on
# stderr, the same bytes as before: compared with $OUT/int, which equals the first run), keeping
# the user's files.
echo mine > "$OUT/whole/notes.txt"
echo mine > "$OUT/whole/snapshots/notes.txt"
"$EXE" run "$CASE" -o "$OUT/whole" "${ARGS[@]}" 2> "$OUT/again.err"; rc=$?
[ $rc = 0 ] || fail "the same run again: exit $rc: $(cat "$OUT/again.err")"
[ "$(cat "$OUT/again.err")" = "sphmovie: $OUT/whole held a finished run of the same case and settings; replacing it" ] ||
    fail "the same run again said: $(cat "$OUT/again.err")"
same_as_whole "$OUT/int"
[ -f "$OUT/whole/notes.txt" ] && [ -f "$OUT/whole/snapshots/notes.txt" ] || fail "the replacement removed the user's files"
# Other settings: refused, naming --force and not --resume (a completed run keeps no checkpoint).
"$EXE" run "$CASE" -o "$OUT/whole" "${ARGS[@]}" --set time.end=0.1 2> "$OUT/other.err"; rc=$?
[ $rc = 2 ] && grep -q -- 'holds a completed run of another case or other settings' "$OUT/other.err" &&
    grep -q -- '--force' "$OUT/other.err" && ! grep -q -- '--resume' "$OUT/other.err" ||
    fail "a run of other settings into a run directory: exit $rc: $(cat "$OUT/other.err")"
"$EXE" run --resume "$OUT/whole" 2> "$OUT/done.err"; rc=$?
[ $rc = 2 ] && grep -q 'nothing to resume' "$OUT/done.err" || fail "resume of a completed run: exit $rc"
# --force replaces the run's files, leaving the user's; with the case file inside the directory
# (read before anything is removed).
cp "$CASE" "$OUT/whole/snapshots/my_case.toml"
"$EXE" run "$OUT/whole/snapshots/my_case.toml" -o "$OUT/whole" "${ARGS[@]}" --set time.end=0.1 --force || fail "--force exit $?"
[ "$(ls "$OUT/whole/snapshots" | grep -c sphsnap)" -lt 20 ] || fail "--force kept the old run's snapshots"
[ -f "$OUT/whole/notes.txt" ] && [ -f "$OUT/whole/snapshots/notes.txt" ] && [ -f "$OUT/whole/snapshots/my_case.toml" ] ||
    fail "--force removed the user's files"
# Moving walls: a tank accelerating at 3 m/s^2 (it travels 0.13 m, 10 Verlet skins at dx = 0.02
# m, by t = 0.3 s), interrupted mid-way and resumed: its snapshots, VTK boundary blocks, movie and
# figure byte for byte the uninterrupted run's.
MCASE=$(dirname "$CASE")/accelerating_tank.toml
MARGS=(--set particles.dx=0.02 --set time.relax=0.02 --set time.end=0.3 --set output.times=[0.0,0.3]
       --set output.metrics_interval=0.01 --set output.frame_interval=0.02
       --set wall.0.motion.ramp=0.05 --set "wall.0.motion.acceleration=[3.0,0.0]" -q -j 1)
"$EXE" run "$MCASE" -o "$OUT/mwhole" "${MARGS[@]}" || fail "moving walls: uninterrupted run exit $?"
[ "$(ls "$OUT/mwhole/vtk" | grep -c _boundary.vtp)" -gt 10 ] || fail "moving walls: a boundary block per snapshot expected"
interrupt_run "$OUT/mint" 15 INT "$MCASE" "${MARGS[@]}"
[ $rc = 130 ] || fail "moving walls: SIGINT: exit $rc, expected 130"
"$EXE" run --resume "$OUT/mint" -q || fail "moving walls: resume exit $?"
same_as_whole "$OUT/mint" "$OUT/mwhole"
# A signal that comes once the run is recorded completed has nothing to stop: the process exits
# 0, as run.json says, however close to its exit the signal comes (a run keeps its handlers until
# the process ends; with the default action back, SIGTERM would end a completed run's process
# with 143). Sent as soon as run.json says completed, milliseconds before the process exits.
# SIGTERM only: this script's background jobs start with SIGINT ignored, so for SIGINT the
# handler before the run's is SIG_IGN and a late SIGINT could not show the difference here.
"$EXE" run "$MCASE" -o "$OUT/late" "${MARGS[@]}" 2> "$OUT/late.err" & pid=$!
while kill -0 $pid 2> /dev/null; do
    grep -q '"status": *"completed"' "$OUT/late/run.json" 2> /dev/null && break
    sleep 0.002
done
kill -TERM $pid 2> /dev/null; wait $pid; rc=$?
[ $rc = 0 ] && [ "$(status "$OUT/late")" = completed ] ||
    fail "SIGTERM after the run was recorded completed: exit $rc, run.json says $(status "$OUT/late")"
echo "resume tests passed"
