#include "sph/integrator.hpp"

#include "sph/parallel.hpp"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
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

/// Runs f(i) for every fluid particle still in the flow, shared among the threads, and `then`
/// over each thread's range after it.
template <class F> void forActiveFluid(const ParticleSet& s, F&& f, const RangeFunction& then) {
    forRanges(s.n_fluid, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i)
            if (!s.lost[i])
                f(i);
        if (then)
            then(begin, end);
    });
}

} // namespace

void predictorHalfStep(ParticleSet& s, const Rates& r, double dt, const ActiveTerms& terms,
                       IntegratorScratch& o, const RangeFunction& then) {
    const bool energy = terms.energy, xsph = terms.xsph;
    save(o, s, energy);
    const double hdt = 0.5 * dt;
    forActiveFluid(
        s,
        [&](std::size_t i) {
            s.x[i] = o.x[i] + hdt * (o.u[i] + (xsph ? r.xu[i] : 0.0));
            s.y[i] = o.y[i] + hdt * (o.v[i] + (xsph ? r.xv[i] : 0.0));
            s.u[i] = o.u[i] + hdt * r.ax[i];
            s.v[i] = o.v[i] + hdt * r.ay[i];
            s.rho[i] = o.rho[i] + hdt * r.drho[i];
            if (energy)
                s.e[i] = o.e[i] + hdt * r.de[i];
        },
        then);
}

void correctorFullStep(ParticleSet& s, const Rates& r, double dt, const ActiveTerms& terms,
                       const IntegratorScratch& o, const RangeFunction& then) {
    const bool energy = terms.energy, xsph = terms.xsph;
    const double hdt = 0.5 * dt;
    forActiveFluid(
        s,
        [&](std::size_t i) {
            s.u[i] = o.u[i] + dt * r.ax[i];
            s.v[i] = o.v[i] + dt * r.ay[i];
            s.x[i] = o.x[i] + hdt * (o.u[i] + s.u[i]) + (xsph ? dt * r.xu[i] : 0.0);
            s.y[i] = o.y[i] + hdt * (o.v[i] + s.v[i]) + (xsph ? dt * r.xv[i] : 0.0);
            s.rho[i] = o.rho[i] + dt * r.drho[i];
            if (energy)
                s.e[i] = o.e[i] + dt * r.de[i];
        },
        then);
}

namespace {

/// `frozen ? old_value : new_value`, as a bit mask rather than a branch: the compiler turns a
/// select whose one side is the stored value back into a conditional store, which it cannot
/// vectorise.
inline double unlessFrozen(std::uint8_t frozen, double old_value, double new_value) {
    const std::uint64_t keep = 0 - static_cast<std::uint64_t>(frozen != 0);
    return std::bit_cast<double>((std::bit_cast<std::uint64_t>(new_value) & ~keep) |
                                 (std::bit_cast<std::uint64_t>(old_value) & keep));
}

// Leapfrog's updates as loops over [begin, end) of one quantity each, on arrays passed as
// restrict parameters (the compiler vectorises them only then); every particle is computed and
// the lost ones (`lost` != 0) keep their values. The arithmetic is that of one particle at a
// time.

/// out = a + c b, every particle (the half-step values; a lost particle's are not read).
SPH_ISA_CLONES void scaledSum(std::size_t begin, std::size_t end, double* __restrict out,
                              const double* __restrict a, double c, const double* __restrict b) {
    for (std::size_t i = begin; i < end; ++i)
        out[i] = a[i] + c * b[i];
}

/// out = a + c b where not lost.
SPH_ISA_CLONES void scaledSumUnlessLost(std::size_t begin, std::size_t end,
                                        const std::uint8_t* __restrict lost, double* __restrict out,
                                        const double* __restrict a, double c,
                                        const double* __restrict b) {
    for (std::size_t i = begin; i < end; ++i)
        out[i] = unlessFrozen(lost[i], out[i], a[i] + c * b[i]);
}

/// q += c b where not lost.
SPH_ISA_CLONES void addScaledUnlessLost(std::size_t begin, std::size_t end,
                                        const std::uint8_t* __restrict lost, double* __restrict q,
                                        double c, const double* __restrict b) {
    for (std::size_t i = begin; i < end; ++i)
        q[i] = unlessFrozen(lost[i], q[i], q[i] + c * b[i]);
}

/// The drift, x += dt (u_half + XSPH correction) where not lost; without XSPH (`corr` null) the
/// correction is +0.0, as the expression with the term off adds.
template <bool kXsph>
SPH_ISA_CLONES void driftUnlessLost(std::size_t begin, std::size_t end,
                                    const std::uint8_t* __restrict lost, double* __restrict x,
                                    double dt, const double* __restrict u_half,
                                    const double* __restrict corr) {
    for (std::size_t i = begin; i < end; ++i)
        x[i] = unlessFrozen(lost[i], x[i], x[i] + dt * (u_half[i] + (kXsph ? corr[i] : 0.0)));
}

/// forRanges in tiles of 2 048 particles: the one-quantity loops of a stage run tile by tile,
/// so a tile's arrays are still in cache for the next loop (at a million particles the stage
/// would otherwise stream every array from memory once per loop).
template <class F> void forTiles(std::size_t n, F&& f) {
    constexpr std::size_t kTile = 2048;
    forRanges(n, [&](std::size_t begin, std::size_t end) {
        for (std::size_t t = begin; t < end; t += kTile)
            f(t, std::min(end, t + kTile));
    });
}

} // namespace

