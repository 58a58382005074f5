#include "sph/simulation.hpp"

#include "sph/error.hpp"
#include "sph/integrator.hpp"
#include "sph/parallel.hpp"
#include "sph/physics.hpp"

#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace sph {
namespace {

/// glibc raises its threshold for mapping a block to the size of each mapped block given back
/// (up to 32 MB); the particles' arrays (8 MB at 1 M particles) then come from the heap, which
/// the renumbering's arrays, given back in another order than they were taken, fragment: at
/// 1 M particles the process's peak grows by some 20 B a particle over the first builds. With
/// the threshold fixed (at glibc's default, 128 kB) every array that large is mapped and its
/// pages are returned when it is freed.
void fixMmapThreshold() {
#if defined(__GLIBC__)
    static const bool fixed = mallopt(M_MMAP_THRESHOLD, 128 * 1024) != 0;
    (void)fixed;
#endif
}

} // namespace

std::string_view stepLimitName(StepLimit l) {
    switch (l) {
    case StepLimit::Cfl:
        return "cfl";
    case StepLimit::Force:
        return "force";
    case StepLimit::Boundary:
        return "boundary";
    case StepLimit::Fixed:
        return "fixed";
    case StepLimit::Output:
        return "output";
    }
    return "?";
}

Simulation::Simulation(const SolverConfig& cfg, ParticleSet initial, const Bounds& domain,
                       std::string case_name, std::string title,
                       std::vector<motion::MovingBody> bodies)
    : cfg_(cfg), terms_(activeTerms(cfg_.physics)), state_(std::move(initial)), domain_(domain),
      view_(domain), containment_(domain), case_name_(std::move(case_name)),
      title_(std::move(title)), bodies_(std::move(bodies)), evaluator_(cfg_, state_, domain_),
      shifter_(cfg_) {
    fixMmapThreshold();
    state_.lost.resize(state_.size(), 0);
    if (!terms_.energy) { // 8 bytes a particle for zeros
        state_.e.clear();
        state_.e.shrink_to_fit();
    }
    for (const motion::MovingBody& b : bodies_)
        for (const std::uint32_t i : b.particles)
            if (i < state_.n_fluid || i >= state_.size())
                throw Error(fmt::format("internal: body {} lists particle {}, not a boundary "
                                        "particle ({} fluid, {} in all)",
                                        b.name, i, state_.n_fluid, state_.size()));
    if (!bodies_.empty()) {
        declareMovingBoundary();
        moveBodies(time_);
    }
    evaluator_.evaluate(state_, rates_, &times_, false, reorder());
}

void Simulation::renumberFluid(const std::vector<std::uint32_t>& from, bool rates_made_again) {
    // The particles' arrays and the integrator's copies on one team (Renumbering), through one
    // spare: the rates' ax when this evaluation makes it again after the build (the pair loop
    // writes every fluid particle's rates), so that the renumbering needs no array of its own.
    Renumbering r(from);
    addParticleArrays(state_, r);
    for (std::vector<double>* a :
         {&scratch_.x, &scratch_.y, &scratch_.u, &scratch_.v, &scratch_.rho, &scratch_.e})
        r.add(*a);
    std::vector<double> spare;
    r.run(rates_made_again ? rates_.ax : spare);
}

void Simulation::declareMovingBoundary() {
    ParticleSet at_case = state_;
    for (const motion::MovingBody& b : bodies_)
        for (std::size_t k = 0; k < b.particles.size(); ++k) {
            at_case.x[b.particles[k]] = b.case_positions[k].x;
            at_case.y[b.particles[k]] = b.case_positions[k].y;
        }
    evaluator_.setMovingBoundary(at_case);
}

