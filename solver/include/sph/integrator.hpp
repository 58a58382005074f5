#pragma once
// Second-order time integrators over the fluid particles of a ParticleSet. Both take the rates
// valid for the state on entry and leave the rates valid for the state on exit, so a driver
// steps repeatedly and the rates are never computed twice for the same state.
//
// A step of either scheme is two update stages with rate evaluations between them:
//   leapfrog:            stage 0 (kick + drift), rates, stage 1 (kick)
//   predictor-corrector: stage 0 (half step), rates, stage 1 (full step), rates
// Simulation::step runs the stages itself so that each is timed as its own phase;
// integratorStep is the same sequence around a rate function.
#include "sph/params.hpp"
#include "sph/particles.hpp"

#include <cstddef>
#include <functional>
#include <vector>

namespace sph {

/// Computes the rates of the fluid particles of a state.
using RateFunction = std::function<void(const ParticleSet&, Rates&)>;

/// A pass over the fluid particles [begin, end) that an update stage runs over each range once
/// it has updated it, in the stage's own loop (one parallel region for both): an element-wise
/// pass that reads the stage's new values, such as the pressures from the new densities
/// (RateEvaluator::pressurePass), gives the same values as after the stage and costs no team of
/// threads of its own. Empty: none.
using RangeFunction = std::function<void(std::size_t begin, std::size_t end)>;

/// Storage a step needs besides the state (the start-of-step or half-step values), owned by the
/// caller so that steps allocate nothing and share no hidden state.
struct IntegratorScratch {
    std::vector<double> x, y, u, v, rho, e;
};

/// Update stages per step, for both schemes.
inline constexpr int kIntegratorStages = 2;

/// Kick-drift-kick leapfrog, stage 0: u½ = u + dt/2 a, rho½ = rho + dt/2 drho (kept in `half`),
/// x' = x + dt (u½ + XSPH correction), and the state the rates are then evaluated at: velocity
/// and density predicted to the new time, u + dt a and rho + dt drho.
void leapfrogKickDrift(ParticleSet& s, const Rates& rates, double dt, const ActiveTerms& terms,
                       IntegratorScratch& half, const RangeFunction& then = {});
/// Leapfrog, stage 1, with the rates at the predicted state: u' = u½ + dt/2 a',
/// rho' = rho½ + dt/2 drho'.
void leapfrogKick(ParticleSet& s, const Rates& rates, double dt, const ActiveTerms& terms,
                  const IntegratorScratch& half, const RangeFunction& then = {});

/// Monaghan's predictor-corrector (midpoint) scheme, stage 0: saves the state in `start` and
/// moves to the half state x* = x + dt/2 (u + XSPH correction), u* = u + dt/2 a,
/// rho* = rho + dt/2 drho.
void predictorHalfStep(ParticleSet& s, const Rates& rates, double dt, const ActiveTerms& terms,
                       IntegratorScratch& start, const RangeFunction& then = {});
/// Predictor-corrector, stage 1, with the rates at the half state: u' = u + dt a*,
/// x' = x + dt (u + u')/2 (+ dt XSPH correction), rho' = rho + dt drho*. The rates at the new
/// state follow (for the next step and the step-size choice).
void correctorFullStep(ParticleSet& s, const Rates& rates, double dt, const ActiveTerms& terms,
                       const IntegratorScratch& start, const RangeFunction& then = {});

/// Update stage `stage` (0 or 1) of a step of `type`, with `then` run over each range of fluid
/// particles once the stage has updated it (every fluid particle, lost ones included).
void integratorStage(IntegratorType type, int stage, ParticleSet& s, const Rates& rates, double dt,
                     const ActiveTerms& terms, IntegratorScratch& scratch,
                     const RangeFunction& then = {});

/// Whether the rates are evaluated after update stage `stage` of `type`.
inline bool ratesAfterStage(IntegratorType type, int stage) {
    return stage == 0 || type == IntegratorType::PredictorCorrector;
}

/// One whole step: the update stages of `type` with `f` evaluating the rates between them.
inline void integratorStep(IntegratorType type, ParticleSet& s, Rates& rates, double dt,
                           const RateFunction& f, const ActiveTerms& terms,
                           IntegratorScratch& scratch) {
    for (int stage = 0; stage < kIntegratorStages; ++stage) {
        integratorStage(type, stage, s, rates, dt, terms, scratch);
        if (ratesAfterStage(type, stage))
            f(s, rates);
    }
}

/// Rate evaluations one step of `type` costs.
inline int evaluationsPerStep(IntegratorType type) {
    return type == IntegratorType::Leapfrog ? 1 : 2;
}

} // namespace sph
