#include "fluid_pairs.hpp"
#include "pair_simd.hpp"

#include "sph/parallel.hpp"
#include "sph/physics.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <thread>
#include <type_traits>
#include <vector>

namespace sph {
namespace {

/// A word per row of the pair loop that the row's first-phase task (an even row's) is done
/// (ownRows), made before the team.
class EvenRowsDone {
public:
    explicit EvenRowsDone(int rows) : flags_(static_cast<std::size_t>(std::max(rows, 0))) {}
    void mark(int r) { flags_[static_cast<std::size_t>(r)].store(1, std::memory_order_release); }
    /// Spins, then yields its core (a team larger than the cores, or a core another process
    /// holds: the thread waited for may need this one's).
    void waitFor(int r) const {
        const std::atomic<std::uint8_t>& f = flags_[static_cast<std::size_t>(r)];
        for (int spins = 0; f.load(std::memory_order_acquire) == 0; ++spins) {
            if (spins >= kSpins)
                std::this_thread::yield();
#if defined(__x86_64__) || defined(__i386__)
            else
                __builtin_ia32_pause();
#endif
        }
    }

private:
    static constexpr int kSpins = 1 << 14;
    std::vector<std::atomic<std::uint8_t>> flags_;
};

/// The rows of the fluid pair loops' two phases, even rows and odd ones (a row's pairs add to
/// its own sums and the next row's, so no two rows of a phase touch the same sums), as
/// f(phase, r), thread t of nt taking its own contiguous share of each phase's rows, about
/// equal in their cost (PairRowShares, prepared before the team; each row's time goes back to
/// it). Contiguous shares keep a thread on about the particles forRanges gives it in the
/// integrator's stages, so that it finds the positions it moved in its own core's cache and
/// leaves the rates there for the next stage: rows handed to the next free thread put each row's
/// particles on either core, and a cache line taken from the other core costs far more than one
/// from the own core's cache (docs/PERFORMANCE.md, "Work sharing"). An odd row's task needs the
/// tasks of the even rows on either side done (they made its rows' records and began their
/// sums) and no other. A thread sweeps its share as a wave: each even row, then the odd row
/// it completes (the one beyond it, whose other even row the sweep has just run), so that a
/// row's records and sums are still in the caches when its second task reads them (run as
/// two sweeps, all even rows and then all odd ones, a flow of a million particles read them
/// back from memory). Even-numbered threads sweep down and odd-numbered ones up, so that two
/// threads next to each other start at their common boundary. The odd rows that need another
/// thread's even row come last, each once that row is marked done (`done`): a thread waits for
/// rows at the edges of its share alone. Each sum still takes its terms in the same order (an
/// odd row's after its even neighbours'). A barrier after the last row. Which thread takes a
/// row, and in which order the tasks run, changes no result.
template <class F>
void ownRows(PairRowShares& shares, EvenRowsDone& done, std::size_t t, std::size_t nt, F&& f) {
    using Clock = std::chrono::steady_clock;
    Clock::time_point at = Clock::now();
    const auto run = [&](int phase, int r, bool edge = false) {
        f(phase, r, edge);
        const Clock::time_point end = Clock::now();
        shares.timed(r, std::chrono::duration<double>(end - at).count());
        at = end;
    };
    const int rows = shares.rows();
    const int b0 = shares.start(0, t, nt), e0 = shares.start(0, t + 1, nt);
    const int b1 = shares.start(1, t, nt), e1 = shares.start(1, t + 1, nt);
    // Even row e is this thread's, or no row at all; odd row o is in this thread's share.
    const auto own = [&](int e) { return e >= rows || (e >= b0 && e < e0); };
    const auto mine = [&](int o) { return o >= b1 && o < e1; };
    const auto even = [&](int e) {
        run(0, e);
        done.mark(e);
    };
    const int top = e0 - 2 + ((e0 - b0) & 1); // the share's last even row (b0 is even)
    if (t % 2 == 0) {
        // Down: odd row e + 1 once e and e + 2 are done.
        for (int e = top; e >= b0; e -= 2) {
            even(e);
            if (mine(e + 1) && own(e + 2))
                run(1, e + 1);
        }
    } else {
        // Up: odd row e - 1 once e - 2 and e are done, and the last row once the even row
        // below it is.
        for (int e = b0; e <= top; e += 2) {
            even(e);
            if (e >= 1 && mine(e - 1) && own(e - 2))
                run(1, e - 1);
        }
        if (top >= b0 && top + 2 >= rows && mine(top + 1))
            run(1, top + 1);
    }
    for (int r = b1; r < e1; r += 2) {
        if (own(r - 1) && own(r + 1))
            continue;
        for (const int e : {r - 1, r + 1})
            if (!own(e))
                done.waitFor(e);
        at = Clock::now(); // the row's time, not the wait's
        run(1, r, true);
    }
#pragma omp barrier
}

/// Particle i's rates from its sums (`ax`, `ay`, `div`, `diff`: PairSums'), with the factors
/// every pair shares (m, rho_i, the diffusion's coefficient) and gravity. + 0.0: the boundary
/// passes add at least +0.0 to every particle in the flow (which turns a -0 into +0); those
/// that skip a particle far from the walls leave it as if they had.
template <bool kDiffusion>
inline void writeFlowRates(double* __restrict out_ax, double* __restrict out_ay,
                           double* __restrict out_drho, std::size_t i, double m, double gravity,
                           double rhoi, double diffusion_coef, double ax, double ay, double div,
                           double diff) {
    out_ax[i] = m * ax + 0.0;
    out_ay[i] = (m * ay - gravity) + 0.0;
    double drho = rhoi * m * div;
    if constexpr (kDiffusion)
        drho += diffusion_coef * m * diff;
    out_drho[i] = drho + 0.0;
}

/// Where a pair loop adds its sums, one entry per fluid particle, before the factors every pair
/// shares: sum_j of the momentum summands (ax, ay), of the continuity summands (div), of the
/// density diffusion summands (diff), of the viscous heating (heat) and of XSPH (xu, xv); the
/// arrays of terms that are off are not touched.
struct PairSums {
    double* __restrict ax;
    double* __restrict ay;
    double* __restrict div;
    double* __restrict diff;
    double* __restrict heat;
    double* __restrict xu;
    double* __restrict xv;
};

/// The sum of four partial sums, (a0 + a1) + (a2 + a3).
inline double sum4(const double (&a)[4]) {
    return (a[0] + a[1]) + (a[2] + a[3]);
}

/// Fluid-fluid pair sums of the particles sorted[k_begin .. k_end) (one row of grid cells), in
/// the grid's order, each pair once: particle i walks its forward neighbours j (those after it
/// in the grid's order: its NeighbourList), adds the pair's terms of physics.hpp
/// (continuity eq. 1, momentum eq. 2/8 with artificial viscosity, density diffusion, energy
/// eq. 3, XSPH) to its own sums and j's terms from i to j's entries of `out`, then its own
/// sums to its entries. Momentum and XSPH are antisymmetric (j's term is minus i's, exactly),
/// the viscous heating symmetric; continuity and diffusion take j's side of the pair
/// (reversedPair). Pairs beyond the kernel's support are skipped. i's sums take their terms
/// as the loops in intrinsics do (four partial sums, list entry e in partial sum e mod 4, then
/// sum4), so the default terms give their bits on a CPU without AVX2 too. Template flags
/// compile switched-off terms away entirely.
template <class Kernel, bool kViscosity, bool kDiffusion, bool kEnergy, bool kXsph>
SPH_ISA_CLONES void fluidRow(std::uint32_t k_begin, std::uint32_t k_end,
                             const std::uint32_t* sorted, const ParticleSet& s,
                             const SolverConfig& cfg, const Kernel& kernel,
                             const NeighbourList& nbrs, const double* __restrict por2,
                             const double* __restrict irho, const PairSums& out) {
    const PhysicsParams& ph = cfg.physics;
    const double h = cfg.h();
    const double support2 = kernel.support() * kernel.support();
    const double hydro_grad = hydrostaticDensityGradient(ph);
    const double* __restrict x = s.x.data();
    const double* __restrict y = s.y.data();
    const double* __restrict u = s.u.data();
    const double* __restrict v = s.v.data();
    const double* __restrict rho = s.rho.data();
    for (std::uint32_t k = k_begin; k < k_end; ++k) {
        const std::size_t i = sorted[k];
        const double xi = x[i], yi = y[i], ui = u[i], vi = v[i];
        const double rhoi = rho[i];
        const double pi_over = por2[i], inv_rhoi = irho[i];
        // Four partial sums of each, the list's entries e, e + 4, ... in partial sum e mod 4.
        double ax[4] = {}, ay[4] = {}, div[4] = {}, diff[4] = {}, visc_heat[4] = {}, xs_u[4] = {},
               xs_v[4] = {};
        const std::uint32_t* list = nbrs.list(i);
        const std::size_t count = nbrs.count(i);
        for (std::size_t e = 0; e < count; ++e) {
            const std::size_t l = e & 3;
            const std::uint32_t j = list[e];
            const double dx = xi - x[j], dy = yi - y[j];
            const double r2 = dx * dx + dy * dy;
            if (!(r2 < support2))
                continue;
            const double r = std::sqrt(r2);
            const FluidPair pair{.dx = dx,
                                 .dy = dy,
                                 .r2 = r2,
                                 .F = kernelGradientFactor(kernel, r),
                                 .du = ui - u[j],
                                 .dv = vi - v[j],
                                 .rho_i = rhoi,
                                 .rho_j = rho[j],
                                 .inv_rho_j = irho[j]};
            const FluidPair back = reversedPair(pair, inv_rhoi);
            div[l] += continuityPair(pair);
            out.div[j] += continuityPair(back);
            double coef = pressurePair(pi_over, por2[j]);
            if constexpr (kViscosity) {
                const double pij = artificialViscosity(pair, h, ph.c0, ph.alpha, ph.beta);
                coef += pij;
                if constexpr (kEnergy) {
                    const double heat = energyPair(pair, pij);
                    visc_heat[l] += heat;
                    out.heat[j] += heat;
                }
            }
            const Eigen::Vector2d a = momentumPair(pair, coef);
            ax[l] += a.x();
            ay[l] += a.y();
            out.ax[j] -= a.x();
            out.ay[j] -= a.y();
            if constexpr (kXsph) {
                const Eigen::Vector2d c = xsphPair(pair, kernel.W(r));
                xs_u[l] += c.x();
                xs_v[l] += c.y();
                out.xu[j] -= c.x();
                out.xv[j] -= c.y();
            }
            if constexpr (kDiffusion) {
                diff[l] += densityDiffusionPair(pair, hydro_grad);
                out.diff[j] += densityDiffusionPair(back, hydro_grad);
            }
        }
        out.ax[i] += sum4(ax);
        out.ay[i] += sum4(ay);
        out.div[i] += sum4(div);
        if constexpr (kDiffusion)
            out.diff[i] += sum4(diff);
        if constexpr (kViscosity && kEnergy)
            out.heat[i] += sum4(visc_heat);
        if constexpr (kXsph) {
            out.xu[i] += sum4(xs_u);
            out.xv[i] += sum4(xs_v);
        }
    }
}

#ifdef SPH_X86_SIMD
// The default terms (energy and XSPH off) in AVX2 intrinsics, four pairs to a vector. Every pair
// term is fluidRow's on the same operands in the same order (products and sums as the pair terms
// of physics.hpp write them, no FMA, std::max(x, 0.0) as max(0, x) and the selects as masks), so
// each term is the same bits, and the sums take them in fluidRow's order (four partial sums for
// i): the same rates, bit for bit.

/// The kernel's gradientFactor for four distances; `lead` is gradientLead's, `inv_h` 1/h.
template <class Kernel>
__attribute__((target("avx2"))) inline __m256d gradientFactor4(__m256d r, __m256d inv_h,
                                                               __m256d lead) {
    const __m256d zero = _mm256_setzero_pd();
    __m256d f;
    if constexpr (std::is_same_v<Kernel, CubicSplineKernel>) {
        const __m256d q = _mm256_mul_pd(r, inv_h);
        const __m256d t = _mm256_max_pd(zero, _mm256_sub_pd(_mm256_set1_pd(Kernel::kSupport), q));
        const __m256d a = _mm256_max_pd(zero, _mm256_sub_pd(_mm256_set1_pd(Kernel::kKnot), q));
        const __m256d a2 = _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(3.0), a), a);
        const __m256d t2 = _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(3.0 * Kernel::kC), t), t);
        f = _mm256_div_pd(_mm256_mul_pd(lead, _mm256_sub_pd(a2, t2)), r);
    } else {
        const __m256d sq =
            _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(Kernel::kInvSupport), r), inv_h);
        const __m256d t = _mm256_max_pd(zero, _mm256_sub_pd(_mm256_set1_pd(1.0), sq));
        f = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(lead, t), t), t);
    }
    return _mm256_and_pd(_mm256_cmp_pd(r, zero, _CMP_GT_OQ), f); // r > 0 ? f : 0
}