void Simulation::moveBodies(double t) {
    std::vector<double>& ax = evaluator_.boundaryAccelerationX();
    std::vector<double>& ay = evaluator_.boundaryAccelerationY();
    const std::size_t nf = state_.n_fluid;
    for (const motion::MovingBody& b : bodies_) {
        const motion::RigidState st = b.motion.at(t);
        // The rotation's entries once a body, not once a particle.
        const double c = std::cos(st.angle), s = std::sin(st.angle);
        for (std::size_t k = 0; k < b.particles.size(); ++k) {
            const std::size_t i = b.particles[k];
            const motion::Vec2 p = st.position(b.case_positions[k], c, s);
            const motion::Vec2 v = st.pointVelocity(p);
            const motion::Vec2 a = st.pointAcceleration(p);
            state_.x[i] = p.x;
            state_.y[i] = p.y;
            state_.u[i] = v.x;
            state_.v[i] = v.y;
            ax[i - nf] = a.x;
            ay[i - nf] = a.y;
        }
    }
}

namespace {

/// Raises the running maxima `ub` and `ab` of |u|^2 and |a|^2 (as bits, raiseSquaredLengthBits)
/// by a particle's values, a NaN and a lost particle's (`in_flow` inFlowMask) as 0.
inline void raiseMaximaBits(double u, double v, double ax, double ay, std::uint64_t in_flow,
                            std::int64_t& ub, std::int64_t& ab) {
    raiseSquaredLengthBits(u, v, in_flow, ub);
    raiseSquaredLengthBits(ax, ay, in_flow, ab);
}

/// The largest of |u|^2 and of |a|^2 over [begin, end) (raiseMaximaBits) into `um` and `am`
/// (raised, never lowered).
SPH_ISA_CLONES void raiseMaxima(std::size_t begin, std::size_t end,
                                const std::uint8_t* __restrict lost, const double* __restrict u,
                                const double* __restrict v, const double* __restrict ax,
                                const double* __restrict ay, double& um, double& am) {
    std::int64_t ub = 0, ab = 0; // the bits of +0.0
    for (std::size_t i = begin; i < end; ++i)
        raiseMaximaBits(u[i], v[i], ax[i], ay[i], inFlowMask(lost[i]), ub, ab);
    um = std::max(um, std::bit_cast<double>(ub));
    am = std::max(am, std::bit_cast<double>(ab));
}

} // namespace

Simulation::Maxima Simulation::stepMaxima(std::size_t begin, std::size_t end) const {
    double umax2 = 0, amax2 = 0;
    raiseMaxima(begin, end, state_.lost.data(), state_.u.data(), state_.v.data(), rates_.ax.data(),
                rates_.ay.data(), umax2, amax2);
    return {umax2, amax2};
}

double Simulation::allowedDt(StepLimit* limit) const {
    if (!cfg_.time.adaptive) {
        if (limit)
            *limit = StepLimit::Fixed;
        return cfg_.time.dt;
    }
    const double h = cfg_.h();
    // Maxima of values >= 0, the same whatever the threads' shares and in whatever order they
    // are taken: those the last step's kick took when nothing has changed the state since.
    const Maxima m =
        maxima_valid_
            ? maxima_
            : reduceOverRanges(
                  state_.n_fluid, Maxima{0.0, 0.0},
                  [&](std::size_t begin, std::size_t end) { return stepMaxima(begin, end); },
                  [](Maxima a, Maxima b) {
                      return Maxima{std::max(a[0], b[0]), std::max(a[1], b[1])};
                  });
    const double umax2 = m[0], amax2 = m[1];
    double dt = cfg_.time.cfl * h / (cfg_.physics.c0 + std::sqrt(umax2));
    StepLimit lim = StepLimit::Cfl;
    if (amax2 > 0) {
        const double dt_force = cfg_.time.force_factor * std::sqrt(h / std::sqrt(amax2));
        if (dt_force < dt) {
            dt = dt_force;
            lim = StepLimit::Force;
        }
    }
    if (rates_.min_boundary_distance < cfg_.physics.r0) {
        const double k = boundaryStiffness(rates_.min_boundary_distance, cfg_.physics);
        const double dt_b = cfg_.time.force_factor / std::sqrt(k);
        if (dt_b < dt) {
            dt = dt_b;
            lim = StepLimit::Boundary;
        }
    }
    if (limit)
        *limit = lim;
    return dt;
}

double Simulation::stepSize(double t_limit, StepLimit& limit, bool& lands) const {
    double dt = allowedDt(&limit);
    const double dt_cap = t_limit - time_;
    // Land exactly on t_limit (an output time); avoid leaving a sliver step just before it.
    lands = false;
    if (dt_cap <= dt) {
        dt = dt_cap;
        limit = StepLimit::Output;
        lands = true;
    } else if (dt_cap < 1.5 * dt) {
        dt = 0.5 * dt_cap;
    }
    return dt;
}

