#include "sph/integrator.hpp"

#include <cstddef>
#include <vector>

// The loops are element-wise (each particle's update reads only its own values), so sharing
// them among threads changes no result.
namespace sph {
namespace {

/// Copies the fluid part of the state into the scratch arrays.
void save(IntegratorScratch& o, const ParticleSet& s, bool energy) {
    const auto n = static_cast<std::ptrdiff_t>(s.n_fluid);
    o.x.assign(s.x.begin(), s.x.begin() + n);
    o.y.assign(s.y.begin(), s.y.begin() + n);
    o.u.assign(s.u.begin(), s.u.begin() + n);
    o.v.assign(s.v.begin(), s.v.begin() + n);
    o.rho.assign(s.rho.begin(), s.rho.begin() + n);
    if (energy)
        o.e.assign(s.e.begin(), s.e.begin() + n);
}

/// Runs f(i) for every fluid particle still in the flow, shared among the threads.
template <class F> void forActiveFluid(const ParticleSet& s, F&& f) {
    const auto n = static_cast<std::ptrdiff_t>(s.n_fluid);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        if (!s.lost[i])
            f(i);
    }
}

} // namespace

void predictorHalfStep(ParticleSet& s, const Rates& r, double dt, const ActiveTerms& terms,
                       IntegratorScratch& o) {
    const bool energy = terms.energy, xsph = terms.xsph;
    save(o, s, energy);
    const double hdt = 0.5 * dt;
    forActiveFluid(s, [&](std::size_t i) {
        s.x[i] = o.x[i] + hdt * (o.u[i] + (xsph ? r.xu[i] : 0.0));
        s.y[i] = o.y[i] + hdt * (o.v[i] + (xsph ? r.xv[i] : 0.0));
        s.u[i] = o.u[i] + hdt * r.ax[i];
        s.v[i] = o.v[i] + hdt * r.ay[i];
        s.rho[i] = o.rho[i] + hdt * r.drho[i];
        if (energy)
            s.e[i] = o.e[i] + hdt * r.de[i];
    });
}

void correctorFullStep(ParticleSet& s, const Rates& r, double dt, const ActiveTerms& terms,
                       const IntegratorScratch& o) {
    const bool energy = terms.energy, xsph = terms.xsph;
    const double hdt = 0.5 * dt;
    forActiveFluid(s, [&](std::size_t i) {
        s.u[i] = o.u[i] + dt * r.ax[i];
        s.v[i] = o.v[i] + dt * r.ay[i];
        s.x[i] = o.x[i] + hdt * (o.u[i] + s.u[i]) + (xsph ? dt * r.xu[i] : 0.0);
        s.y[i] = o.y[i] + hdt * (o.v[i] + s.v[i]) + (xsph ? dt * r.xv[i] : 0.0);
        s.rho[i] = o.rho[i] + dt * r.drho[i];
        if (energy)
            s.e[i] = o.e[i] + dt * r.de[i];
    });
}

void leapfrogKickDrift(ParticleSet& s, const Rates& r, double dt, const ActiveTerms& terms,
                       IntegratorScratch& half) {
    const std::size_t n = s.n_fluid;
    const bool energy = terms.energy, xsph = terms.xsph;
    // The half-step velocity, density and energy, written below for every particle the kick
    // reads back (positions are not kept: leapfrog needs no copy of them).
    half.u.resize(n);
    half.v.resize(n);
    half.rho.resize(n);
    if (energy)
        half.e.resize(n);
    const double hdt = 0.5 * dt;
    forActiveFluid(s, [&](std::size_t i) {
        half.u[i] = s.u[i] + hdt * r.ax[i];
        half.v[i] = s.v[i] + hdt * r.ay[i];
        half.rho[i] = s.rho[i] + hdt * r.drho[i];
        if (energy)
            half.e[i] = s.e[i] + hdt * r.de[i];
        s.x[i] += dt * (half.u[i] + (xsph ? r.xu[i] : 0.0));
        s.y[i] += dt * (half.v[i] + (xsph ? r.xv[i] : 0.0));
        // Predicted end-of-step values for the rate evaluation.
        s.u[i] += dt * r.ax[i];
        s.v[i] += dt * r.ay[i];
        s.rho[i] += dt * r.drho[i];
        if (energy)
            s.e[i] += dt * r.de[i];
    });
}

void leapfrogKick(ParticleSet& s, const Rates& r, double dt, const ActiveTerms& terms,
                  const IntegratorScratch& half) {
    const bool energy = terms.energy;
    const double hdt = 0.5 * dt;
    forActiveFluid(s, [&](std::size_t i) {
        s.u[i] = half.u[i] + hdt * r.ax[i];
        s.v[i] = half.v[i] + hdt * r.ay[i];
        s.rho[i] = half.rho[i] + hdt * r.drho[i];
        if (energy)
            s.e[i] = half.e[i] + hdt * r.de[i];
    });
}

void integratorStage(IntegratorType type, int stage, ParticleSet& s, const Rates& r, double dt,
                     const ActiveTerms& terms, IntegratorScratch& scratch) {
    if (type == IntegratorType::Leapfrog) {
        if (stage == 0)
            leapfrogKickDrift(s, r, dt, terms, scratch);
        else
            leapfrogKick(s, r, dt, terms, scratch);
    } else {
        if (stage == 0)
            predictorHalfStep(s, r, dt, terms, scratch);
        else
            correctorFullStep(s, r, dt, terms, scratch);
    }
}

} // namespace sph