/// A particle's values that its neighbours' pair terms read, in one cache line: two vector
/// loads instead of seven gathers.
struct alignas(64) PairRecord {
    double x, y, u, v, rho, inv_rho, p_over_rho2, unused;
};

/// A thread's records of the particles of its rows, in a ring: the record of the particle at
/// place q (its place in the grid's order) in slot q mod C, C a power of two that holds the
/// particles of any three consecutive rows of cells (the row before a task's two rows and those
/// two), and S slots after the ring (S: the most particles of two consecutive rows), where the
/// slots from the ring's start go again when a task's two rows cross the ring's end: a task's
/// records are consecutive slots from slot begin mod C on, read as the sums are,
/// rec[q - begin]. A thread's sweep of its rows (ownRows) makes a row's records in its first
/// task and reads them in its second before the ring comes round to them: they stay in the
/// caches (one array of the records of a million particles, 64 B a particle, would be written
/// back to memory and read from there again at every evaluation). A task whose rows another
/// thread's sweep made (the odd rows at the edges of a thread's share) makes their records
/// again in a scratch of its own.
class RecordRing {
public:
    /// A ring's size for a grid: C - 1 and S.
    struct Size {
        std::uint32_t mask, two;
    };
    static Size sizeFor(const NeighbourGrid& grid) {
        const int rows = grid.rows();
        std::uint32_t three = 1, two = 1;
        for (int r = 0; r < rows; ++r) {
            const std::uint32_t b = grid.rowBegin(r);
            three = std::max(three, grid.rowBegin(std::min(r + 3, rows)) - b);
            two = std::max(two, grid.rowBegin(std::min(r + 2, rows)) - b);
        }
        return {std::bit_ceil(three) - 1, two};
    }
    /// Sized `size` (allocating only when it grows).
    void prepare(Size size) {
        mask_ = size.mask;
        if (slots_.size() < mask_ + 1 + size.two)
            slots_.resize(mask_ + 1 + size.two);
    }
    /// Where the records of places begin .. begin + S - 1 are.
    PairRecord* at(std::uint32_t begin) { return slots_.data() + (begin & mask_); }
    /// The records of places [begin, end) have been written at at(begin): those past the ring's
    /// end copied into its start.
    void written(std::uint32_t begin, std::uint32_t end) {
        const std::size_t c = mask_ + 1, p1 = (begin & mask_) + (end - begin);
        if (p1 > c)
            std::copy(slots_.data() + c, slots_.data() + p1, slots_.data());
    }
    /// The records of places [begin, end), written by earlier tasks, to be read from at(begin):
    /// those past the ring's end copied there from its start.
    void toRead(std::uint32_t begin, std::uint32_t end) {
        const std::size_t c = mask_ + 1, p1 = (begin & mask_) + (end - begin);
        if (p1 > c)
            std::copy(slots_.data(), slots_.data() + (p1 - c), slots_.data() + c);
    }

private:
    std::vector<PairRecord> slots_;
    std::uint32_t mask_ = 0;
};

