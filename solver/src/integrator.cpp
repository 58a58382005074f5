#include "sph/integrator.hpp"

#include <vector>

namespace sph {
namespace {

/// The fluid part of the state at the start of a step.
struct Saved {
    std::vector<double> x, y, u, v, rho, e;
    void save(const ParticleSet& s, bool energy) {
        const std::size_t n = s.n_fluid;
        x.assign(s.x.begin(), s.x.begin() + n);
        y.assign(s.y.begin(), s.y.begin() + n);
        u.assign(s.u.begin(), s.u.begin() + n);
        v.assign(s.v.begin(), s.v.begin() + n);
        rho.assign(s.rho.begin(), s.rho.begin() + n);
        if (energy)
            e.assign(s.e.begin(), s.e.begin() + n);
    }
};

thread_local Saved g_saved; // scratch reused between steps (no allocation per step)

} // namespace

void predictorCorrectorStep(ParticleSet& s, Rates& r, double dt, const RateFunction& f,
                            bool energy) {
    const std::size_t n = s.n_fluid;
    Saved& o = g_saved;
    o.save(s, energy);
    const double hdt = 0.5 * dt;
    for (std::size_t i = 0; i < n; ++i) {
        if (s.lost[i])
            continue;
        s.x[i] = o.x[i] + hdt * o.u[i];
        s.y[i] = o.y[i] + hdt * o.v[i];
        s.u[i] = o.u[i] + hdt * r.ax[i];
        s.v[i] = o.v[i] + hdt * r.ay[i];
        s.rho[i] = o.rho[i] + hdt * r.drho[i];
        if (energy)
            s.e[i] = o.e[i] + hdt * r.de[i];
    }
    f(s, r);
    for (std::size_t i = 0; i < n; ++i) {
        if (s.lost[i])
            continue;
        s.u[i] = o.u[i] + dt * r.ax[i];
        s.v[i] = o.v[i] + dt * r.ay[i];
        s.x[i] = o.x[i] + hdt * (o.u[i] + s.u[i]);
        s.y[i] = o.y[i] + hdt * (o.v[i] + s.v[i]);
        s.rho[i] = o.rho[i] + dt * r.drho[i];
        if (energy)
            s.e[i] = o.e[i] + dt * r.de[i];
    }
    f(s, r);
}

void leapfrogStep(ParticleSet& s, Rates& r, double dt, const RateFunction& f, bool energy) {
    const std::size_t n = s.n_fluid;
    Saved& half = g_saved; // holds the half-step velocity, density and energy
    half.save(s, energy);
    const double hdt = 0.5 * dt;
    for (std::size_t i = 0; i < n; ++i) {
        if (s.lost[i])
            continue;
        half.u[i] = s.u[i] + hdt * r.ax[i];
        half.v[i] = s.v[i] + hdt * r.ay[i];
        half.rho[i] = s.rho[i] + hdt * r.drho[i];
        if (energy)
            half.e[i] = s.e[i] + hdt * r.de[i];
        s.x[i] += dt * half.u[i];
        s.y[i] += dt * half.v[i];
        // Predicted end-of-step values for the rate evaluation.
        s.u[i] += dt * r.ax[i];
        s.v[i] += dt * r.ay[i];
        s.rho[i] += dt * r.drho[i];
        if (energy)
            s.e[i] += dt * r.de[i];
    }
    f(s, r);
    for (std::size_t i = 0; i < n; ++i) {
        if (s.lost[i])
            continue;
        s.u[i] = half.u[i] + hdt * r.ax[i];
        s.v[i] = half.v[i] + hdt * r.ay[i];
        s.rho[i] = half.rho[i] + hdt * r.drho[i];
        if (energy)
            s.e[i] = half.e[i] + hdt * r.de[i];
    }
}

} // namespace sph
