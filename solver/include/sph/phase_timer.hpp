#pragma once
// Wall-clock time per phase of the step, and the scoped timer that measures one phase.
#include <array>
#include <chrono>
#include <string_view>

namespace sph {

/// Wall-clock seconds spent in each phase of the step, accumulated over the run, and the
/// thread-seconds the phase's teams of threads spent waiting in it (threadWaitSeconds). `names`
/// are the keys of run.json's "solver_seconds" and "thread_wait_seconds".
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
    std::array<double, Count> wait{};
    static constexpr std::array<std::string_view, Count> names = {
        "neighbours", "pressure", "fluid_forces", "boundary_force",
        "integrate",  "guards",   "shepard",      "shifting"};
};

namespace detail {
/// The thread-seconds that the teams this thread started (parallel.hpp's forRanges and its
/// reductions) spent waiting, accumulated over the thread's life.
inline thread_local double team_wait_seconds = 0;
} // namespace detail

/// Thread-seconds the teams started by the calling thread through forRanges, reduceOverRanges and
/// minOverRanges have spent waiting: for each team, the sum over its threads of the time from the
/// end of that thread's share to the end of the last share (the region's end). A team of one
/// waits for nothing; loops under `#pragma omp parallel for` are not counted.
inline double threadWaitSeconds() {
    return detail::team_wait_seconds;
}

/// Adds the time from construction to destruction to one phase of `times` (nothing when
/// `times` is null), and to its wait what threadWaitSeconds() grew by on the constructing
/// thread. One per phase, around exactly the code of that phase.
class PhaseTimer {
public:
    PhaseTimer(PhaseTimes* times, PhaseTimes::Phase phase)
        : times_(times), phase_(phase), wait0_(threadWaitSeconds()), start_(Clock::now()) {}
    ~PhaseTimer() {
        if (times_) {
            times_->seconds[phase_] += std::chrono::duration<double>(Clock::now() - start_).count();
            times_->wait[phase_] += threadWaitSeconds() - wait0_;
        }
    }
    PhaseTimer(const PhaseTimer&) = delete;
    PhaseTimer& operator=(const PhaseTimer&) = delete;

private:
    using Clock = std::chrono::steady_clock;
    PhaseTimes* times_;
    PhaseTimes::Phase phase_;
    double wait0_;
    Clock::time_point start_;
};

} // namespace sph