/// A particle's pair sums: momentum (ax, ay), continuity, diffusion.
struct alignas(32) RecordSums {
    double ax, ay, div, diff;
};

/// Where a row's loop finds a list entry j's record, rec[at(j) - base], and its sums,
/// acc[at(j) - base] (the records and sums of the two rows of cells a row's pairs read and add
/// to, from the first one's first particle on): at(j) is j's place in the grid's order,
/// rank[j], or j itself when the two rows' particles are stored in the grid's order
/// (kIdentity).
template <bool kIdentity> struct Places {
    const std::uint32_t* rank;
    std::uint32_t base;
    std::uint32_t at(std::uint32_t j) const {
        if constexpr (kIdentity)
            return j;
        else
            return rank[j];
    }
};

/// The 4 x 4 transpose: c_k[l] = r_l[k].
__attribute__((target("avx2"))) inline void transpose4(__m256d r0, __m256d r1, __m256d r2,
                                                       __m256d r3, __m256d& c0, __m256d& c1,
                                                       __m256d& c2, __m256d& c3) {
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
    c0 = _mm256_permute2f128_pd(t0, t2, 0x20);
    c1 = _mm256_permute2f128_pd(t1, t3, 0x20);
    c2 = _mm256_permute2f128_pd(t0, t2, 0x31);
    c3 = _mm256_permute2f128_pd(t1, t3, 0x31);
}

/// sums += add, component by component (four scalar additions).
__attribute__((target("avx2"))) inline void addTo(RecordSums& sums, __m256d add) {
    _mm256_store_pd(&sums.ax, _mm256_add_pd(_mm256_load_pd(&sums.ax), add));
}

/// The AVX2 loop's constants, four lanes each (fluidRowAvx2's names).
struct PairConstants4 {
    __m256d inv_h, lead, support2, half, minus2, vh, eps_h2, alpha_c, beta, hydro_grad;
};
template <class Kernel>
__attribute__((target("avx2"), always_inline)) inline PairConstants4
pairConstants4(const SolverConfig& cfg, const Kernel& kernel) {
    const PhysicsParams& ph = cfg.physics;
    const double h = cfg.h();
    return {_mm256_set1_pd(kernel.inv_h),
            _mm256_set1_pd(simd::gradientLead(kernel)),
            _mm256_set1_pd(kernel.support() * kernel.support()),
            _mm256_set1_pd(0.5),
            _mm256_set1_pd(-2.0),
            _mm256_set1_pd(h),
            _mm256_set1_pd(0.01 * h * h),
            _mm256_set1_pd(-ph.alpha * ph.c0),
            _mm256_set1_pd(ph.beta),
            _mm256_set1_pd(hydrostaticDensityGradient(ph))};
}

/// Particle i's values (four copies each) and its four partial sums of each quantity.
struct Centre4 {
    __m256d xi, yi, ui, vi, rho_i, p_i, inv_rho_i;
    __m256d ax, ay, div, diff;
};
__attribute__((target("avx2"), always_inline)) inline Centre4 centre4(const PairRecord& ri) {
    const __m256d zero = _mm256_setzero_pd();
    return {_mm256_set1_pd(ri.x),
            _mm256_set1_pd(ri.y),
            _mm256_set1_pd(ri.u),
            _mm256_set1_pd(ri.v),
            _mm256_set1_pd(ri.rho),
            _mm256_set1_pd(ri.p_over_rho2),
            _mm256_set1_pd(ri.inv_rho),
            zero,
            zero,
            zero,
            zero};
}

/// The pairs of i with the four neighbours j[0 .. 4) of its list, `lanes` (> 0; >= 4 when
/// kFull) of them in the list (the others its padding): their terms added to i's partial sums
/// (lane l's to partial sum l) and to the sums of the neighbours in the list, one after the
/// other; the padding's lanes add theirs to `sink` (without a branch on where the list ends)
/// and compute on j[0]'s record (the padding names particles anywhere, whose records another
/// thread's row may be writing; the terms of those lanes are zeros whatever they read).
template <class Kernel, bool kViscosity, bool kDiffusion, bool kFull, class P>
__attribute__((target("avx2"), always_inline)) inline void
pairStep4(const PairConstants4& c, Centre4& ci, const std::uint32_t* j, std::size_t lanes,
          const P& places, const PairRecord* rec, RecordSums* acc, RecordSums* sink) {
    const __m256d zero = _mm256_setzero_pd();
    const __m256d sign = _mm256_set1_pd(-0.0);
    const __m256i lane = _mm256_setr_epi64x(0, 1, 2, 3);
    const std::uint32_t q0 = places.at(j[0]);
    const std::uint32_t q1 = kFull || lanes > 1 ? places.at(j[1]) : q0;
    const std::uint32_t q2 = kFull || lanes > 2 ? places.at(j[2]) : q0;
    const std::uint32_t q3 = kFull || lanes > 3 ? places.at(j[3]) : q0;
    __m256d x_j, y_j, u_j, v_j, rho_j, inv_rho_j, p_j, unused;
    const std::uint32_t base = places.base;
    const PairRecord &rec0 = rec[q0 - base], &rec1 = rec[q1 - base], &rec2 = rec[q2 - base],
                     &rec3 = rec[q3 - base];
    transpose4(_mm256_load_pd(&rec0.x), _mm256_load_pd(&rec1.x), _mm256_load_pd(&rec2.x),
               _mm256_load_pd(&rec3.x), x_j, y_j, u_j, v_j);
    transpose4(_mm256_load_pd(&rec0.rho), _mm256_load_pd(&rec1.rho), _mm256_load_pd(&rec2.rho),
               _mm256_load_pd(&rec3.rho), rho_j, inv_rho_j, p_j, unused);
    const __m256d dx = _mm256_sub_pd(ci.xi, x_j);
    const __m256d dy = _mm256_sub_pd(ci.yi, y_j);
    const __m256d r2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
    const __m256d r = _mm256_sqrt_pd(r2);
    __m256d within = _mm256_cmp_pd(r2, c.support2, _CMP_LT_OQ);
    if constexpr (!kFull)
        within = _mm256_and_pd(_mm256_castsi256_pd(_mm256_cmpgt_epi64(
                                   _mm256_set1_epi64x(static_cast<long long>(lanes)), lane)),
                               within);
    const __m256d F = _mm256_and_pd(within, gradientFactor4<Kernel>(r, c.inv_h, c.lead));
    const __m256d du = _mm256_sub_pd(ci.ui, u_j);
    const __m256d dv = _mm256_sub_pd(ci.vi, v_j);
    const __m256d vr = _mm256_add_pd(_mm256_mul_pd(du, dx), _mm256_mul_pd(dv, dy));
    // continuityPair: (vr F) / rho_j for i, (vr F) / rho_i for j.
    const __m256d vrF = _mm256_mul_pd(vr, F);
    ci.div = _mm256_add_pd(ci.div, _mm256_mul_pd(vrF, inv_rho_j));
    const __m256d b_div = _mm256_mul_pd(vrF, ci.inv_rho_i);
    __m256d coef = _mm256_add_pd(ci.p_i, p_j);
    if constexpr (kViscosity) {
        const __m256d approach = _mm256_and_pd(_mm256_cmp_pd(vr, zero, _CMP_LT_OQ), vr);
        const __m256d rho_bar = _mm256_mul_pd(c.half, _mm256_add_pd(ci.rho_i, rho_j));
        const __m256d mu_over_rho = _mm256_div_pd(
            _mm256_mul_pd(c.vh, approach), _mm256_mul_pd(_mm256_add_pd(r2, c.eps_h2), rho_bar));
        const __m256d pij = _mm256_mul_pd(
            mu_over_rho,
            _mm256_add_pd(c.alpha_c, _mm256_mul_pd(c.beta, _mm256_mul_pd(mu_over_rho, rho_bar))));
        coef = _mm256_add_pd(coef, pij);
    }
    // momentumPair: -(coef F) r_ij for i; for j, (coef F) r_ij (r_ji = -r_ij). Adding -t is
    // subtracting t.
    const __m256d cF = _mm256_mul_pd(coef, F);
    const __m256d b_ax = _mm256_mul_pd(cF, dx), b_ay = _mm256_mul_pd(cF, dy);
    ci.ax = _mm256_sub_pd(ci.ax, b_ax);
    ci.ay = _mm256_sub_pd(ci.ay, b_ay);
    __m256d b_diff = zero;
    if constexpr (kDiffusion) {
        // densityDiffusionPair: (-2 D_ij F) / rho_j for i, D_ij = rho_j - rho_i - G dy; for j,
        // D_ji = -D_ij exactly, so (-2 D_ji F) / rho_i = -((-2 D_ij F) / rho_i).
        const __m256d drho_dynamic =
            _mm256_sub_pd(_mm256_sub_pd(rho_j, ci.rho_i), _mm256_mul_pd(c.hydro_grad, dy));
        const __m256d d2F = _mm256_mul_pd(_mm256_mul_pd(c.minus2, drho_dynamic), F);
        ci.diff = _mm256_add_pd(ci.diff, _mm256_mul_pd(d2F, inv_rho_j));
        b_diff = _mm256_xor_pd(_mm256_mul_pd(d2F, ci.inv_rho_i), sign);
    }
    // j's terms from i, neighbour by neighbour.
    __m256d s0, s1, s2, s3;
    transpose4(b_ax, b_ay, b_div, b_diff, s0, s1, s2, s3);
    addTo(acc[q0 - base], s0);
    addTo(kFull || lanes > 1 ? acc[q1 - base] : *sink, s1);
    addTo(kFull || lanes > 2 ? acc[q2 - base] : *sink, s2);
    addTo(kFull || lanes > 3 ? acc[q3 - base] : *sink, s3);
}

