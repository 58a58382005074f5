#pragma once
// Validation-test helpers: a case (with overrides) run through the run driver, its metrics rows
// collected; no rendering.
#include "sph/run/driver.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace sph::testing {

inline std::string sourcePath(const std::string& rel) {
    return std::string(SPH_SOURCE_DIR) + "/" + rel;
}

struct CaseRun {
    Scene scene;
    std::vector<Metrics> rows;
    std::size_t lost = 0;
};

/// Runs the case through the run driver (relaxation, the plan's stops) to time.end, recording
/// every metrics row. `on_row` sees the simulation at each row (for extra checks).
template <class OnRow>
CaseRun runCase(const std::string& case_file, const std::vector<Override>& overrides,
                OnRow on_row) {
    CaseRun run{loadScene(sourcePath(case_file), overrides), {}, 0};
    struct Rows : sph::run::RunSink {
        CaseRun& out;
        OnRow& f;
        Rows(CaseRun& o, OnRow& g) : out(o), f(g) {}
        void metrics(const Simulation& sim, const Metrics& m) override {
            out.rows.push_back(m);
            f(sim);
        }
    } sink(run, on_row);
    sph::run::Driver driver(run.scene);
    driver.run(sink);
    run.lost = driver.simulation().lostCount();
    return run;
}

inline CaseRun runCase(const std::string& case_file, const std::vector<Override>& overrides = {}) {
    return runCase(case_file, overrides, [](const Simulation&) {});
}

/// Linear interpolation of a metrics column at time t.
template <class Get> double interpolate(const std::vector<Metrics>& rows, double t, Get get) {
    for (std::size_t i = 1; i < rows.size(); ++i)
        if (rows[i].t >= t) {
            const double w = (t - rows[i - 1].t) / (rows[i].t - rows[i - 1].t);
            return (1 - w) * get(rows[i - 1]) + w * get(rows[i]);
        }
    return get(rows.back());
}

/// Two-column CSV with '#' comment lines and a header row.
inline std::vector<std::pair<double, double>> readTable(const std::string& path) {
    std::ifstream in(path);
    std::vector<std::pair<double, double>> out;
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        if (header) {
            header = false;
            continue;
        }
        std::stringstream ss(line);
        double a, b;
        char comma;
        if (ss >> a >> comma >> b)
            out.emplace_back(a, b);
    }
    return out;
}

} // namespace sph::testing
