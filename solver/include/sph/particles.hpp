#pragma once
// Particle state as a structure of arrays: one contiguous array per quantity, fluid particles
// first ([0, n_fluid)), boundary particles after them. Boundary particles never move.
#include "sph/parallel.hpp"
#include "sph/snapshot.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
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

/// renumber() of several arrays on one team, with one barrier for all of them. Each thread
/// renumbers its own range of entries [b, e) of every array: it first copies the values its
/// entries take from outside the range (a renumbering after a move takes few) into a buffer of
/// its own; after the barrier, when no thread reads outside its own range any more, it copies
/// each array's range into its range of a spare array and gathers the entries from there and
/// from that buffer. The same values whatever the team: each entry is copied.
class Renumbering {
public:
    explicit Renumbering(const std::vector<std::uint32_t>& from) : from_(from) {}
    /// Adds `a` to the arrays to renumber, unless it has fewer than m = from.size() entries (an
    /// empty array stays empty; arrays of the fluid particles only are left out of an ordering
    /// of all) or its entries [0, m) are 1-byte values all equal (which renumbering leaves as
    /// they are).
    template <class T> void add(std::vector<T>& a) {
        static_assert(std::is_same_v<T, double> ||
                      (sizeof(T) == 1 && std::is_trivially_copyable_v<T>));
        const std::size_t m = from_.size();
        if (a.size() < m || m == 0)
            return;
        if constexpr (sizeof(T) == 1) {
            // Flags the same for every particle (none lost, no gate among the fluid particles)
            // stay as they are.
            unsigned differ = 0;
            for (std::size_t k = 0; k < m; ++k)
                differ |= static_cast<unsigned>(a[k] != a[0]);
            if (!differ)
                return;
            arrays_.push_back({a.data(), 1, &pick<unsigned char>, &gather<unsigned char>});
        } else {
            arrays_.push_back({a.data(), sizeof(T), &pick<double>, &gather<double>});
        }
    }
    /// Renumbers the arrays added, with `spare` as scratch (its values lost, its size kept).
    void run(std::vector<double>& spare) {
        const std::size_t m = from_.size();
        if (arrays_.empty() || m == 0)
            return;
        const std::size_t size0 = spare.size();
        spare.resize(std::max(size0, m));
        const std::uint32_t* f = from_.data();
        double* const spare_data = spare.data();
        detail::syncedTeam(
            static_cast<std::ptrdiff_t>(m) >= kParallelMinParticles,
            [&](std::size_t t, std::size_t nt, const auto& sync) {
                const std::size_t begin = m * t / nt, end = m * (t + 1) / nt;
                std::vector<std::uint32_t> outside; // the entries whose values come from outside
                if (nt > 1)
                    for (std::size_t k = begin; k < end; ++k)
                        if (f[k] - begin >= end - begin)
                            outside.push_back(static_cast<std::uint32_t>(k));
                // Each array's values in a segment of whole doubles, so that a segment of doubles
                // after one of bytes stays aligned.
                const auto segment = [&](const Array& a) {
                    return (outside.size() * a.size + sizeof(double) - 1) / sizeof(double);
                };
                std::size_t doubles = 0;
                for (const Array& a : arrays_)
                    doubles += segment(a);
                std::vector<double> taken(doubles);
                std::size_t at = 0; // in doubles
                for (const Array& a : arrays_) {
                    a.pick(a.data, f, outside.data(), outside.size(), taken.data() + at);
                    at += segment(a);
                }
                sync();
                // This thread's range of the spare (8 bytes an entry, room for any array's).
                auto* const mine = reinterpret_cast<unsigned char*>(spare_data + begin);
                at = 0;
                for (const Array& a : arrays_) {
                    std::memcpy(mine, static_cast<const unsigned char*>(a.data) + begin * a.size,
                                (end - begin) * a.size);
                    a.gather(a.data, mine, taken.data() + at, f, begin, end);
                    at += segment(a);
                }
            });
        spare.resize(size0);
    }

private:
    /// out[i] = a[f[k[i]]] for i < count.
    template <class T>
    static void pick(const void* a, const std::uint32_t* f, const std::uint32_t* k,
                     std::size_t count, void* out) {
        const T* src = static_cast<const T*>(a);
        T* dst = static_cast<T*>(out);
        for (std::size_t i = 0; i < count; ++i)
            dst[i] = src[f[k[i]]];
    }
    /// a[k] = range[f[k] - begin] for k in [begin, end), or the next of `taken` for the
    /// entries whose f[k] lies outside the range.
    template <class T>
    static void gather(void* a, const void* range, const void* taken, const std::uint32_t* f,
                       std::size_t begin, std::size_t end) {
        T* __restrict dst = static_cast<T*>(a);
        const T* __restrict src = static_cast<const T*>(range);
        const T* __restrict other = static_cast<const T*>(taken);
        const std::size_t n = end - begin;
        for (std::size_t k = begin; k < end; ++k) {
            const std::size_t r = f[k] - begin;
            dst[k] = r < n ? src[r] : *other++;
        }
    }
    struct Array {
        void* data;
        std::size_t size;
        void (*pick)(const void*, const std::uint32_t*, const std::uint32_t*, std::size_t, void*);
        void (*gather)(void*, const void*, const void*, const std::uint32_t*, std::size_t,
                       std::size_t);
    };
    const std::vector<std::uint32_t>& from_;
    std::vector<Array> arrays_;
};

/// Adds every per-particle array of `p` to `r`.
inline void addParticleArrays(ParticleSet& p, Renumbering& r) {
    for (std::vector<double>* a : {&p.x, &p.y, &p.u, &p.v, &p.rho, &p.e})
        r.add(*a);
    r.add(p.lost);
    r.add(p.gate);
    r.add(p.kind);
}

/// renumber() of every per-particle array of `p` (`spare`: scratch, its values lost).
inline void renumberParticles(ParticleSet& p, const std::vector<std::uint32_t>& from,
                              std::vector<double>& spare) {
    Renumbering r(from);
    addParticleArrays(p, r);
    r.run(spare);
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
