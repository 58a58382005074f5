#pragma once
// Checkpoints: a run's whole resumable state in one file (run directory's checkpoint.sphchk),
// written atomically at the first output stop after every output.checkpoint_interval of
// simulated time and when a run is interrupted. `sphmovie run --resume DIR` reads it back; the
// resumed run is bitwise the uninterrupted one (the state includes the rates leapfrog carries
// and the neighbour list's build). Format: docs/FORMATS.md.
#include "sph/simulation.hpp"

#include <filesystem>
#include <string>

namespace sph::run {

struct Checkpoint {
    std::string case_sha256; ///< SHA-256 of the effective case.toml the run was started with
    SimulationState state;
};

void writeCheckpoint(const std::filesystem::path& file, const Checkpoint& c);
/// Throws IoError naming the file when it is missing, damaged or not a checkpoint.
Checkpoint readCheckpoint(const std::filesystem::path& file);

/// SHA-256 of a text, lowercase hex.
std::string sha256Hex(const std::string& text);

} // namespace sph::run