/// i's sums added to its record's: each the sum of its four partial sums a, (a0 + a1) +
/// (a2 + a3), formed for the four at once (two horizontal additions give the pairs' sums).
__attribute__((target("avx2"), always_inline)) inline void addCentre(RecordSums& sums,
                                                                     const Centre4& ci) {
    const __m256d p = _mm256_hadd_pd(ci.ax, ci.ay);    // ax0+ax1, ay0+ay1, ax2+ax3, ay2+ay3
    const __m256d q = _mm256_hadd_pd(ci.div, ci.diff); // the same for div and diff
    addTo(sums,
          _mm256_add_pd(_mm256_permute2f128_pd(p, q, 0x20), _mm256_permute2f128_pd(p, q, 0x31)));
}

/// fluidRow for the default terms on the records of the particles of ranks [k_begin, k_end)
/// (one row of grid cells), four forward neighbours to a vector (pairStep4): i's sums are four
/// partial sums (summed by addCentre at the end of its list), j's terms from i are added to j's
/// sums one neighbour at a time (a vector of its four sums). A lane past the end of the list (the
/// list's padding) or beyond the kernel's support gets F = 0, so each of its terms is a zero
/// (+0 or -0: every term is a product with F, of finite values; the density guard keeps 1/rho
/// and P/rho^2 finite); a sum that starts at +0 can never be -0 (in round-to-nearest, x + y is
/// -0 only when both are), so adding a zero leaves it as it was. The padding's lanes add
/// nothing to their particles. `places` maps the lists' particle indices to records and sums.
template <class Kernel, bool kViscosity, bool kDiffusion, bool kIdentity>
__attribute__((target("avx2"))) void
fluidRowAvx2(std::uint32_t k_begin, std::uint32_t k_end, const std::uint32_t* sorted,
             const Places<kIdentity>& places, const PairRecord* rec, const SolverConfig& cfg,
             const Kernel& kernel, const NeighbourList& nbrs, RecordSums* acc) {
    const PairConstants4 c = pairConstants4(cfg, kernel);
    RecordSums sink{}; // where the padding's lanes add their terms
    for (std::uint32_t k = k_begin; k < k_end; ++k) {
        const std::size_t i = kIdentity ? k : sorted[k];
        Centre4 ci = centre4(rec[k - places.base]);
        const std::uint32_t* list = nbrs.list(i);
        const std::size_t count = nbrs.count(i);
        std::size_t e = 0;
        for (; e + 4 <= count; e += 4)
            pairStep4<Kernel, kViscosity, kDiffusion, true>(c, ci, list + e, count - e, places, rec,
                                                            acc, &sink);
        if (e < count) // on into the padding
            pairStep4<Kernel, kViscosity, kDiffusion, false>(c, ci, list + e, count - e, places,
                                                             rec, acc, &sink);
        addCentre(acc[k - places.base], ci);
    }
}

// The same loop in AVX-512, eight pairs to a vector: each lane's terms are pairStep4's (the
// same operations on the same operands: the selects as masks, max(0, x) as max(0, x)) and i's
// sums the same four partial sums, to which an eight-pair step adds its low half (neighbours
// e .. e + 3) and then its high half (e + 4 .. e + 7), as two four-pair steps would: the same
// bits as fluidRowAvx2.
SPH_AVX512_BEGIN

/// PairConstants4's, eight lanes each.
struct PairConstants8 {
    __m512d inv_h, lead, support2, half, minus2, vh, eps_h2, alpha_c, beta, hydro_grad;
};
__attribute__((target(SPH_AVX512), always_inline)) inline PairConstants8
pairConstants8(const PairConstants4& c) {
    return {_mm512_broadcast_f64x4(c.inv_h),    _mm512_broadcast_f64x4(c.lead),
            _mm512_broadcast_f64x4(c.support2), _mm512_broadcast_f64x4(c.half),
            _mm512_broadcast_f64x4(c.minus2),   _mm512_broadcast_f64x4(c.vh),
            _mm512_broadcast_f64x4(c.eps_h2),   _mm512_broadcast_f64x4(c.alpha_c),
            _mm512_broadcast_f64x4(c.beta),     _mm512_broadcast_f64x4(c.hydro_grad)};
}

/// sums += the low or high four values of `add`.
__attribute__((target(SPH_AVX512), always_inline)) inline void addLow(RecordSums& sums,
                                                                      __m512d add) {
    addTo(sums, _mm512_castpd512_pd256(add));
}
__attribute__((target(SPH_AVX512), always_inline)) inline void addHigh(RecordSums& sums,
                                                                       __m512d add) {
    addTo(sums, _mm512_extractf64x4_pd(add, 1));
}

/// Particle i's values, eight copies each (Centre4's are their low halves).
struct Centre8 {
    __m512d xi, yi, ui, vi, rho_i, p_i, inv_rho_i;
};
__attribute__((target(SPH_AVX512), always_inline)) inline Centre8 centre8(const PairRecord& ri) {
    return {_mm512_set1_pd(ri.x),      _mm512_set1_pd(ri.y),   _mm512_set1_pd(ri.u),
            _mm512_set1_pd(ri.v),      _mm512_set1_pd(ri.rho), _mm512_set1_pd(ri.p_over_rho2),
            _mm512_set1_pd(ri.inv_rho)};
}
/// centre4() of the same particle from its eight copies: their low halves (one copy of each
/// value in registers), the sums zero.
__attribute__((target(SPH_AVX512), always_inline)) inline Centre4 centre4(const Centre8& i8) {
    const __m256d zero = _mm256_setzero_pd();
    return {_mm512_castpd512_pd256(i8.xi),
            _mm512_castpd512_pd256(i8.yi),
            _mm512_castpd512_pd256(i8.ui),
            _mm512_castpd512_pd256(i8.vi),
            _mm512_castpd512_pd256(i8.rho_i),
            _mm512_castpd512_pd256(i8.p_i),
            _mm512_castpd512_pd256(i8.inv_rho_i),
            zero,
            zero,
            zero,
            zero};
}

