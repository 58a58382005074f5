#pragma once
// The time loop: adaptive (or fixed) steps of the chosen integrator, stability guards after every
// step, and plain snapshots for the outside world.
#include "sph/integrator.hpp"
#include "sph/motion.hpp"
#include "sph/params.hpp"
#include "sph/particles.hpp"
#include "sph/rates.hpp"
#include "sph/shifting.hpp"
#include "sph/snapshot.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace sph {

/// Which criterion set the last step size.
enum class StepLimit { Cfl, Force, Boundary, Fixed, Output };
std::string_view stepLimitName(StepLimit l);

/// Everything a bitwise resume needs: the particle state, the rates the next step starts from
/// (leapfrog carries them), the step bookkeeping and the rate evaluator's carried state.
struct SimulationState {
    ParticleSet particles;
    Rates rates;
    double time = 0, last_dt = 0, relax_residual = 0;
    std::int64_t steps = 0, relax_steps = 0;
    StepLimit last_limit = StepLimit::Cfl;
    std::array<std::int64_t, 5> limit_counts{};
    std::size_t lost_count = 0;
    RateEvaluator::State evaluator;
};

class Simulation {
public:
    /// `domain` bounds the case (walls included); fluid particles that leave it sideways or
    /// below are counted as lost and frozen.
    /// `bodies`: the walls and obstacles with a prescribed motion (their particles are placed by
    /// it at every rate evaluation); none: the boundary stays where `initial` has it.
    Simulation(const SolverConfig& cfg, ParticleSet initial, const Bounds& domain,
               std::string case_name = {}, std::string title = {},
               std::vector<motion::MovingBody> bodies = {});

    double time() const { return time_; }
    std::int64_t steps() const { return steps_; }
    /// Verlet-list builds of the fluid neighbours in this process (the rest of the rate
    /// evaluations reuse the list).
    std::size_t neighbourBuilds() const { return evaluator_.fluidNeighbours().builds(); }
    /// The fluid list's entries at its last build: each pair within 2h + skin once.
    std::size_t neighbourEntries() const { return evaluator_.fluidNeighbours().entries(); }
    double lastDt() const { return last_dt_; }
    StepLimit lastLimit() const { return last_limit_; }
    /// Steps limited by each criterion so far (indexed by StepLimit).
    const std::array<std::int64_t, 5>& limitCounts() const { return limit_counts_; }

    /// The step size the criteria allow now (before clamping to an output time).
    double allowedDt(StepLimit* limit = nullptr) const;

    /// One step that does not pass t_limit (and lands on it exactly when it would), as timed
    /// phases (phaseTimes()): integrate (step size and the integrator's update stages, with the
    /// fluid's pressures from the new densities), neighbours, pressure (the wall pressures),
    /// fluid_forces and boundary_force (each rate evaluation between stages), shepard (every
    /// physics.shepard_interval steps, when on), shifting (when on), guards. Throws
    /// InstabilityError when a guard trips, or when the step is too small to change time() (t + dt
    /// == t: the loops stepping to a time would never end).
    void step(double t_limit = std::numeric_limits<double>::infinity());

    /// Steps until time() == t_target exactly (the last step is shortened to land on it).
    template <class OnStep> void advanceTo(double t_target, OnStep&& on_step) {
        while (time_ < t_target) {
            step(t_target);
            on_step(*this);
        }
    }
    void advanceTo(double t_target) {
        advanceTo(t_target, [](const Simulation&) {});
    }

    /// The particles in id order (the case's order, index = id, fluid first): a copy, for
    /// readers whose result depends on the order (a comparison by particle, a sum).
    ParticleSet particles() const;
    /// The particles as stored: the fluid ones [0, n_fluid) in the grid order of the last
    /// neighbour build (cell by cell, by id within a cell, the lost ones last; fluidIds() has
    /// each one's id), the boundary ones in the case's order. rates(), pressure() and
    /// fluidGrid() index the fluid particles so. No copy: for readers whose result does not
    /// depend on the order (maxima, counts, searches, a particle's own values).
    const ParticleSet& storedParticles() const { return state_; }
    /// The id of each stored fluid particle: fluidIds()[i] for storedParticles()' particle i.
    const std::vector<std::uint32_t>& fluidIds() const { return evaluator_.ids(); }
    /// Each fluid particle's storage index by id (the inverse of fluidIds()).
    std::vector<std::uint32_t> fluidSlots() const;
    /// The rates of the stored fluid particles (storedParticles()' order).
    const Rates& rates() const { return rates_; }
    const SolverConfig& config() const { return cfg_; }
    const Bounds& domain() const { return domain_; }
    const PhaseTimes& phaseTimes() const { return times_; }
    /// The optional terms this run evaluates (from the physics settings).
    const ActiveTerms& terms() const { return terms_; }
    std::size_t lostCount() const { return lost_count_; }
    /// Pressure of each stored fluid particle at the current state (Pa).
    const std::vector<double>& pressure() const { return evaluator_.pressure(); }
    const NeighbourGrid& fluidGrid() const { return evaluator_.fluidGrid(); }
    /// The moving bodies (empty: nothing moves).
    const std::vector<motion::MovingBody>& bodies() const { return bodies_; }