std::string Simulation::stalledMessage(double dt, StepLimit lim) const {
    std::string fix;
    switch (lim) {
    case StepLimit::Boundary:
        fix = "the boundary force is too stiff for this particles.dx: lower physics.A (eq. 7) or "
              "physics.D (eq. 6), or physics.n";
        break;
    case StepLimit::Cfl:
        fix = "physics.c0 or a particle's speed is too high for particles.dx: lower physics.c0, "
              "or the forces that drive the particles (physics.A, physics.D, physics.gravity)";
        break;
    case StepLimit::Force:
        fix = "the accelerations are far too large: check physics.A, physics.D and "
              "physics.gravity";
        break;
    default:
        fix = "raise time.dt";
        break;
    }
    return fmt::format("time no longer advances at step {}, t = {:.6g} s: the step dt = {:.3g} s "
                       "(limited by the {} criterion) is below the resolution of t; {}",
                       steps_, time_, dt, stepLimitName(lim), fix);
}

void Simulation::step(double t_limit) {
    const IntegratorType scheme = cfg_.time.integrator;
    StepLimit lim = StepLimit::Cfl;
    bool lands = false;
    double dt = 0;
    // integrate: the step size, then each update stage of the integrator, and after a stage
    // that needs them the rates at the new state: neighbours, pressure, fluid_forces (the pair
    // terms of physics.hpp) and boundary_force, timed inside evaluate().
    {
        PhaseTimer t(&times_, PhaseTimes::Integrate);
        dt = stepSize(t_limit, lim, lands);
    }
    // A step that does not move the clock would be repeated for ever (advanceTo and relax loop
    // until the clock reaches their target): stop with what limited it.
    if (!lands && !(time_ + dt > time_))
        throw InstabilityError(stalledMessage(dt, lim));
    if (double(steps_) >= kMaxSteps)
        throw InstabilityError(fmt::format("{:.0e} steps reached at t = {:.6g} s, the most a run "
                                           "may take: the step dt = {:.3g} s (limited by the {} "
                                           "criterion) is far too small",
                                           kMaxSteps, time_, dt, stepLimitName(lim)));
    const double t_new = lands ? t_limit : time_ + dt;
    maxima_valid_ = false;
    // The guards' scan runs in the last stage's loop when nothing changes the fluid after it
    // (Shepard, shifting); the first failing particle of any range, as an atomic minimum. With
    // leapfrog, whose last stage is followed by no rate evaluation, the same loop takes the next
    // step size's maxima, which hold when the guards then change nothing.
    const bool scan_in_stage =
        !terms_.shifting && !(terms_.shepard && (steps_ + 1) % cfg_.physics.shepard_interval == 0);
    const bool maxima_in_stage =
        scan_in_stage && scheme == IntegratorType::Leapfrog && cfg_.time.adaptive;
    std::atomic<std::size_t> first_failing{state_.n_fluid};
    std::atomic<double> umax2{0.0}, amax2{0.0};
    const auto scan = [&](std::size_t begin, std::size_t end) {
        Maxima m{};
        atomicMin(first_failing, firstFailing(begin, end, maxima_in_stage ? &m : nullptr));
        if (maxima_in_stage) {
            atomicMax(umax2, m[0]);
            atomicMax(amax2, m[1]);
        }
    };
    for (int stage = 0; stage < kIntegratorStages; ++stage) {
        {
            PhaseTimer t(&times_, PhaseTimes::Integrate);
            // The stage before an evaluation runs the evaluation's first pass (the pressures, the
            // list check's displacement) in its own loop.
            RangeFunction then;
            if (ratesAfterStage(scheme, stage))
                then = evaluator_.stagePass(state_);
            if (scan_in_stage && stage == kIntegratorStages - 1)
                then = then ? RangeFunction([&, pressures = then](std::size_t b, std::size_t e) {
                    pressures(b, e);
                    scan(b, e);
                })
                            : RangeFunction(scan);
            integratorStage(scheme, stage, state_, rates_, dt, terms_, scratch_, then);
            // The bodies where they are at the time of the rates: the step's end, or its middle
            // after the predictor's half step.
            if (!bodies_.empty() && ratesAfterStage(scheme, stage))
                moveBodies(scheme == IntegratorType::PredictorCorrector && stage == 0
                               ? time_ + 0.5 * dt
                               : t_new);
        }
        if (ratesAfterStage(scheme, stage))
            evaluator_.evaluate(state_, rates_, &times_, true, reorder());
    }
    time_ = t_new;
    ++steps_;
    last_dt_ = dt;
    last_limit_ = lim;
    ++limit_counts_[static_cast<std::size_t>(lim)];
    // shepard (when on): density re-initialised every physics.shepard_interval steps.
    if (terms_.shepard && steps_ % cfg_.physics.shepard_interval == 0) {
        PhaseTimer t(&times_, PhaseTimes::Shepard);
        evaluator_.shepard(state_);
    }
    // shifting (when on): the particles moved down the concentration gradient (shifting.hpp),
    // from the neighbour list of the last rate evaluation, at the positions it saw.
    if (terms_.shifting) {
        PhaseTimer t(&times_, PhaseTimes::Shifting);
        shifter_.apply(state_, dt, evaluator_.fluidNeighbours(), evaluator_.wallGrid());
    }
    // guards: NaN/inf, density range, particles leaving the domain.
    {
        PhaseTimer t(&times_, PhaseTimes::Guards);
        checkGuards(scan_in_stage ? first_failing.load() : kScanHere);
    }
    if (maxima_in_stage && first_failing.load() == state_.n_fluid) {
        maxima_ = {umax2.load(), amax2.load()};
        maxima_valid_ = true;
    }
}