/// pairStep4 for the eight neighbours j[0 .. 8), `lanes` (> 4; >= 8 when kFull) of them in the
/// list, i's values from `i8`; i's partial sums take the low half's terms, then the high
/// half's.
template <class Kernel, bool kViscosity, bool kDiffusion, bool kFull, class P>
__attribute__((target(SPH_AVX512), always_inline)) inline void
pairStep8(const PairConstants8& c, const Centre8& i8, Centre4& ci, const std::uint32_t* j,
          std::size_t lanes, const P& places, const PairRecord* rec, RecordSums* acc,
          RecordSums* sink) {
    const __m512d zero = _mm512_setzero_pd();
    std::uint32_t q[8];
    __m512d r[8];
    for (int l = 0; l < 8; ++l) {
        q[l] = kFull || l < 5 || static_cast<std::size_t>(l) < lanes ? places.at(j[l]) : q[0];
        r[l] = _mm512_load_pd(&rec[q[l] - places.base].x);
    }
    __m512d x_j, y_j, u_j, v_j, rho_j, inv_rho_j, p_j;
    simd::transpose8(r, x_j, y_j, u_j, v_j, rho_j, inv_rho_j, p_j);
    const __mmask8 in_list = kFull ? 0xff : static_cast<__mmask8>((1u << lanes) - 1);
    const __m512d xi = i8.xi, yi = i8.yi, ui = i8.ui, vi = i8.vi;
    const __m512d rho_i = i8.rho_i, p_i = i8.p_i, inv_rho_i = i8.inv_rho_i;
    const __m512d dx = _mm512_sub_pd(xi, x_j);
    const __m512d dy = _mm512_sub_pd(yi, y_j);
    const __m512d r2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
    const __m512d rr = _mm512_sqrt_pd(r2);
    const __m512d F = _mm512_maskz_mov_pd(in_list & _mm512_cmp_pd_mask(r2, c.support2, _CMP_LT_OQ),
                                          simd::gradientFactor8<Kernel>(rr, c.inv_h, c.lead));
    const __m512d du = _mm512_sub_pd(ui, u_j);
    const __m512d dv = _mm512_sub_pd(vi, v_j);
    const __m512d vr = _mm512_add_pd(_mm512_mul_pd(du, dx), _mm512_mul_pd(dv, dy));
    const __m512d vrF = _mm512_mul_pd(vr, F);
    const __m512d a_div = _mm512_mul_pd(vrF, inv_rho_j);
    const __m512d b_div = _mm512_mul_pd(vrF, inv_rho_i);
    __m512d coef = _mm512_add_pd(p_i, p_j);
    if constexpr (kViscosity) {
        const __m512d approach = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(vr, zero, _CMP_LT_OQ), vr);
        const __m512d rho_bar = _mm512_mul_pd(c.half, _mm512_add_pd(rho_i, rho_j));
        const __m512d mu_over_rho = _mm512_div_pd(
            _mm512_mul_pd(c.vh, approach), _mm512_mul_pd(_mm512_add_pd(r2, c.eps_h2), rho_bar));
        const __m512d pij = _mm512_mul_pd(
            mu_over_rho,
            _mm512_add_pd(c.alpha_c, _mm512_mul_pd(c.beta, _mm512_mul_pd(mu_over_rho, rho_bar))));
        coef = _mm512_add_pd(coef, pij);
    }
    const __m512d cF = _mm512_mul_pd(coef, F);
    const __m512d b_ax = _mm512_mul_pd(cF, dx), b_ay = _mm512_mul_pd(cF, dy);
    __m512d a_diff = zero, b_diff = zero;
    if constexpr (kDiffusion) {
        const __m512d drho_dynamic =
            _mm512_sub_pd(_mm512_sub_pd(rho_j, rho_i), _mm512_mul_pd(c.hydro_grad, dy));
        const __m512d d2F = _mm512_mul_pd(_mm512_mul_pd(c.minus2, drho_dynamic), F);
        a_diff = _mm512_mul_pd(d2F, inv_rho_j);
        b_diff = _mm512_xor_pd(_mm512_mul_pd(d2F, inv_rho_i), _mm512_set1_pd(-0.0));
    }
    // i's partial sums: the low half, then the high half.
    ci.ax = _mm256_sub_pd(_mm256_sub_pd(ci.ax, _mm512_castpd512_pd256(b_ax)),
                          _mm512_extractf64x4_pd(b_ax, 1));
    ci.ay = _mm256_sub_pd(_mm256_sub_pd(ci.ay, _mm512_castpd512_pd256(b_ay)),
                          _mm512_extractf64x4_pd(b_ay, 1));
    ci.div = _mm256_add_pd(_mm256_add_pd(ci.div, _mm512_castpd512_pd256(a_div)),
                           _mm512_extractf64x4_pd(a_div, 1));
    if constexpr (kDiffusion)
        ci.diff = _mm256_add_pd(_mm256_add_pd(ci.diff, _mm512_castpd512_pd256(a_diff)),
                                _mm512_extractf64x4_pd(a_diff, 1));
    // j's terms from i, neighbour by neighbour: w_l holds neighbour l's four sums in its low
    // half and neighbour l + 2's in its high half (l = 0, 1, 4, 5).
    const __m512d s0 = _mm512_unpacklo_pd(b_ax, b_ay), s1 = _mm512_unpackhi_pd(b_ax, b_ay);
    const __m512d s2 = _mm512_unpacklo_pd(b_div, b_diff), s3 = _mm512_unpackhi_pd(b_div, b_diff);
    const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11);
    const __m512i hi = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
    const __m512d w0 = _mm512_permutex2var_pd(s0, lo, s2), w1 = _mm512_permutex2var_pd(s1, lo, s3);
    const __m512d w4 = _mm512_permutex2var_pd(s0, hi, s2), w5 = _mm512_permutex2var_pd(s1, hi, s3);
    const std::uint32_t base = places.base;
    addLow(acc[q[0] - base], w0);
    addLow(acc[q[1] - base], w1);
    addHigh(acc[q[2] - base], w0);
    addHigh(acc[q[3] - base], w1);
    addLow(acc[q[4] - base], w4);
    addLow(kFull || lanes > 5 ? acc[q[5] - base] : *sink, w5);
    addHigh(kFull || lanes > 6 ? acc[q[6] - base] : *sink, w4);
    addHigh(kFull || lanes > 7 ? acc[q[7] - base] : *sink, w5);
}

/// fluidRowAvx2 eight neighbours to a step: a list's last one to four neighbours take a
/// four-pair step (pairStep4, as fluidRowAvx2's), the others eight-pair steps (pairStep8, the
/// last reading no further into the padding than fluidRowAvx2 does).
template <class Kernel, bool kViscosity, bool kDiffusion, bool kIdentity>
__attribute__((target(SPH_AVX512))) void
fluidRowAvx512(std::uint32_t k_begin, std::uint32_t k_end, const std::uint32_t* sorted,
               const Places<kIdentity>& places, const PairRecord* rec, const SolverConfig& cfg,
               const Kernel& kernel, const NeighbourList& nbrs, RecordSums* acc) {
    const PairConstants4 c4 = pairConstants4(cfg, kernel);
    const PairConstants8 c8 = pairConstants8(c4);
    RecordSums sink{}; // where the padding's lanes add their terms
    for (std::uint32_t k = k_begin; k < k_end; ++k) {
        const std::size_t i = kIdentity ? k : sorted[k];
        // i's values broadcast once to eight lanes, whose low halves the four-pair step at the
        // list's end takes.
        const Centre8 i8 = centre8(rec[k - places.base]);
        Centre4 ci = centre4(i8);
        const std::uint32_t* list = nbrs.list(i);
        const std::size_t count = nbrs.count(i);
        std::size_t e = 0;
        for (; e + 8 <= count; e += 8)
            pairStep8<Kernel, kViscosity, kDiffusion, true>(c8, i8, ci, list + e, count - e, places,
                                                            rec, acc, &sink);
        if (e + 4 < count)
            pairStep8<Kernel, kViscosity, kDiffusion, false>(c8, i8, ci, list + e, count - e,
                                                             places, rec, acc, &sink);
        else if (e < count)
            pairStep4<Kernel, kViscosity, kDiffusion, false>(c4, ci, list + e, count - e, places,
                                                             rec, acc, &sink);
        addCentre(acc[k - places.base], ci);
    }
}