    /// Settles the initial state before t = 0: `duration` seconds of steps with velocities
    /// damped by exp(-dt / tau) each step, gates in place; then removes the gates, zeroes the
    /// velocities and restarts the clock at t = 0. Needed because a boundary-force wall only
    /// carries the fluid's pressure once the wall layers have moved into the force's range.
    void relax(double duration, double tau) {
        relax(duration, tau, [](const Simulation&) {});
    }
    /// Same, calling on_step(*this) after every relaxation step (time runs from -duration to 0).
    template <class OnStep> void relax(double duration, double tau, OnStep&& on_step) {
        if (duration > 0) {
            time_ = -duration;
            while (time_ < 0.0) {
                step(0.0);
                dampVelocities(tau);
                on_step(*this);
            }
        }
        finishRelaxation(duration > 0);
    }
    std::int64_t relaxSteps() const { return relax_steps_; }
    /// Largest speed left just before the relaxation ended (m/s).
    double relaxResidualSpeed() const { return relax_residual_; }

    /// The region pictures show (Snapshot::bounds); the domain unless set.
    void setViewBounds(const Bounds& view) { view_ = view; }
    /// The box of the walls' particles: a fluid particle left of it, right of it or below it
    /// has gone through a wall and is counted as lost. The domain unless set.
    /// `walled`: the box is the walls' (false: the open domain, no walls around the fluid; the
    /// message for lost particles then says so).
    void setContainment(const Bounds& walls, bool walled = true) {
        containment_ = walls;
        walled_ = walled;
    }
    const Bounds& containment() const { return containment_; }

    Snapshot snapshot() const;

    /// The state to checkpoint (every per-particle array in id order), and its restoration
    /// (into a simulation built from the same case: throws Error when the particle counts
    /// differ), which stores the fluid particles in the order the run had them then.
    SimulationState state() const;
    void restore(const SimulationState& st);

private:
    double stepSize(double t_limit, StepLimit& limit, bool& lands) const;
    /// The guards from the first particle that may fail them (firstFailing over every fluid
    /// particle), or from kScanHere: after that scan.
    void checkGuards(std::size_t first);
    static constexpr std::size_t kScanHere = std::numeric_limits<std::size_t>::max();
    /// The largest squared speed and acceleration of the fluid particles [begin, end) in the
    /// flow (allowedDt's maxima; a NaN as 0).
    using Maxima = std::array<double, 2>;
    Maxima stepMaxima(std::size_t begin, std::size_t end) const;
    /// allowedDt's maxima as the last step's kick took them, while valid: nothing has changed
    /// the particles or the rates since.
    Maxima maxima_{};
    bool maxima_valid_ = false;
    /// The smallest id of the stored fluid particles [begin, end) that fail a guard, or n_fluid
    /// for none; with `maxima`, also their stepMaxima, in the same loop.
    std::size_t firstFailing(std::size_t begin, std::size_t end, Maxima* maxima = nullptr) const;
    /// Renumbers the stored fluid particles and the integrator's copies of them (the
    /// evaluator's FluidReorder). `rates_made_again`: the rates are about to be evaluated again
    /// (a list build's renumbering), so rates_.ax serves as the renumbering's spare array and is
    /// left holding no values; otherwise the rates are left as they are.
    void renumberFluid(const std::vector<std::uint32_t>& from, bool rates_made_again = true);
    FluidReorder reorder() {
        return [this](const std::vector<std::uint32_t>& from) { renumberFluid(from); };
    }
    /// Why a step of `dt` (limited by `lim`) cannot advance time(), and what to change.
    std::string stalledMessage(double dt, StepLimit lim) const;
    void dampVelocities(double tau);
    void finishRelaxation(bool relaxed);
    /// Places the moving bodies' particles at time t: position, velocity, acceleration.
    void moveBodies(double t);
    /// Tells the evaluator the boundary moves, with the bodies at their case positions.
    void declareMovingBoundary();

    SolverConfig cfg_;
    ActiveTerms terms_;
    ParticleSet state_;
    Bounds domain_;
    Bounds view_;
    Bounds containment_;
    bool walled_ = true;
    std::string case_name_, title_;
    std::vector<motion::MovingBody> bodies_;
    RateEvaluator evaluator_;
    Shifter shifter_;
    Rates rates_;
    IntegratorScratch scratch_;
    PhaseTimes times_;
    double time_ = 0;
    std::int64_t steps_ = 0;
    double last_dt_ = 0;
    StepLimit last_limit_ = StepLimit::Cfl;
    std::array<std::int64_t, 5> limit_counts_{};
    std::size_t lost_count_ = 0;
    std::int64_t relax_steps_ = 0;
    double relax_residual_ = 0;
};

} // namespace sph
