#pragma once
// Checkpoints: a run's whole resumable state in one file (run directory's checkpoint.sphchk),
// written atomically at the first output stop after every output.checkpoint_interval of
// simulated time and when a run is interrupted. `sphmovie run --resume DIR` reads it back; the
// resumed run is bitwise the uninterrupted one (the state includes the rates leapfrog carries
// and the neighbour list's build). Format: docs/FORMATS.md.
#include "sph/simulation.hpp"

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace sph::run {

/// What a run's processes cost up to a checkpoint, so that a resumed run's run.json totals the
/// whole run: wall time, the solver's phases (their times and their threads' waits), the output
/// stages (draw, png, encode, figure, snapshot_io, solver_waited, in run.json's media_seconds
/// order) and the thread governor's steps by team size and changes of team. The work a killed
/// process did after its last checkpoint is not in it: the resumed run does that work again and
/// counts it.
struct RunCost {
    /// The output stages, in run.json's media_seconds order, and their names there.
    enum Stage : std::size_t { Draw, Png, Encode, Figure, SnapshotIo, SolverWaited, kMediaStages };
    static constexpr std::array<std::string_view, kMediaStages> stage_names = {
        "draw", "png", "encode", "figure", "snapshot_io", "solver_waited"};
    double wall_s = 0;
    std::array<double, PhaseTimes::Count> solver{};
    std::array<double, PhaseTimes::Count> solver_wait{}; ///< the phases' thread waits
    std::array<double, kMediaStages> media{};
    /// [t]: the steps a team of t threads took ([0] unused; empty: none counted).
    std::vector<std::int64_t> steps_by_team;
    std::int64_t governor_changes = 0; ///< how many times the thread governor changed its team
    RunCost& operator+=(const RunCost& o);
};

struct Checkpoint {
    std::string case_sha256; ///< SHA-256 of the effective case.toml the run was started with
    SimulationState state;
    RunCost cost = {}; ///< the run's cost up to this checkpoint, every process before it included
};

void writeCheckpoint(const std::filesystem::path& file, const Checkpoint& c);
/// Throws IoError naming the file when it is missing, damaged or not a checkpoint.
Checkpoint readCheckpoint(const std::filesystem::path& file);

/// SHA-256 of a text, lowercase hex.
std::string sha256Hex(const std::string& text);

} // namespace sph::run