SPH_AVX512_END

const bool kHaveAvx2 = simd::cpuHasAvx2();
const bool kHaveAvx512 = simd::cpuHasAvx512();
#endif

/// Whether this build and CPU can run `loop`.
bool canRun(PairLoop loop) {
#ifdef SPH_X86_SIMD
    return loop == PairLoop::Portable || (loop == PairLoop::Avx2 && kHaveAvx2) ||
           (loop == PairLoop::Avx512 && kHaveAvx512);
#else
    return loop == PairLoop::Portable;
#endif
}

/// The widest loop this build and CPU can run.
PairLoop widestPairLoop() {
    for (const PairLoop loop : {PairLoop::Avx512, PairLoop::Avx2})
        if (canRun(loop))
            return loop;
    return PairLoop::Portable;
}

/// The loop the default terms run (widestPairLoop unless choosePairLoop has set another).
PairLoop g_pair_loop = widestPairLoop();

/// The pair sums of every fluid particle, each pair evaluated once, into `out`, then the rates.
/// The grid's rows of cells are `reach` tall, so a particle's forward neighbours lie in its own
/// row or the next: the rows are walked in two phases, the even rows in parallel and then the
/// odd ones, one thread per row walking it in the grid's order. Two rows of a phase never add
/// to the same particle, and each particle's sum takes its terms in an order fixed by the
/// positions alone (its own row's earlier particles, its own forward sum and the row below's,
/// the phases in order): the same bits whatever the thread count. The sums go into out's own
/// arrays (div into drho, the heating into de) and the diffusion's into `diff`; the rates
/// replace them in a last element-wise pass, zero for a lost particle (in no list and no row).
template <class Kernel, bool kViscosity, bool kDiffusion, bool kEnergy, bool kXsph>
void fluidInteractions(const ParticleSet& s, const SolverConfig& cfg, const Kernel& kernel,
                       const NeighbourList& nbrs, const std::vector<double>& p_over_rho2,
                       const std::vector<double>& inv_rho, std::vector<double>& diff,
                       PairRowShares& shares, Rates& out) {
    const PhysicsParams& ph = cfg.physics;
    const double m = cfg.mass();
    const double diffusion_coef = ph.delta * cfg.h() * ph.c0;
    const auto n = static_cast<std::ptrdiff_t>(s.n_fluid);
    if constexpr (kDiffusion)
        diff.resize(s.n_fluid);
    const PairSums sums{out.ax.data(),
                        out.ay.data(),
                        out.drho.data(),
                        kDiffusion ? diff.data() : nullptr,
                        kEnergy ? out.de.data() : nullptr,
                        kXsph ? out.xu.data() : nullptr,
                        kXsph ? out.xv.data() : nullptr};
    const NeighbourGrid& grid = nbrs.grid();
    const std::uint32_t* sorted = grid.sorted().data();
    const double* por2 = p_over_rho2.data();
    const double* irho = inv_rho.data();
    const auto row = [&](int r) {
        fluidRow<Kernel, kViscosity, kDiffusion, kEnergy, kXsph>(
            grid.rowBegin(r), grid.rowBegin(r + 1), sorted, s, cfg, kernel, nbrs, por2, irho, sums);
    };
    // One team (its threads' waits counted by detail::team), the element-wise loops shared by
    // `omp for` and the rows by ownRows.
    EvenRowsDone done(shares.rows());
    detail::team(true, [&](std::size_t t, std::size_t nt) {
#pragma omp for schedule(static)
        for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
            const auto i = static_cast<std::size_t>(ii);
            sums.ax[i] = sums.ay[i] = sums.div[i] = 0.0;
            if constexpr (kDiffusion)
                sums.diff[i] = 0.0;
            if constexpr (kEnergy)
                sums.heat[i] = 0.0;
            if constexpr (kXsph)
                sums.xu[i] = sums.xv[i] = 0.0;
        }
        ownRows(shares, done, t, nt, [&](int, int r, bool) { row(r); });
#pragma omp for schedule(static)
        for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
            const auto i = static_cast<std::size_t>(ii);
            if (s.lost[i]) { // zero rates: a particle that has left the flow stays where it is
                out.ax[i] = out.ay[i] = out.drho[i] = 0.0;
                if constexpr (kEnergy)
                    out.de[i] = 0.0;
                if constexpr (kXsph)
                    out.xu[i] = out.xv[i] = 0.0;
                continue;
            }
            const double rhoi = s.rho[i], div = sums.div[i];
            writeFlowRates<kDiffusion>(out.ax.data(), out.ay.data(), out.drho.data(), i, m,
                                       ph.gravity, rhoi, diffusion_coef, sums.ax[i], sums.ay[i],
                                       div, kDiffusion ? sums.diff[i] : 0.0);
            // Energy: pressure work (P_i/rho_i^2) times the continuity rate, plus viscous
            // heating.
            if constexpr (kEnergy)
                out.de[i] = m * (por2[i] * rhoi * div + sums.heat[i]);
            if constexpr (kXsph) {
                out.xu[i] = ph.xsph * m * sums.xu[i];
                out.xv[i] = ph.xsph * m * sums.xv[i];
            }
        }
    });
}

#ifdef SPH_X86_SIMD
/// Whether places [begin, end) of the grid's order hold the particles of the same indices
/// (sorted[k] = k: the particles stored in the grid's order).
__attribute__((target("avx2"))) bool storedInGridOrder(const std::uint32_t* sorted,
                                                       std::uint32_t begin, std::uint32_t end) {
    __m256i differ = _mm256_setzero_si256();
    __m256i place = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(begin)),
                                     _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    std::uint32_t k = begin;
    for (; k + 8 <= end; k += 8) {
        const __m256i got = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(sorted + k));
        differ = _mm256_or_si256(differ, _mm256_xor_si256(got, place));
        place = _mm256_add_epi32(place, _mm256_set1_epi32(8));
    }
    bool same = _mm256_testz_si256(differ, differ) != 0;
    for (; k < end; ++k)
        same = same && sorted[k] == k;
    return same;
}

