#pragma once
#include <string>

namespace sph::app {

struct DiffOptions {
    std::string a, b;         ///< PNG files to compare
    double threshold = -1;    ///< < 0: the documented default (media::kInvisible)
    std::string out;          ///< diff image path; empty = none
    bool quiet = false;
};

/// `sphmovie diff`: exit 0 within tolerance, 1 beyond, 2 on bad input (thrown as InputError).
int diffCommand(const DiffOptions& opt);

/// Help text describing the metric's scale (shown by `sphmovie diff --help`).
std::string diffHelp();

} // namespace sph::app
