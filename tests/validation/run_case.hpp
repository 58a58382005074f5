#pragma once
// Shared driver for the validation tests: load a case (with overrides), relax, step to each
// metrics time and collect the metrics rows. No rendering.
#include "sph/metrics.hpp"
#include "sph/scene.hpp"
#include "sph/simulation.hpp"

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

/// Runs `scene` to time.end, recording metrics every output.metrics_interval. `on_row` sees the
/// simulation at each row (for extra checks).
template <class OnRow>
CaseRun runCase(const std::string& case_file, const std::vector<Override>& overrides,
                OnRow on_row) {
    CaseRun run{loadScene(sourcePath(case_file), overrides), {}, 0};
    const Scene& sc = run.scene;
    Simulation sim(sc.solver, sc.particles, sc.domain, sc.name);
    sim.relax(sc.solver.time.relax, sc.solver.time.relax_tau);
    const double dt_out = sc.output.metrics_interval;
    const auto n = static_cast<long>(std::floor(sc.solver.time.end / dt_out + 1e-9));
    for (long k = 0; k <= n; ++k) {
        sim.advanceTo(double(k) * dt_out);
        run.rows.push_back(measureMetrics(sim, sc.metrics));
        on_row(sim);
    }
    run.lost = sim.lostCount();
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