/// The row loops' per-particle passes over places [begin, end) of the grid's order (particle
/// sorted[k] at place k, or k itself when kIdentity: then four places to a vector, the same
/// operations element by element), with the scratch of sums `sums` from place `begin` on.
template <bool kIdentity> struct RowPasses {
    const std::uint32_t* sorted;
    std::uint32_t begin, end;
    std::size_t particle(std::uint32_t k) const { return kIdentity ? k : sorted[k]; }

    /// The records: position, velocity, density, 1/rho and P/rho^2 (from the pressure).
    __attribute__((target("avx2"))) void records(const ParticleSet& s, const double* pressure,
                                                 PairRecord* rec) const {
        const double* x = s.x.data();
        const double* y = s.y.data();
        const double* u = s.u.data();
        const double* v = s.v.data();
        const double* rho = s.rho.data();
        std::uint32_t k = begin;
        if constexpr (kIdentity) {
            const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
            for (; k + 4 <= end; k += 4) {
                const __m256d r = _mm256_loadu_pd(rho + k);
                __m256d c[8];
                transpose4(_mm256_loadu_pd(x + k), _mm256_loadu_pd(y + k), _mm256_loadu_pd(u + k),
                           _mm256_loadu_pd(v + k), c[0], c[1], c[2], c[3]);
                transpose4(r, _mm256_div_pd(one, r),
                           _mm256_div_pd(_mm256_loadu_pd(pressure + k), _mm256_mul_pd(r, r)), zero,
                           c[4], c[5], c[6], c[7]);
                for (int l = 0; l < 4; ++l) {
                    _mm256_store_pd(&rec[k + l - begin].x, c[l]);
                    _mm256_store_pd(&rec[k + l - begin].rho, c[4 + l]);
                }
            }
        }
        for (; k < end; ++k) {
            const std::size_t i = particle(k);
            rec[k - begin] = {x[i],
                              y[i],
                              u[i],
                              v[i],
                              rho[i],
                              1.0 / rho[i],
                              pressureOverDensity2(pressure[i], rho[i]),
                              0.0};
        }
    }

    /// The sums into the rates' ax, ay, drho and `diff` (by place), kept there between the
    /// phases.
    __attribute__((target("avx2"))) void keep(const RecordSums* sums, double* __restrict ax,
                                              double* __restrict ay, double* __restrict drho,
                                              double* __restrict diff) const {
        std::uint32_t k = begin;
        if constexpr (kIdentity) {
            for (; k + 4 <= end; k += 4) {
                const RecordSums* a = sums + (k - begin);
                __m256d c0, c1, c2, c3;
                transpose4(_mm256_load_pd(&a[0].ax), _mm256_load_pd(&a[1].ax),
                           _mm256_load_pd(&a[2].ax), _mm256_load_pd(&a[3].ax), c0, c1, c2, c3);
                _mm256_storeu_pd(ax + k, c0);
                _mm256_storeu_pd(ay + k, c1);
                _mm256_storeu_pd(drho + k, c2);
                _mm256_storeu_pd(diff + k, c3);
            }
        }
        for (; k < end; ++k) {
            const std::size_t i = particle(k);
            const RecordSums& a = sums[k - begin];
            ax[i] = a.ax;
            ay[i] = a.ay;
            drho[i] = a.div;
            diff[k] = a.diff;
        }
    }

    /// keep()'s values back into the sums.
    __attribute__((target("avx2"))) void takeBack(RecordSums* sums, const double* ax,
                                                  const double* ay, const double* drho,
                                                  const double* diff) const {
        std::uint32_t k = begin;
        if constexpr (kIdentity) {
            for (; k + 4 <= end; k += 4) {
                RecordSums* a = sums + (k - begin);
                __m256d c0, c1, c2, c3;
                transpose4(_mm256_loadu_pd(ax + k), _mm256_loadu_pd(ay + k),
                           _mm256_loadu_pd(drho + k), _mm256_loadu_pd(diff + k), c0, c1, c2, c3);
                _mm256_store_pd(&a[0].ax, c0);
                _mm256_store_pd(&a[1].ax, c1);
                _mm256_store_pd(&a[2].ax, c2);
                _mm256_store_pd(&a[3].ax, c3);
            }
        }
        for (; k < end; ++k) {
            const std::size_t i = particle(k);
            sums[k - begin] = {ax[i], ay[i], drho[i], diff[k]};
        }
    }

    /// The rates from the final sums: writeFlowRates' operations.
    template <bool kDiffusion>
    __attribute__((target("avx2"))) void rates(const RecordSums* sums, const PairRecord* rec,
                                               double m, double gravity, double diffusion_coef,
                                               double* __restrict ax, double* __restrict ay,
                                               double* __restrict drho) const {
        std::uint32_t k = begin;
        if constexpr (kIdentity) {
            const __m256d m4 = _mm256_set1_pd(m), g4 = _mm256_set1_pd(gravity);
            const __m256d dm4 = _mm256_set1_pd(diffusion_coef * m), zero = _mm256_setzero_pd();
            for (; k + 4 <= end; k += 4) {
                const RecordSums* a = sums + (k - begin);
                __m256d sx, sy, sdiv, sdiff;
                transpose4(_mm256_load_pd(&a[0].ax), _mm256_load_pd(&a[1].ax),
                           _mm256_load_pd(&a[2].ax), _mm256_load_pd(&a[3].ax), sx, sy, sdiv, sdiff);
                const __m256d rho = _mm256_setr_pd(rec[k - begin].rho, rec[k + 1 - begin].rho,
                                                   rec[k + 2 - begin].rho, rec[k + 3 - begin].rho);
                _mm256_storeu_pd(ax + k, _mm256_add_pd(_mm256_mul_pd(m4, sx), zero));
                _mm256_storeu_pd(ay + k,
                                 _mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(m4, sy), g4), zero));
                __m256d d = _mm256_mul_pd(_mm256_mul_pd(rho, m4), sdiv);
                if constexpr (kDiffusion)
                    d = _mm256_add_pd(d, _mm256_mul_pd(dm4, sdiff));
                _mm256_storeu_pd(drho + k, _mm256_add_pd(d, zero));
            }
        }
        for (; k < end; ++k) {
            const RecordSums& a = sums[k - begin];
            writeFlowRates<kDiffusion>(ax, ay, drho, particle(k), m, gravity, rec[k - begin].rho,
                                       diffusion_coef, a.ax, a.ay, a.div, a.diff);
        }
    }
};

/// From how many particles in the grid the pair loop's records live in rings (RecordRing), 4 MB
/// of records: below, one array of them stays in the caches and serves the edge tasks as it is
/// (the dam break at dx = 0.005, 12 k particles, is 3 % faster on two threads that way; 45 k the
/// same either way); above, the rings are faster (170 k 3-5 %, 1 M 6 %; docs/PERFORMANCE.md).
inline constexpr std::size_t kRingMinParticles = 65536;
/// kRingMinParticles unless chooseRecordRings has set another.
std::size_t g_ring_min_particles = kRingMinParticles;