void Simulation::dampVelocities(double tau) {
    maxima_valid_ = false;
    const double damp = std::exp(-last_dt_ / tau);
    for (std::size_t i = 0; i < state_.n_fluid; ++i) {
        state_.u[i] *= damp;
        state_.v[i] *= damp;
    }
}

void Simulation::finishRelaxation(bool relaxed) {
    maxima_valid_ = false;
    const std::size_t nf = state_.n_fluid;
    if (relaxed) {
        relax_steps_ = steps_;
        double umax2 = 0;
        for (std::size_t i = 0; i < nf; ++i)
            umax2 = std::max(umax2, state_.u[i] * state_.u[i] + state_.v[i] * state_.v[i]);
        relax_residual_ = std::sqrt(umax2);
    }
    bool gates = false;
    for (std::size_t i = nf; i < state_.size(); ++i)
        if (state_.gate[i]) {
            state_.lost[i] = 1;
            gates = true;
        }
    if (gates)
        evaluator_.rebuildBoundaryGrid(state_);
    for (std::size_t i = 0; i < nf; ++i)
        state_.u[i] = state_.v[i] = 0.0;
    time_ = 0.0;
    if (!bodies_.empty()) {
        if (gates) // the wall volumes without the gates
            declareMovingBoundary();
        moveBodies(time_);
    }
    steps_ = 0;
    limit_counts_ = {};
    evaluator_.evaluate(state_, rates_, &times_, false, reorder());
}

namespace {

/// The three guards of a fluid particle, each written once and without a branch (so that a scan
/// over many particles vectorises): every value finite, the density within the guard, the
/// position inside the walls' particle lines `c`. Returns a bit set for each that the particle
/// fails (kNotFinite, kDensity, kBeyond), in `Bits` (64 bits in a loop over doubles, which then
/// vectorises without narrowing the comparisons' masks).
enum : unsigned { kNotFinite = 1, kDensity = 2, kBeyond = 4 };
template <class Bits = unsigned>
inline Bits guardFailures(double x, double y, double u, double v, double rho, double rho0,
                          double guard, const Bounds& c) {
    // Finite: x - x is 0 for a finite x, NaN for an infinite or NaN one.
    const double all = (x - x) + (y - y) + (u - u) + (v - v) + (rho - rho);
    return (static_cast<Bits>(!(all == 0.0)) * kNotFinite) |
           (static_cast<Bits>(std::abs(rho / rho0 - 1.0) > guard) * kDensity) |
           ((static_cast<Bits>(x < c.xmin) | static_cast<Bits>(x > c.xmax) |
             static_cast<Bits>(y < c.ymin)) *
            kBeyond);
}

/// The guards of the fluid particles of a state. failed(i): guardFailures of particle i (its
/// lost flag not read).
struct Guards {
    const double *x, *y, *u, *v, *rho;
    double rho0, guard;
    Bounds c;

