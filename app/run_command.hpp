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
    bool force = false;               ///< replace another run's files in the output directory
    std::filesystem::path resume_dir; ///< --resume: continue this run from its checkpoint
};

/// `sphmovie run`: simulate a case, writing metrics, snapshots, VTK, frames, movie and figure.
/// Exit 130 / 143 when SIGINT / SIGTERM stopped it (resumable with --resume).
int runCommand(const RunOptions& opt);

struct RenderOptions {
    std::filesystem::path run_dir;
    std::filesystem::path out_dir; ///< empty = run_dir
    std::vector<std::string> sets;
    bool quiet = false;
};

/// `sphmovie render`: remake frames, movie and figure from a run's stored snapshots.
int renderCommand(const RenderOptions& opt);

/// `sphmovie check`: load and validate a case, print its particle counts and derived settings.
int checkCommand(const std::string& case_file, const std::vector<std::string>& sets,
                 const std::string& quality);

/// SHA-256 of a file as lowercase hex.
std::string sha256File(const std::filesystem::path& path);

} // namespace sph::app
