#pragma once
// Validation-test helpers: a case (with overrides) run through the run driver, its metrics rows
// collected; no rendering.
#include "sph/run/driver.hpp"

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

} // namespace sph::testing