    Guards(const ParticleSet& s, const PhysicsParams& ph, const Bounds& containment)
        : x(s.x.data()), y(s.y.data()), u(s.u.data()), v(s.v.data()), rho(s.rho.data()),
          rho0(ph.rho0), guard(ph.density_guard), c(containment) {}

    unsigned failed(std::size_t i) const {
        return guardFailures(x[i], y[i], u[i], v[i], rho[i], rho0, guard, c);
    }
};

/// Whether a particle of [lo, hi) not lost fails a guard (guardFailures), on arrays passed as
/// restrict parameters and or-ed without a branch (the compiler vectorises it only so).
/// `kMaxima`: the same loop raises `um` and `am` as raiseMaxima over [lo, hi) does.
template <bool kMaxima>
SPH_ISA_CLONES bool anyFailsOn(std::size_t lo, std::size_t hi, const std::uint8_t* __restrict lost,
                               const double* __restrict x, const double* __restrict y,
                               const double* __restrict u, const double* __restrict v,
                               const double* __restrict rho, const double* __restrict ax,
                               const double* __restrict ay, double rho0, double guard, Bounds c,
                               double& um, double& am) {
    std::uint64_t any = 0;
    std::int64_t ub = 0, ab = 0;
    for (std::size_t i = lo; i < hi; ++i) {
        // The guards' bits as wide as the doubles (as the mask): no packing of masks.
        const std::uint64_t in_flow = inFlowMask(lost[i]);
        any |=
            guardFailures<std::uint64_t>(x[i], y[i], u[i], v[i], rho[i], rho0, guard, c) & in_flow;
        if constexpr (kMaxima)
            raiseMaximaBits(u[i], v[i], ax[i], ay[i], in_flow, ub, ab);
    }
    if constexpr (kMaxima) {
        um = std::max(um, std::bit_cast<double>(ub));
        am = std::max(am, std::bit_cast<double>(ab));
    }
    return any != 0;
}

} // namespace

std::size_t Simulation::firstFailing(std::size_t begin, std::size_t end, Maxima* maxima) const {
    // The guards of every particle of a block evaluated and or-ed, without a branch (anyFailsOn,
    // vectorised), and only a block where one fails looked at particle by particle.
    const Guards g(state_, cfg_.physics, containment_);
    const std::uint8_t* lost = state_.lost.data();
    const double *ax = rates_.ax.data(), *ay = rates_.ay.data();
    double um = 0, am = 0;
    // The smallest id among the failing particles: the stored order is not the id order.
    const std::uint32_t* ids = evaluator_.ids().data();
    std::size_t first = state_.n_fluid;
    constexpr std::size_t kBlock = 256;
    for (std::size_t lo = begin; lo < end; lo += kBlock) {
        const std::size_t hi = std::min(end, lo + kBlock);
        const bool any = maxima ? anyFailsOn<true>(lo, hi, lost, g.x, g.y, g.u, g.v, g.rho, ax, ay,
                                                   g.rho0, g.guard, g.c, um, am)
                                : anyFailsOn<false>(lo, hi, lost, g.x, g.y, g.u, g.v, g.rho, ax, ay,
                                                    g.rho0, g.guard, g.c, um, am);
        if (any)
            for (std::size_t i = lo; i < hi; ++i)
                if (!lost[i] && g.failed(i) != 0)
                    first = std::min<std::size_t>(first, ids[i]);
    }
    if (maxima)
        *maxima = {um, am};
    return first;
}

