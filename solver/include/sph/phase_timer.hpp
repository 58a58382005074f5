#pragma once
// Wall-clock time per phase of the step, and the scoped timer that measures one phase.
#include <array>
#include <chrono>
#include <string_view>

namespace sph {

/// Wall-clock seconds spent in each phase of the step, accumulated over the run. `names` are the
/// keys of run.json's "solver_seconds".
struct PhaseTimes {
    enum Phase {
        Neighbours,
        Pressure,
        FluidForces,
        BoundaryForce,
        Integrate,
        Guards,
        Shepard,
        Shifting,
        Count
    };
    std::array<double, Count> seconds{};
    static constexpr std::array<std::string_view, Count> names = {
        "neighbours", "pressure", "fluid_forces", "boundary_force",
        "integrate",  "guards",   "shepard",      "shifting"};
};

/// Adds the time from construction to destruction to one phase of `times` (nothing when
/// `times` is null). One per phase, around exactly the code of that phase.
class PhaseTimer {
public:
    PhaseTimer(PhaseTimes* times, PhaseTimes::Phase phase)
        : times_(times), phase_(phase), start_(Clock::now()) {}
    ~PhaseTimer() {
        if (times_)
            times_->seconds[phase_] += std::chrono::duration<double>(Clock::now() - start_).count();
    }
    PhaseTimer(const PhaseTimer&) = delete;
    PhaseTimer& operator=(const PhaseTimer&) = delete;

private:
    using Clock = std::chrono::steady_clock;
    PhaseTimes* times_;
    PhaseTimes::Phase phase_;
    Clock::time_point start_;
};

} // namespace sph
