#include "fluid_pairs.hpp"

#include "sph/parallel.hpp"
#include "sph/physics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(SPH_NO_ISA_CLONES)
#define SPH_FLUID_AVX2 1
#include <immintrin.h>
#endif

namespace sph {
namespace {

/// Particle i's rates from its sums (`ax`, `ay`, `div`, `diff`: PairSums'), with the factors
/// every pair shares (m, rho_i, the diffusion's coefficient) and gravity. + 0.0: the boundary
/// passes add at least +0.0 to every particle in the flow (which turns a -0 into +0); those
/// that skip a particle far from the walls leave it as if they had.
template <bool kDiffusion>
inline void writeFlowRates(Rates& out, std::size_t i, double m, double gravity, double rhoi,
                           double diffusion_coef, double ax, double ay, double div, double diff) {
    out.ax[i] = m * ax + 0.0;
    out.ay[i] = (m * ay - gravity) + 0.0;
    double drho = rhoi * m * div;
    if constexpr (kDiffusion)
        drho += diffusion_coef * m * diff;
    out.drho[i] = drho + 0.0;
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

/// Fluid-fluid pair sums of the particles sorted[k_begin .. k_end) (one row of grid cells), in
/// the grid's order, each pair once: particle i walks its forward neighbours j (those after it
/// in the grid's order: its NeighbourList), adds the pair's terms of physics.hpp
/// (continuity eq. 1, momentum eq. 2/8 with artificial viscosity, density diffusion, energy
/// eq. 3, XSPH) to its own sums and j's terms from i to j's entries of `out`, then its own
/// sums to its entries. Momentum and XSPH are antisymmetric (j's term is minus i's, exactly),
/// the viscous heating symmetric; continuity and diffusion take j's side of the pair
/// (reversedPair). Pairs beyond the kernel's support are skipped. Template flags compile
/// switched-off terms away entirely.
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
        double ax = 0, ay = 0, div = 0, diff = 0, visc_heat = 0, xs_u = 0, xs_v = 0;
        const std::uint32_t* list = nbrs.list(i);
        const std::size_t count = nbrs.count(i);
        for (std::size_t e = 0; e < count; ++e) {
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
            div += continuityPair(pair);
            out.div[j] += continuityPair(back);
            double coef = pressurePair(pi_over, por2[j]);
            if constexpr (kViscosity) {
                const double pij = artificialViscosity(pair, h, ph.c0, ph.alpha, ph.beta);
                coef += pij;
                if constexpr (kEnergy) {
                    const double heat = energyPair(pair, pij);
                    visc_heat += heat;
                    out.heat[j] += heat;
                }
            }
            const Eigen::Vector2d a = momentumPair(pair, coef);
            ax += a.x();
            ay += a.y();
            out.ax[j] -= a.x();
            out.ay[j] -= a.y();
            if constexpr (kXsph) {
                const Eigen::Vector2d c = xsphPair(pair, kernel.W(r));
                xs_u += c.x();
                xs_v += c.y();
                out.xu[j] -= c.x();
                out.xv[j] -= c.y();
            }
            if constexpr (kDiffusion) {
                diff += densityDiffusionPair(pair, hydro_grad);
                out.diff[j] += densityDiffusionPair(back, hydro_grad);
            }
        }
        out.ax[i] += ax;
        out.ay[i] += ay;
        out.div[i] += div;
        if constexpr (kDiffusion)
            out.diff[i] += diff;
        if constexpr (kViscosity && kEnergy)
            out.heat[i] += visc_heat;
        if constexpr (kXsph) {
            out.xu[i] += xs_u;
            out.xv[i] += xs_v;
        }
    }
}

#ifdef SPH_FLUID_AVX2
// The default terms (energy and XSPH off) in AVX2 intrinsics, four pairs to a vector. Every pair
// term is fluidRow's on the same operands in the same order (products and sums as the pair terms
// of physics.hpp write them, no FMA, std::max(x, 0.0) as max(0, x) and the selects as masks), so
// each term is the same bits; the sums take them in another order (four partial sums for i).

/// The factor every pair's gradientFactor starts with: sigma / h (spline), -5 sigma / h^2
/// (Wendland), as the scalar forms multiply it out.
inline double gradientLead(const CubicSplineKernel& k) {
    return k.sigma * k.inv_h;
}
inline double gradientLead(const WendlandC2Kernel& k) {
    return -5.0 * k.sigma * k.inv_h * k.inv_h;
}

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

/// The sum of a vector's four values, (a0 + a1) + (a2 + a3).
__attribute__((target("avx2"))) inline double sum4(__m256d a) {
    alignas(32) double l[4];
    _mm256_store_pd(l, a);
    return (l[0] + l[1]) + (l[2] + l[3]);
}

/// A particle's values that its neighbours' pair terms read, in one cache line (a record per
/// particle in the grid's order): two vector loads instead of seven gathers.
struct alignas(64) PairRecord {
    double x, y, u, v, rho, inv_rho, p_over_rho2, unused;
};
/// A particle's pair sums in the grid's order: momentum (ax, ay), continuity, diffusion.
struct alignas(32) RecordSums {
    double ax, ay, div, diff;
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

/// fluidRow for the default terms on the records of the particles of ranks [k_begin, k_end)
/// (one row of grid cells), four forward neighbours to a vector: i's sums are four partial sums
/// (summed by sum4 at the end of its list), j's terms from i are added to j's sums one
/// neighbour at a time (a vector of its four sums). A lane past the end of the list (the
/// list's padding) or beyond the kernel's support gets F = 0, so each of its terms is a zero
/// (+0 or -0: every term is a product with F, of finite values; the density guard keeps 1/rho
/// and P/rho^2 finite); a sum that starts at +0 can never be -0 (in round-to-nearest, x + y is
/// -0 only when both are), so adding a zero leaves it as it was. The padding's lanes add
/// nothing to their particles. `rank` maps the lists' particle indices to records.
template <class Kernel, bool kViscosity, bool kDiffusion>
__attribute__((target("avx2"))) void
fluidRowAvx2(std::uint32_t k_begin, std::uint32_t k_end, const std::uint32_t* sorted,
             const std::uint32_t* rank, const PairRecord* rec, const SolverConfig& cfg,
             const Kernel& kernel, const NeighbourList& nbrs, RecordSums* acc) {
    const PhysicsParams& ph = cfg.physics;
    const double h = cfg.h();
    const __m256d inv_h = _mm256_set1_pd(kernel.inv_h), lead = _mm256_set1_pd(gradientLead(kernel));
    const __m256d zero = _mm256_setzero_pd();
    const __m256d support2 = _mm256_set1_pd(kernel.support() * kernel.support());
    const __m256d sign = _mm256_set1_pd(-0.0);
    const __m256d half = _mm256_set1_pd(0.5), minus2 = _mm256_set1_pd(-2.0);
    const __m256d vh = _mm256_set1_pd(h), eps_h2 = _mm256_set1_pd(0.01 * h * h);
    const __m256d alpha_c = _mm256_set1_pd(-ph.alpha * ph.c0), beta = _mm256_set1_pd(ph.beta);
    const __m256d hydro_grad = _mm256_set1_pd(hydrostaticDensityGradient(ph));
    const __m256i lane = _mm256_setr_epi64x(0, 1, 2, 3);
    for (std::uint32_t k = k_begin; k < k_end; ++k) {
        const std::size_t i = sorted[k];
        const PairRecord& ri = rec[k];
        const __m256d xi = _mm256_set1_pd(ri.x), yi = _mm256_set1_pd(ri.y);
        const __m256d ui = _mm256_set1_pd(ri.u), vi = _mm256_set1_pd(ri.v);
        const __m256d rho_i = _mm256_set1_pd(ri.rho), p_i = _mm256_set1_pd(ri.p_over_rho2);
        const __m256d inv_rho_i = _mm256_set1_pd(ri.inv_rho);
        __m256d ax = zero, ay = zero, div = zero, diff = zero;
        const std::uint32_t* list = nbrs.list(i);
        const std::size_t count = nbrs.count(i);
        for (std::size_t e = 0; e < count; e += 4) { // on into the padding
            const std::uint32_t* j = list + e;
            const std::uint32_t q0 = rank[j[0]], q1 = rank[j[1]], q2 = rank[j[2]], q3 = rank[j[3]];
            __m256d x_j, y_j, u_j, v_j, rho_j, inv_rho_j, p_j, unused;
            transpose4(_mm256_load_pd(&rec[q0].x), _mm256_load_pd(&rec[q1].x),
                       _mm256_load_pd(&rec[q2].x), _mm256_load_pd(&rec[q3].x), x_j, y_j, u_j, v_j);
            transpose4(_mm256_load_pd(&rec[q0].rho), _mm256_load_pd(&rec[q1].rho),
                       _mm256_load_pd(&rec[q2].rho), _mm256_load_pd(&rec[q3].rho), rho_j, inv_rho_j,
                       p_j, unused);
            const __m256d in_list = _mm256_castsi256_pd(
                _mm256_cmpgt_epi64(_mm256_set1_epi64x(static_cast<long long>(count - e)), lane));
            const __m256d dx = _mm256_sub_pd(xi, x_j);
            const __m256d dy = _mm256_sub_pd(yi, y_j);
            const __m256d r2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
            const __m256d r = _mm256_sqrt_pd(r2);
            const __m256d F =
                _mm256_and_pd(_mm256_and_pd(in_list, _mm256_cmp_pd(r2, support2, _CMP_LT_OQ)),
                              gradientFactor4<Kernel>(r, inv_h, lead));
            const __m256d du = _mm256_sub_pd(ui, u_j);
            const __m256d dv = _mm256_sub_pd(vi, v_j);
            const __m256d vr = _mm256_add_pd(_mm256_mul_pd(du, dx), _mm256_mul_pd(dv, dy));
            // continuityPair: (vr F) / rho_j for i, (vr F) / rho_i for j.
            const __m256d vrF = _mm256_mul_pd(vr, F);
            div = _mm256_add_pd(div, _mm256_mul_pd(vrF, inv_rho_j));
            const __m256d b_div = _mm256_mul_pd(vrF, inv_rho_i);
            __m256d coef = _mm256_add_pd(p_i, p_j);
            if constexpr (kViscosity) {
                const __m256d approach = _mm256_and_pd(_mm256_cmp_pd(vr, zero, _CMP_LT_OQ), vr);
                const __m256d rho_bar = _mm256_mul_pd(half, _mm256_add_pd(rho_i, rho_j));
                const __m256d mu_over_rho = _mm256_div_pd(
                    _mm256_mul_pd(vh, approach), _mm256_mul_pd(_mm256_add_pd(r2, eps_h2), rho_bar));
                const __m256d pij = _mm256_mul_pd(
                    mu_over_rho,
                    _mm256_add_pd(alpha_c,
                                  _mm256_mul_pd(beta, _mm256_mul_pd(mu_over_rho, rho_bar))));
                coef = _mm256_add_pd(coef, pij);
            }
            // momentumPair: -(coef F) r_ij for i; for j, (coef F) r_ij (r_ji = -r_ij). Adding
            // -t is subtracting t.
            const __m256d cF = _mm256_mul_pd(coef, F);
            const __m256d b_ax = _mm256_mul_pd(cF, dx), b_ay = _mm256_mul_pd(cF, dy);
            ax = _mm256_sub_pd(ax, b_ax);
            ay = _mm256_sub_pd(ay, b_ay);
            __m256d b_diff = zero;
            if constexpr (kDiffusion) {
                // densityDiffusionPair: (-2 D_ij F) / rho_j for i, D_ij = rho_j - rho_i - G dy;
                // for j, D_ji = -D_ij exactly, so (-2 D_ji F) / rho_i = -((-2 D_ij F) / rho_i).
                const __m256d drho_dynamic =
                    _mm256_sub_pd(_mm256_sub_pd(rho_j, rho_i), _mm256_mul_pd(hydro_grad, dy));
                const __m256d d2F = _mm256_mul_pd(_mm256_mul_pd(minus2, drho_dynamic), F);
                diff = _mm256_add_pd(diff, _mm256_mul_pd(d2F, inv_rho_j));
                b_diff = _mm256_xor_pd(_mm256_mul_pd(d2F, inv_rho_i), sign);
            }
            // j's terms from i, neighbour by neighbour.
            __m256d s0, s1, s2, s3;
            transpose4(b_ax, b_ay, b_div, b_diff, s0, s1, s2, s3);
            const std::size_t lanes = count - e;
            addTo(acc[q0], s0);
            if (lanes > 1)
                addTo(acc[q1], s1);
            if (lanes > 2)
                addTo(acc[q2], s2);
            if (lanes > 3)
                addTo(acc[q3], s3);
        }
        addTo(acc[k], _mm256_setr_pd(sum4(ax), sum4(ay), sum4(div), sum4(diff)));
    }
}

// __builtin_cpu_init first: this initialiser may run before the one that fills in the CPU's
// features.
const bool kHaveAvx2 = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
#endif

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
                       const std::vector<double>& inv_rho, std::vector<double>& diff, Rates& out) {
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
    const int rows = grid.rows();
    const double* por2 = p_over_rho2.data();
    const double* irho = inv_rho.data();
    const auto row = [&](int r) {
        fluidRow<Kernel, kViscosity, kDiffusion, kEnergy, kXsph>(
            grid.rowBegin(r), grid.rowBegin(r + 1), sorted, s, cfg, kernel, nbrs, por2, irho, sums);
    };
    // One team (its threads' waits counted by detail::team), the loops shared by `omp for`.
    detail::team(true, [&](std::size_t, std::size_t) {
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
        // Rows are handed out one at a time: their work varies with the flow (empty rows
        // above the water); which thread takes a row changes no result.
        for (int phase = 0; phase < 2; ++phase) {
#pragma omp for schedule(dynamic, 1)
            for (int r = phase; r < rows; r += 2)
                row(r);
        }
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
            writeFlowRates<kDiffusion>(out, i, m, ph.gravity, rhoi, diffusion_coef, sums.ax[i],
                                       sums.ay[i], div, kDiffusion ? sums.diff[i] : 0.0);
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

#ifdef SPH_FLUID_AVX2
/// The default terms' pair sums of every fluid particle on a CPU with AVX2 (fluidInteractions
/// for the others): the records in the grid's order first, then the rows in fluidInteractions'
/// two phases, then the rates (zero for a lost particle) from the sums. `rec`, `acc`: scratch.
template <class Kernel, bool kViscosity, bool kDiffusion>
void fluidInteractionsAvx2(const ParticleSet& s, const SolverConfig& cfg, const Kernel& kernel,
                           const NeighbourList& nbrs, const std::vector<double>& p_over_rho2,
                           const std::vector<double>& inv_rho, std::vector<PairRecord>& rec,
                           std::vector<RecordSums>& acc, Rates& out) {
    const PhysicsParams& ph = cfg.physics;
    const double m = cfg.mass();
    const double diffusion_coef = ph.delta * cfg.h() * ph.c0;
    const NeighbourGrid& grid = nbrs.grid();
    const std::uint32_t* sorted = grid.sorted().data();
    const std::uint32_t* rank = nbrs.ranks().data();
    const auto m_grid = static_cast<std::ptrdiff_t>(grid.sorted().size());
    const auto n = static_cast<std::ptrdiff_t>(s.n_fluid);
    rec.resize(grid.sorted().size());
    acc.resize(grid.sorted().size());
    const int rows = grid.rows();
    // One team (its threads' waits counted by detail::team), the loops shared by `omp for`.
    detail::team(true, [&](std::size_t, std::size_t) {
#pragma omp for schedule(static)
        for (std::ptrdiff_t kk = 0; kk < m_grid; ++kk) {
            const auto k = static_cast<std::size_t>(kk);
            const std::size_t i = sorted[k];
            rec[k] = {s.x[i], s.y[i], s.u[i], s.v[i], s.rho[i], inv_rho[i], p_over_rho2[i], 0.0};
            acc[k] = {0.0, 0.0, 0.0, 0.0};
        }
        for (int phase = 0; phase < 2; ++phase) {
#pragma omp for schedule(dynamic, 1)
            for (int r = phase; r < rows; r += 2)
                fluidRowAvx2<Kernel, kViscosity, kDiffusion>(grid.rowBegin(r), grid.rowBegin(r + 1),
                                                             sorted, rank, rec.data(), cfg, kernel,
                                                             nbrs, acc.data());
        }
#pragma omp for schedule(static)
        for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
            const auto i = static_cast<std::size_t>(ii);
            if (s.lost[i]) {
                out.ax[i] = out.ay[i] = out.drho[i] = 0.0;
                continue;
            }
            const RecordSums& a = acc[rank[i]];
            writeFlowRates<kDiffusion>(out, i, m, ph.gravity, s.rho[i], diffusion_coef, a.ax, a.ay,
                                       a.div, a.diff);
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
                   const NeighbourList& nbrs, const std::vector<double>& p_over_rho2,
                   const std::vector<double>& inv_rho, Rates& out) {
    const Kernel k(cfg.h());
    // Scratch of the calling thread, kept from one call to the next: the diffusion's sums, and
    // the AVX2 loop's records and sums.
    thread_local std::vector<double> diff;
#ifdef SPH_FLUID_AVX2
    thread_local std::vector<PairRecord> rec;
    thread_local std::vector<RecordSums> acc;
#endif
    // One instantiation per combination: each switched-off term is compiled out.
    withFlags(
        [&]<bool V, bool D, bool E, bool X>() {
#ifdef SPH_FLUID_AVX2
            if constexpr (!E && !X)
                if (kHaveAvx2) {
                    fluidInteractionsAvx2<Kernel, V, D>(s, cfg, k, nbrs, p_over_rho2, inv_rho, rec,
                                                        acc, out);
                    return;
                }
#endif
            fluidInteractions<Kernel, V, D, E, X>(s, cfg, k, nbrs, p_over_rho2, inv_rho, diff, out);
        },
        terms.viscosity, terms.diffusion, terms.energy, terms.xsph);
}

} // namespace

void fluidPairRates(const ParticleSet& s, const SolverConfig& cfg, const ActiveTerms& terms,
                    const NeighbourList& nbrs, const std::vector<double>& p_over_rho2,
                    const std::vector<double>& inv_rho, Rates& out) {
    if (cfg.physics.kernel == KernelType::CubicSpline)
        dispatchFluid<CubicSplineKernel>(s, cfg, terms, nbrs, p_over_rho2, inv_rho, out);
    else
        dispatchFluid<WendlandC2Kernel>(s, cfg, terms, nbrs, p_over_rho2, inv_rho, out);
}

} // namespace sph