void Simulation::checkGuards(std::size_t first) {
    const PhysicsParams& ph = cfg_.physics;
    const std::size_t n = state_.n_fluid;
    // The checks are Guards' (the scan's); the messages name the first one a particle fails.
    const Bounds& c = containment_;
    const Guards g(state_, ph, c);
    // A parallel scan (firstFailing, here or in the step's last update stage) finds the smallest
    // id of a particle that fails one of them; the particles of smaller ids pass them all, so
    // the serial loop, in id order, starts there, with the same outcome and messages as from id
    // 0. (The minimum id is the same whatever the threads' shares and the storage order.)
    if (first == kScanHere)
        first = reduceOverRanges(
            n, n, [&](std::size_t begin, std::size_t end) { return firstFailing(begin, end); },
            [](std::size_t a, std::size_t b) { return std::min(a, b); });
    if (first >= n)
        return;
    const std::vector<std::uint32_t> slots = fluidSlots();
    for (std::size_t id = first; id < n; ++id) {
        const std::size_t i = slots[id];
        if (state_.lost[i])
            continue;
        const unsigned failed = g.failed(i);
        if (failed & kNotFinite) {
            const double vals[5] = {state_.x[i], state_.y[i], state_.u[i], state_.v[i],
                                    state_.rho[i]};
            static constexpr const char* names[5] = {"x", "y", "u", "v", "density"};
            int q = 0;
            while (std::isfinite(vals[q]))
                ++q;
            throw InstabilityError(fmt::format(
                "unstable at step {}, t = {:.6f} s: fluid particle {} has {} = {} (last dt "
                "{:.3g} s, limited by {}). Try a smaller time.cfl, a larger physics.alpha "
                "or physics.delta > 0.",
                steps_, time_, id, names[q], vals[q], last_dt_, stepLimitName(last_limit_)));
        }
        if (failed & kDensity)
            throw InstabilityError(fmt::format(
                "unstable at step {}, t = {:.6f} s: fluid particle {} at ({:.4f}, {:.4f}) m has "
                "density {:.1f} kg/m^3 (|rho/rho0 - 1| = {:.3f} > physics.density_guard = {}). "
                "Try a larger physics.c0, physics.delta > 0, a larger physics.alpha or a smaller "
                "time.cfl.",
                steps_, time_, id, state_.x[i], state_.y[i], state_.rho[i],
                std::abs(state_.rho[i] / ph.rho0 - 1.0), ph.density_guard));
        if (failed & kBeyond) {
            state_.lost[i] = 1;
            ++lost_count_;
            const double speed = std::hypot(state_.u[i], state_.v[i]);
            state_.u[i] = state_.v[i] = 0;
            // Beyond the walls' particle lines a particle has gone through the wall on that
            // side; without walls around the fluid it has left the open domain.
            const char* side = state_.y[i] < c.ymin   ? "the floor (bottom)"
                               : state_.x[i] < c.xmin ? "the left wall"
                                                      : "the right wall";
            const char* edge = state_.y[i] < c.ymin   ? "bottom"
                               : state_.x[i] < c.xmin ? "left"
                                                      : "right";
            if (static_cast<double>(lost_count_) > ph.max_lost_fraction * static_cast<double>(n))
                throw InstabilityError(fmt::format(
                    "unstable at step {}, t = {:.6f} s: {} of {} fluid particles have left the "
                    "domain (more than physics.max_lost_fraction = {}); the latest, particle {}, "
                    "{} at ({:.4f}, {:.4f}) m with speed {:.2f} m/s. {}",
                    steps_, time_, lost_count_, n, ph.max_lost_fraction, id,
                    walled_ ? fmt::format("went through {} and left", side)
                            : fmt::format("left through the domain's {} edge", edge),
                    state_.x[i], state_.y[i], speed,
                    walled_ ? "Particles leaking through a wall: try a smaller "
                              "particles.boundary_spacing, a larger physics.A or a smaller "
                              "time.cfl."
                            : "The case has no walls around its fluid: add [[wall]] entries "
                              "that enclose it, or raise physics.max_lost_fraction."));
        }
    }
}

