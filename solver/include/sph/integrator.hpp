#pragma once
// Second-order time integrators over the fluid particles of a ParticleSet. Both take the rates
// valid for the state on entry and leave the rates valid for the state on exit, so a driver
// calls `step` repeatedly and the rates are never computed twice for the same state.
#include "sph/params.hpp"
#include "sph/particles.hpp"

#include <functional>
#include <vector>

namespace sph {

/// Computes the rates of the fluid particles of a state.
using RateFunction = std::function<void(const ParticleSet&, Rates&)>;

/// Storage a step needs besides the state (the start-of-step or half-step values), owned by the
/// caller so that steps allocate nothing and share no hidden state.
struct IntegratorScratch {
    std::vector<double> x, y, u, v, rho, e;
};

/// Monaghan's predictor-corrector (midpoint) scheme, two rate evaluations per step:
///   half state  x* = x + dt/2 u,  u* = u + dt/2 a,  rho* = rho + dt/2 drho
///   rates at the half state, then u' = u + dt a*, x' = x + dt (u + u')/2, rho' = rho + dt drho*
///   rates at the new state (for the next step and the step-size choice).
void predictorCorrectorStep(ParticleSet& s, Rates& rates, double dt, const RateFunction& f,
                            bool energy, IntegratorScratch& scratch);

/// Kick-drift-kick leapfrog, one rate evaluation per step:
///   u½ = u + dt/2 a, rho½ = rho + dt/2 drho, x' = x + dt u½,
///   rates at (x', u + dt a, rho + dt drho) (velocity and density predicted to the new time),
///   u' = u½ + dt/2 a', rho' = rho½ + dt/2 drho'.
void leapfrogStep(ParticleSet& s, Rates& rates, double dt, const RateFunction& f, bool energy,
                  IntegratorScratch& scratch);

inline void integratorStep(IntegratorType type, ParticleSet& s, Rates& rates, double dt,
                           const RateFunction& f, bool energy, IntegratorScratch& scratch) {
    if (type == IntegratorType::Leapfrog)
        leapfrogStep(s, rates, dt, f, energy, scratch);
    else
        predictorCorrectorStep(s, rates, dt, f, energy, scratch);
}

/// Rate evaluations one step of `type` costs.
inline int evaluationsPerStep(IntegratorType type) {
    return type == IntegratorType::Leapfrog ? 1 : 2;
}

} // namespace sph
