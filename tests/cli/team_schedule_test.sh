#!/usr/bin/env bash
# The solver's team may change between any two steps without changing a bit: the draft dam
# break to t = 0.3 s on -j 2 with the team pinned (--fixed-threads) and with the team cycled
# 2, 1, 2, ... every 7 steps (the SPH_TEAM_SCHEDULE hook) must write the same metrics.csv,
# snapshots and VTK files, byte for byte; the scheduled run's run.json must show both teams.
# Usage: team_schedule_test.sh SPHMOVIE CASE OUTDIR
set -euo pipefail
exe=$1 case=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
args=(run "$case" --quality draft --set time.end=0.3 --set output.movie=false
      --set output.figure=false -q -j 2)
"$exe" "${args[@]}" --fixed-threads -o "$out/fixed"
SPH_TEAM_SCHEDULE=7 "$exe" "${args[@]}" -o "$out/schedule"
sums() { (cd "$1" && find . -type f ! -name run.json -print0 | sort -z | xargs -0 sha256sum); }
if ! diff <(sums "$out/fixed") <(sums "$out/schedule"); then
    echo "team_schedule_test: the run with the team cycled differs from the fixed team's" >&2
    exit 1
fi
n=$(sums "$out/fixed" | wc -l)
[ "$n" -ge 10 ] || { echo "team_schedule_test: only $n files compared" >&2; exit 1; }
python3 - "$out/schedule/run.json" "$out/fixed/run.json" <<'PY'
import json, sys
s, f = (json.load(open(p)) for p in sys.argv[1:3])
teams = s["solver_teams"]
assert s["thread_governor"] == "schedule" and f["thread_governor"] == "fixed", (s, f)
assert teams.get("1", 0) > 100 and teams.get("2", 0) > 100, teams
assert s["thread_governor_changes"] > 100, s["thread_governor_changes"]
assert f["thread_governor_changes"] == 0
assert sum(teams.values()) == sum(f["solver_teams"].values()), (teams, f["solver_teams"])
print(f"same bits; schedule teams {teams}, "
      f"{s['thread_governor_changes']} changes; fixed {f['solver_teams']}")
PY
