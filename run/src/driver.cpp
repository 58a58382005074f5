#include "sph/run/driver.hpp"

#include <algorithm>
#include <cmath>

namespace sph::run {

std::vector<Event> schedule(const OutputPlan& plan, double end) {
    std::vector<Event> ev;
    auto every = [&](double interval, auto flag) {
        if (!(interval > 0))
            return;
        const auto n = static_cast<long>(std::floor(end / interval + 1e-9));
        for (long k = 0; k <= n; ++k) {
            Event e{double(k) * interval};
            flag(e);
            ev.push_back(e);
        }
    };
    every(plan.metrics_interval, [](Event& e) { e.metrics = true; });
    if (plan.movie || plan.gif || plan.frames)
        every(plan.frame_interval, [](Event& e) { e.frame = true; });
    for (double t : plan.times)
        ev.push_back(Event{t, false, false, true});
    ev.push_back(Event{end, true, false, false});
    std::stable_sort(ev.begin(), ev.end(),
                     [](const Event& a, const Event& b) { return a.t < b.t; });
    std::vector<Event> merged;
    for (const Event& e : ev) {
        if (!merged.empty() && std::abs(merged.back().t - e.t) <= 1e-9 * std::max(1.0, e.t)) {
            merged.back().metrics |= e.metrics;
            merged.back().frame |= e.frame;
            merged.back().panel |= e.panel;
        } else {
            merged.push_back(e);
        }
    }
    return merged;
}

bool needsRelaxation(const Scene& scene) {
    return scene.solver.time.relax > 0 || scene.n_gate_particles > 0;
}

Driver::Driver(const Scene& scene)
    : scene_(scene), sim_(scene.solver, scene.particles, scene.domain, scene.name, scene.title),
      events_(schedule(scene.output, scene.solver.time.end)) {
    sim_.setViewBounds(scene.view);
}

void Driver::relax(RunSink& sink) {
    if (relaxed_)
        return;
    relaxed_ = true;
    if (!needsRelaxation(scene_))
        return;
    sim_.relax(scene_.solver.time.relax, scene_.solver.time.relax_tau,
               [&](const Simulation& s) { sink.step(s); });
    sink.relaxed(sim_);
}

void Driver::run(RunSink& sink) {
    relax(sink);
    for (const Event& ev : events_) {
        if (ev.t < sim_.time())
            continue; // already past (a driver run twice)
        sim_.advanceTo(ev.t, [&](const Simulation& s) { sink.step(s); });
        if (ev.metrics)
            sink.metrics(sim_, measureMetrics(sim_, scene_.metrics));
        if (ev.snapshot())
            sink.snapshot(sim_, ev);
    }
}

} // namespace sph::run
