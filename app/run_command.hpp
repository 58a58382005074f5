#pragma once
#include "sph/scene.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace sph::app {

struct RunOptions {
    std::filesystem::path case_file;
    std::filesystem::path out_dir; ///< empty = out/<case name>
    std::vector<std::string> sets;
    std::string quality; ///< --quality preset ("" = none); its keys apply before `sets`
    bool quiet = false;
    int threads = 0;                  ///< 0 = OpenMP default
    bool fixed_threads = false;       ///< every step on all `threads` (no ThreadGovernor)
    bool force = false;               ///< replace another run's files in the output directory
    std::filesystem::path resume_dir; ///< --resume: continue this run from its checkpoint
};

/// `sphmovie run`: simulate a case, writing metrics, snapshots, VTK, frames, movie and figure.
/// Exit 130 / 143 when SIGINT / SIGTERM stopped it (resumable with --resume).
int runCommand(const RunOptions& opt);

} // namespace sph::app