void leapfrogKickDrift(ParticleSet& s, const Rates& r, double dt, const ActiveTerms& terms,
                       IntegratorScratch& half, const RangeFunction& then) {
    const std::size_t n = s.n_fluid;
    const bool energy = terms.energy, xsph = terms.xsph;
    // The half-step velocity, density and energy (positions are not kept: leapfrog needs no
    // copy of them).
    half.u.resize(n);
    half.v.resize(n);
    half.rho.resize(n);
    if (energy)
        half.e.resize(n);
    const double hdt = 0.5 * dt;
    const std::uint8_t* lost = s.lost.data();
    forTiles(n, [&](std::size_t b, std::size_t e) {
        scaledSum(b, e, half.u.data(), s.u.data(), hdt, r.ax.data());
        scaledSum(b, e, half.v.data(), s.v.data(), hdt, r.ay.data());
        scaledSum(b, e, half.rho.data(), s.rho.data(), hdt, r.drho.data());
        if (energy)
            scaledSum(b, e, half.e.data(), s.e.data(), hdt, r.de.data());
        if (xsph) {
            driftUnlessLost<true>(b, e, lost, s.x.data(), dt, half.u.data(), r.xu.data());
            driftUnlessLost<true>(b, e, lost, s.y.data(), dt, half.v.data(), r.xv.data());
        } else {
            driftUnlessLost<false>(b, e, lost, s.x.data(), dt, half.u.data(), nullptr);
            driftUnlessLost<false>(b, e, lost, s.y.data(), dt, half.v.data(), nullptr);
        }
        // Predicted end-of-step values for the rate evaluation.
        addScaledUnlessLost(b, e, lost, s.u.data(), dt, r.ax.data());
        addScaledUnlessLost(b, e, lost, s.v.data(), dt, r.ay.data());
        addScaledUnlessLost(b, e, lost, s.rho.data(), dt, r.drho.data());
        if (energy)
            addScaledUnlessLost(b, e, lost, s.e.data(), dt, r.de.data());
        if (then)
            then(b, e);
    });
}

void leapfrogKick(ParticleSet& s, const Rates& r, double dt, const ActiveTerms& terms,
                  const IntegratorScratch& half, const RangeFunction& then) {
    const double hdt = 0.5 * dt;
    const std::uint8_t* lost = s.lost.data();
    forTiles(s.n_fluid, [&](std::size_t b, std::size_t e) {
        scaledSumUnlessLost(b, e, lost, s.u.data(), half.u.data(), hdt, r.ax.data());
        scaledSumUnlessLost(b, e, lost, s.v.data(), half.v.data(), hdt, r.ay.data());
        scaledSumUnlessLost(b, e, lost, s.rho.data(), half.rho.data(), hdt, r.drho.data());
        if (terms.energy)
            scaledSumUnlessLost(b, e, lost, s.e.data(), half.e.data(), hdt, r.de.data());
        if (then)
            then(b, e);
    });
}

void integratorStage(IntegratorType type, int stage, ParticleSet& s, const Rates& r, double dt,
                     const ActiveTerms& terms, IntegratorScratch& scratch,
                     const RangeFunction& then) {
    if (type == IntegratorType::Leapfrog) {
        if (stage == 0)
            leapfrogKickDrift(s, r, dt, terms, scratch, then);
        else
            leapfrogKick(s, r, dt, terms, scratch, then);
    } else {
        if (stage == 0)
            predictorHalfStep(s, r, dt, terms, scratch, then);
        else
            correctorFullStep(s, r, dt, terms, scratch, then);
    }
}

} // namespace sph