/// The default terms' pair sums of every fluid particle on a CPU with AVX2 (fluidInteractions
/// for the others), in fluidInteractions' two phases of rows (fluidRowAvx512 when `kAvx512`,
/// else fluidRowAvx2), each particle's sum taking its terms in the same order. A row's pairs
/// read the records of its own particles and the next row's and add to their sums only, so a
/// row's task works on those two rows alone: in the first phase (even rows) it makes their
/// records (in `whole`, or from kRingMinParticles particles on in its thread's RecordRing),
/// sums from zero into a scratch of the two rows (the thread's own) and keeps the sums in the
/// rates' ax, ay and drho and in `kept_diff`; in the second (odd rows) it takes them back, adds
/// its row's pairs and writes the two rows' rates, their sums then final (row 0, which no odd
/// row adds to, gets its rates in the first phase). Lost particles (in no row) get zero rates.
/// `whole`, `kept_diff`: scratch.
template <class Kernel, bool kViscosity, bool kDiffusion, bool kAvx512>
void fluidInteractionsRecords(const ParticleSet& s, const SolverConfig& cfg, const Kernel& kernel,
                              const NeighbourList& nbrs, const std::vector<double>& pressure,
                              std::vector<PairRecord>& whole, std::vector<double>& kept_diff,
                              PairRowShares& shares, Rates& out) {
    const PhysicsParams& ph = cfg.physics;
    const double m = cfg.mass();
    const double diffusion_coef = ph.delta * cfg.h() * ph.c0;
    const NeighbourGrid& grid = nbrs.grid();
    const std::uint32_t* sorted = grid.sorted().data();
    const std::uint32_t* rank = nbrs.ranks().data();
    const auto m_grid = static_cast<std::ptrdiff_t>(grid.sorted().size());
    const auto n = static_cast<std::ptrdiff_t>(s.n_fluid);
    kept_diff.resize(grid.sorted().size());
    double* const diff = kept_diff.data();
    const int rows = grid.rows();
    thread_local std::vector<RecordSums> scratch;
    // The records of a small flow in one array of the team's, by place (each evaluation writes
    // them where the last one did, in the caches of the core that reads them); of a large one
    // in each thread's ring, and its edge tasks' rows' in a scratch.
    const bool in_rings = grid.sorted().size() >= g_ring_min_particles;
    if (!in_rings)
        whole.resize(grid.sorted().size());
    const RecordRing::Size ring_size = in_rings ? RecordRing::sizeFor(grid) : RecordRing::Size{};
    thread_local RecordRing ring;
    thread_local std::vector<PairRecord> edge_records;
    // Row r's task in `phase` on places [begin, end) (rows r and r + 1; r's end at `mid`),
    // kIdentity when those places hold the particles of the same indices; `edge`: an odd row's
    // task whose rows' records another thread's sweep may have made.
    const auto task = [&]<bool kIdentity>(int phase, int r, bool edge, std::uint32_t begin,
                                          std::uint32_t mid, std::uint32_t end) {
        if (scratch.size() < end - begin)
            scratch.resize(end - begin);
        RecordSums* sums = scratch.data();
        const bool own_edge = edge && in_rings;
        if (own_edge && edge_records.size() < end - begin)
            edge_records.resize(end - begin);
        PairRecord* const records = !in_rings  ? whole.data() + begin
                                    : own_edge ? edge_records.data()
                                               : ring.at(begin);
        const RowPasses<kIdentity> all{sorted, begin, end};
        if (phase == 0 || own_edge)
            all.records(s, pressure.data(), records);
        if (in_rings && phase == 0)
            ring.written(begin, end);
        else if (in_rings && !edge)
            ring.toRead(begin, end);
        if (phase == 0)
            std::fill(sums, sums + (end - begin), RecordSums{});
        else
            all.takeBack(sums, out.ax.data(), out.ay.data(), out.drho.data(), diff);
        const Places<kIdentity> places{rank, begin};
        if constexpr (kAvx512)
            fluidRowAvx512<Kernel, kViscosity, kDiffusion, kIdentity>(
                begin, mid, sorted, places, records, cfg, kernel, nbrs, sums);
        else
            fluidRowAvx2<Kernel, kViscosity, kDiffusion, kIdentity>(
                begin, mid, sorted, places, records, cfg, kernel, nbrs, sums);
        // The rates of the places whose sums are final (both rows in the second phase, row 0
        // in the first), the sums of the others kept for the second phase.
        const std::uint32_t final_end = phase == 1 ? end : r == 0 ? mid : begin;
        const RowPasses<kIdentity> done{sorted, begin, final_end};
        done.template rates<kDiffusion>(sums, records, m, ph.gravity, diffusion_coef, out.ax.data(),
                                        out.ay.data(), out.drho.data());
        const RowPasses<kIdentity> kept{sorted, final_end, end};
        kept.keep(sums + (final_end - begin), out.ax.data(), out.ay.data(), out.drho.data(), diff);
    };
    // Particles renumbered into the list's grid order (sorted()[k] = k throughout): every row
    // is, with no need to look.
    const bool all_in_order = nbrs.ranks().empty();
    // One team (its threads' waits counted by detail::team), the rows shared by ownRows and
    // the lost particles' loop by `omp for`.
    EvenRowsDone done(shares.rows());
    detail::team(true, [&](std::size_t t, std::size_t nt) {
        if (in_rings)
            ring.prepare(ring_size);
        ownRows(shares, done, t, nt, [&](int phase, int r, bool edge) {
            const std::uint32_t begin = grid.rowBegin(r), mid = grid.rowBegin(r + 1);
            const std::uint32_t end = grid.rowBegin(std::min(r + 2, rows));
            if (all_in_order || storedInGridOrder(sorted, begin, end))
                task.template operator()<true>(phase, r, edge, begin, mid, end);
            else
                task.template operator()<false>(phase, r, edge, begin, mid, end);
        });
        if (m_grid < n) {
#pragma omp for schedule(static)
            for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
                const auto i = static_cast<std::size_t>(ii);
                if (s.lost[i]) // zero rates: a particle that has left the flow stays where it is
                    out.ax[i] = out.ay[i] = out.drho[i] = 0.0;
            }
        }
    });
}
#endif

/// Calls f.template operator()<b1, b2, ...>() with the runtime flags turned into template ones.
template <bool... Fixed, class F> void withFlags(F&& f) {
    f.template operator()<Fixed...>();
}
template <bool... Fixed, class F, class... Rest> void withFlags(F&& f, bool first, Rest... rest) {
    if (first)
        withFlags<Fixed..., true>(f, rest...);
    else
        withFlags<Fixed..., false>(f, rest...);
}

template <class Kernel>
void dispatchFluid(const ParticleSet& s, const SolverConfig& cfg, const ActiveTerms& terms,
                   const NeighbourList& nbrs, const std::vector<double>& pressure,
                   PairRowShares& shares, Rates& out) {
    shares.prepare(nbrs);
    const Kernel k(cfg.h());
    // Scratch of the calling thread, kept from one call to the next: the portable loop's
    // diffusion sums, P/rho^2 and 1/rho (made only where that loop runs), and the AVX2 loops'
    // records of a small flow and diffusion sums between their two phases (their other sums,
    // and a large flow's records, live in scratch of each thread).
    thread_local std::vector<double> diff, p_over_rho2, inv_rho;
#ifdef SPH_X86_SIMD
    thread_local std::vector<PairRecord> records;
#endif
    // One instantiation per combination: each switched-off term is compiled out.
    withFlags(
        [&]<bool V, bool D, bool E, bool X>() {
#ifdef SPH_X86_SIMD
            if constexpr (!E && !X) {
                if (g_pair_loop == PairLoop::Avx512) {
                    fluidInteractionsRecords<Kernel, V, D, true>(s, cfg, k, nbrs, pressure, records,
                                                                 diff, shares, out);
                    return;
                }
                if (g_pair_loop == PairLoop::Avx2) {
                    fluidInteractionsRecords<Kernel, V, D, false>(s, cfg, k, nbrs, pressure,
                                                                  records, diff, shares, out);
                    return;
                }
            }
#endif
            const auto n = static_cast<std::ptrdiff_t>(s.n_fluid);
            p_over_rho2.resize(s.n_fluid);
            inv_rho.resize(s.n_fluid);
#pragma omp parallel for schedule(static) if (n >= 65536)
            for (std::ptrdiff_t i = 0; i < n; ++i) {
                p_over_rho2[i] = pressureOverDensity2(pressure[i], s.rho[i]);
                inv_rho[i] = 1.0 / s.rho[i];
            }
            fluidInteractions<Kernel, V, D, E, X>(s, cfg, k, nbrs, p_over_rho2, inv_rho, diff,
                                                  shares, out);
        },
        terms.viscosity, terms.diffusion, terms.energy, terms.xsph);
}

} // namespace

PairLoop pairLoop() {
    return g_pair_loop;
}

void chooseRecordRings(std::optional<std::size_t> min_particles) {
    g_ring_min_particles = min_particles.value_or(kRingMinParticles);
}

bool choosePairLoop(std::optional<PairLoop> loop) {
    if (loop && !canRun(*loop))
        return false;
    g_pair_loop = loop ? *loop : widestPairLoop();
    return true;
}

void fluidPairRates(const ParticleSet& s, const SolverConfig& cfg, const ActiveTerms& terms,
                    const NeighbourList& nbrs, const std::vector<double>& pressure, Rates& out,
                    PairRowShares* shares) {
    PairRowShares fresh; // the list's counts alone
    PairRowShares& use = shares ? *shares : fresh;
    if (cfg.physics.kernel == KernelType::CubicSpline)
        dispatchFluid<CubicSplineKernel>(s, cfg, terms, nbrs, pressure, use, out);
    else
        dispatchFluid<WendlandC2Kernel>(s, cfg, terms, nbrs, pressure, use, out);
}

} // namespace sph