Snapshot Simulation::snapshot() const {
    Snapshot s;
    s.case_name = case_name_;
    s.title = title_;
    s.time = time_;
    s.step = steps_;
    s.dx = cfg_.dx;
    s.boundary_spacing = cfg_.boundary_spacing;
    s.rho0 = cfg_.physics.rho0;
    s.kernel = cfg_.physics.kernel;
    s.h = cfg_.h();
    s.bounds = view_;
    // Removed gate particles are not part of the picture; lost fluid stays (frozen where it left).
    // In id order: the fluid particles by id, then the boundary ones.
    const std::size_t nf = state_.n_fluid;
    std::size_t n = nf;
    for (std::size_t i = nf; i < state_.size(); ++i)
        n += !state_.lost[i];
    s.resize(n);
    const std::vector<std::uint32_t> slots = fluidSlots();
    std::size_t k = 0;
    for (std::size_t id = 0; id < state_.size(); ++id) {
        if (id >= nf && state_.lost[id])
            continue;
        const std::size_t i = id < nf ? slots[id] : id;
        s.x[k] = state_.x[i];
        s.y[k] = state_.y[i];
        s.u[k] = state_.u[i];
        s.v[k] = state_.v[i];
        s.rho[k] = state_.rho[i];
        s.kind[k] = state_.kind[i];
        s.id[k] = static_cast<std::int64_t>(id);
        s.p[k] = i < nf ? pressureFromDensity(state_.rho[i], cfg_.physics) : 0.0;
        ++k;
    }
    return s;
}

std::vector<std::uint32_t> Simulation::fluidSlots() const {
    const std::vector<std::uint32_t>& ids = evaluator_.ids();
    std::vector<std::uint32_t> slots(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i)
        slots[ids[i]] = static_cast<std::uint32_t>(i);
    return slots;
}

ParticleSet Simulation::particles() const {
    ParticleSet p = state_;
    const std::vector<std::uint32_t> slots = fluidSlots();
    std::vector<double> spare;
    renumberParticles(p, slots, spare);
    return p;
}

SimulationState Simulation::state() const {
    SimulationState st;
    st.particles = particles();
    st.rates = rates_;
    {
        // The rates in id order too.
        const std::vector<std::uint32_t> slots = fluidSlots();
        std::vector<double> spare;
        for (std::vector<double>* a :
             {&st.rates.ax, &st.rates.ay, &st.rates.drho, &st.rates.de, &st.rates.xu, &st.rates.xv})
            if (a->size() >= slots.size())
                renumber(*a, slots, spare);
    }
    st.time = time_;
    st.last_dt = last_dt_;
    st.relax_residual = relax_residual_;
    st.steps = steps_;
    st.relax_steps = relax_steps_;
    st.last_limit = last_limit_;
    st.limit_counts = limit_counts_;
    st.lost_count = lost_count_;
    st.evaluator = evaluator_.state();
    return st;
}

void Simulation::restore(const SimulationState& st) {
    maxima_valid_ = false;
    if (st.particles.size() != state_.size() || st.particles.n_fluid != state_.n_fluid)
        throw IoError(fmt::format("the checkpoint holds {} particles ({} fluid), the case {} ({}): "
                                  "it belongs to another case or resolution",
                                  st.particles.size(), st.particles.n_fluid, state_.size(),
                                  state_.n_fluid));
    state_ = st.particles;
    rates_ = st.rates;
    time_ = st.time;
    last_dt_ = st.last_dt;
    relax_residual_ = st.relax_residual;
    steps_ = st.steps;
    relax_steps_ = st.relax_steps;
    last_limit_ = st.last_limit;
    limit_counts_ = st.limit_counts;
    lost_count_ = st.lost_count;
    // The bodies' accelerations are not in the state: the next step moves the bodies (and sets
    // them) before its first rate evaluation, the first to read them.
    if (!bodies_.empty())
        declareMovingBoundary();
    // The fluid particles (given in id order) and their rates into the stored order the run had
    // at the checkpoint.
    evaluator_.restore(st.evaluator, state_, [this](const std::vector<std::uint32_t>& from) {
        renumberFluid(from, false);
        for (std::vector<double>* a :
             {&rates_.ax, &rates_.ay, &rates_.drho, &rates_.de, &rates_.xu, &rates_.xv})
            if (a->size() >= from.size()) {
                std::vector<double> spare;
                renumber(*a, from, spare);
            }
    });
}

} // namespace sph
