#pragma once
// Particle state as a structure of arrays: one contiguous array per quantity, fluid particles
// first ([0, n_fluid)), boundary particles after them. Boundary particles never move.
#include "sph/snapshot.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sph {

struct ParticleSet {
    std::size_t n_fluid = 0;
    std::vector<double> x, y; ///< m
    std::vector<double> u, v; ///< m/s
    std::vector<double> rho;  ///< kg/m^3
    /// J/kg. Only advanced when energy is on; a Simulation without energy empties it (all 0).
    std::vector<double> e;
    std::vector<ParticleKind> kind;
    /// 1 = inactive: a fluid particle that has left the domain (frozen), or a boundary particle
    /// of a gate that has been removed. Inactive particles take no part in any sum.
    std::vector<std::uint8_t> lost;
    /// 1 = a boundary particle of a gate: present during relaxation, removed at t = 0.
    std::vector<std::uint8_t> gate;

    std::size_t size() const { return x.size(); }
    std::size_t nBoundary() const { return size() - n_fluid; }
    void resize(std::size_t n) {
        x.resize(n);
        y.resize(n);
        u.resize(n);
        v.resize(n);
        rho.resize(n);
        e.resize(n);
        kind.resize(n, ParticleKind::Fluid);
        lost.resize(n, 0);
        gate.resize(n, 0);
    }
};

/// Renumbers the first from.size() entries of `a`: entry k takes the value entry from[k] had (a
/// permutation of them); the entries after them stay. `spare` is scratch, swapped with `a`, so
/// that renumbering several arrays in turn allocates once. An empty `a` stays empty.
template <class T>
void renumber(std::vector<T>& a, const std::vector<std::uint32_t>& from, std::vector<T>& spare) {
    if (a.empty())
        return;
    const std::size_t n = from.size();
    spare.resize(a.size());
    const T* __restrict src = a.data();
    T* __restrict dst = spare.data();
    const std::uint32_t* f = from.data();
    const auto m = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) if (m >= 65536)
    for (std::ptrdiff_t k = 0; k < m; ++k)
        dst[k] = src[f[k]];
    std::copy(a.begin() + m, a.end(), spare.begin() + m);
    a.swap(spare);
}

/// renumber() of every per-particle array of `p` (`spare`: the scratch of its arrays of
/// doubles).
inline void renumberParticles(ParticleSet& p, const std::vector<std::uint32_t>& from,
                              std::vector<double>& spare) {
    for (std::vector<double>* a : {&p.x, &p.y, &p.u, &p.v, &p.rho, &p.e})
        renumber(*a, from, spare);
    std::vector<std::uint8_t> spare8;
    renumber(p.lost, from, spare8);
    renumber(p.gate, from, spare8);
    std::vector<ParticleKind> kinds;
    renumber(p.kind, from, kinds);
}

/// Time derivatives of the moving (fluid) particles: indices [0, n_fluid).
struct Rates {
    std::vector<double> ax, ay; ///< m/s^2
    std::vector<double> drho;   ///< kg/m^3/s
    std::vector<double> de;     ///< J/kg/s. Empty when energy is off.
    /// XSPH velocity correction (m/s): positions move with u + (xu, xv). Empty when XSPH is off.
    std::vector<double> xu, xv;
    double min_boundary_distance = 0; ///< closest fluid-boundary pair seen (m), for the step
    /// Zeroes the rates of n particles; the energy and XSPH arrays only when those terms are on.
    void resize(std::size_t n, bool xsph, bool energy) {
        ax.assign(n, 0.0);
        ay.assign(n, 0.0);
        drho.assign(n, 0.0);
        de.assign(energy ? n : 0, 0.0);
        xu.assign(xsph ? n : 0, 0.0);
        xv.assign(xsph ? n : 0, 0.0);
    }
};

} // namespace sph
