#include "wall_terms.hpp"

#include "fluid_pairs.hpp"
#include "pair_simd.hpp"
#include "sph/parallel.hpp"
#include "sph/physics.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace sph {
namespace {

/// Wall particles per chunk of the wall pressures' loop. Which thread runs a chunk changes no
/// result: every wall particle's sums are its own, in the order of its pair list.
constexpr std::size_t kChunk = 128;

/// Runs f(begin, end) over [0, n) in chunks of kChunk, each chunk given to the next free thread
/// (the wall particles away from the water have no work, so equal shares would not balance).
/// One team (detail::team counts its threads' waits), the chunks shared by `omp for` without
/// a barrier of its own, so that a thread's wait for the others is the team's.
template <class F> void forChunks(std::size_t n, F&& f) {
    const auto chunks = static_cast<std::ptrdiff_t>((n + kChunk - 1) / kChunk);
    detail::team(true, [&](std::size_t, std::size_t) {
#pragma omp for schedule(dynamic) nowait
        for (std::ptrdiff_t c = 0; c < chunks; ++c) {
            const auto begin = static_cast<std::size_t>(c) * kChunk;
            f(begin, std::min(n, begin + kChunk));
        }
    });
}

/// Whether the wall terms run wallRangeAvx512: where the fluid pairs run their AVX-512 loop
/// (pairLoop(), which tests and benchmarks may set), the two the same bits as the portable
/// loops.
bool wallTermsAvx512() {
#ifdef SPH_X86_SIMD
    return pairLoop() == PairLoop::Avx512;
#else
    return false;
#endif
}

/// Boundary sum of eq. (8): the repulsive force of every boundary particle within r0. Returns
/// the smallest squared distance of a fluid-boundary pair within r0 in the range (infinity if
/// none). The particles are [begin, end), or which[begin .. end) when `which` is given.
template <BoundaryModel kModel>
SPH_ISA_CLONES double boundaryRange(std::size_t begin, std::size_t end, const ParticleSet& s,
                                    const PhysicsParams& ph, const NeighbourGrid& grid,
                                    const std::uint32_t* which, Rates& out) {
    const double r0 = ph.r0, r02 = r0 * r0;
    double dmin2 = std::numeric_limits<double>::infinity();
    for (std::size_t k = begin; k < end; ++k) {
        const std::size_t i = which ? which[k] : k;
        if (!s.lost[i]) {
            const double xi = s.x[i], yi = s.y[i];
            Eigen::Vector2d f = Eigen::Vector2d::Zero();
            if (grid.hasCandidates(xi, yi)) // most fluid particles are far from any wall
                grid.forEachCandidate(xi, yi, [&](std::size_t j) {
                    const Eigen::Vector2d d(xi - s.x[j], yi - s.y[j]);
                    const double r2 = d.squaredNorm();
                    if (r2 >= r02)
                        return;
                    dmin2 = std::min(dmin2, r2);
                    if constexpr (kModel == BoundaryModel::TangMao)
                        f += tangMaoBoundaryForce(d, ph.A, ph.n, r0);
                    else
                        f += lennardJonesBoundaryForce(d, ph.D, ph.n1, ph.n2, r0);
                });
            out.ax[i] += f.x();
            out.ay[i] += f.y();
        }
    }
    return dmin2;
}

template <class Kernel>
void wallVolumesFor(const ParticleSet& s, const SolverConfig& cfg, const NeighbourGrid& wall_grid,
                    RateEvaluator::WallArrays& walls) {
    const Kernel k(cfg.h());
    const double support2 = k.support() * k.support();
    const std::vector<std::uint32_t>& order = wall_grid.sorted();
    walls.x.resize(order.size());
    walls.y.resize(order.size());
    walls.volume.resize(order.size());
    for (std::size_t q = 0; q < order.size(); ++q) {
        const std::size_t w = order[q];
        double sum = 0;
        wall_grid.forEachCandidate(s.x[w], s.y[w], [&](std::size_t j) {
            const double dx = s.x[w] - s.x[j], dy = s.y[w] - s.y[j], r2 = dx * dx + dy * dy;
            if (r2 < support2)
                sum += k.W(std::sqrt(r2));
        });
        walls.x[q] = s.x[w];
        walls.y[q] = s.y[w];
        walls.volume[q] = wallVolume(cfg.dx, cfg.boundary_spacing, sum);
    }
}

/// `keep ? v : +0.0` as a bit mask: with a select the compiler computes the summands' loads
/// only where they are kept, as masked gathers, and does not vectorise the loop.
inline double keepIf(bool keep, double v) {
    const std::uint64_t mask = 0 - static_cast<std::uint64_t>(keep);
    return std::bit_cast<double>(std::bit_cast<std::uint64_t>(v) & mask);
}

/// A wall particle's sums of its pressure extrapolation: sum_f summand_f and sum_f W_wf.
struct WallSums {
    double num, den;
};

/// The wall particles [begin, end) from their sums (sums[q - begin]): the pressure, and from it
/// the density (EOS), 1 / rho, the mass and P/rho^2. `kLinear`: the linear EOS, with which the
/// loop vectorises (the Tait EOS calls pow); the EOS is read from a copy of the parameters, which
/// the loop's stores cannot alias, so that its test is made once.
template <bool kLinear>
SPH_ISA_CLONES void wallStates(std::size_t begin, std::size_t end, const WallSums* __restrict sums,
                               const PhysicsParams& ph, const double* __restrict volume,
                               double* __restrict rho_out, double* __restrict inv_rho,
                               double* __restrict mass, double* __restrict p_over_rho2) {
    PhysicsParams eos = ph;
    if constexpr (kLinear)
        eos.eos = EosType::Linear;
    for (std::size_t q = begin; q < end; ++q) {
        const double p = wallPressure(sums[q - begin].num, sums[q - begin].den);
        const double rho = densityFromPressure(p, eos);
        rho_out[q] = rho;
        inv_rho[q] = 1.0 / rho;
        mass[q] = rho * volume[q];
        p_over_rho2[q] = pressureOverDensity2(p, rho);
    }
}

/// The wall pressures of the wall particles [begin, end) (a chunk: at most kChunk of them), as
/// wallPressuresFor describes. A wall particle's fluid pairs are walked in blocks: the summands
/// of every pair into arrays (vectorised, with the kernel's value by kernelValueBranchFree), then
/// the sums in order. A pair beyond the support or of a lost particle adds +0.0, which leaves a
/// sum as it was (a sum that starts at +0.0 is never -0.0), so the sums are those of adding the
/// other pairs one by one. Then the chunk's pressures and densities from the sums (wallStates).
template <class Kernel, bool kMoving>
SPH_ISA_CLONES void wallPressureRange(std::size_t begin, std::size_t end, const ParticleSet& s,
                                      const Kernel& k, double support2, const PhysicsParams& ph,
                                      const WallPairs& pairs, const std::vector<double>& pressure,
                                      RateEvaluator::WallArrays& walls) {
    const std::uint8_t* __restrict lost = s.lost.data();
    const double* __restrict fx = s.x.data();
    const double* __restrict fy = s.y.data();
    const double* __restrict frho = s.rho.data();
    const double* __restrict fp = pressure.data();
    const std::uint32_t* __restrict fluid_of = pairs.fluid_of.data();
    const double gravity = ph.gravity;
    double t_num[kPairBlock], t_den[kPairBlock];
    WallSums sums[kChunk];
    for (std::size_t q = begin; q < end; ++q) {
        const double xw = walls.x[q], yw = walls.y[q];
        double num = 0, den = 0;
        [[maybe_unused]] double gx = 0, gy = 0;
        if constexpr (kMoving) {
            gx = walls.gx[q];
            gy = walls.gy[q];
        }
        const std::size_t e0 = pairs.wall_start[q], e1 = pairs.wall_start[q + 1];
        for (std::size_t b0 = e0; b0 < e1; b0 += kPairBlock) {
            const std::size_t len = std::min(kPairBlock, e1 - b0);
            for (std::size_t c = 0; c < len; ++c) {
                const std::size_t f = fluid_of[b0 + c];
                const double dx = xw - fx[f], dy = yw - fy[f], r2 = dx * dx + dy * dy;
                const double W = kernelValueBranchFree(k, std::sqrt(r2));
                double summand = 0;
                if constexpr (kMoving)
                    summand = movingWallPressureSummand(fp[f], frho[f], gx, gy, dx, dy, W);
                else
                    summand = wallPressureSummand(fp[f], frho[f], gravity, dy, W);
                const bool in = r2 < support2;
                t_num[c] = keepIf(in, summand);
                t_den[c] = keepIf(in, W);
            }
            // The lost particles' pairs here (a byte has no gather: the terms' pass would not
            // vectorise with it); the sums are a chain of additions, which the test does not
            // lengthen.
            for (std::size_t c = 0; c < len; ++c) {
                const bool in = lost[fluid_of[b0 + c]] == 0;
                num += in ? t_num[c] : 0.0;
                den += in ? t_den[c] : 0.0;
            }
        }
        sums[q - begin] = {num, den};
    }
    (ph.eos == EosType::Linear ? wallStates<true>
                               : wallStates<false>)(begin, end, sums, ph, walls.volume.data(),
                                                    walls.rho.data(), walls.inv_rho.data(),
                                                    walls.mass.data(), walls.p_over_rho2.data());
}

#ifdef SPH_X86_SIMD
SPH_AVX512_BEGIN
/// wallPressureRange in AVX-512, eight of a wall particle's fluid pairs to a vector, the fluid
/// particles' values from their records (walls.fluid_records, by WallPairs::near_of): each
/// lane's summands are wallPressureRange's, the same operations on the same operands
/// (simd::kernelValue8, kernelValueBranchFree's bits; the selects as masks), and the sums take
/// them one by one in the pairs' order: the same bits.
template <class Kernel, bool kMoving>
__attribute__((target(SPH_AVX512))) void
wallPressureRangeAvx512(std::size_t begin, std::size_t end, const Kernel& k, double support2,
                        const PhysicsParams& ph, const WallPairs& pairs,
                        RateEvaluator::WallArrays& walls) {
    const RateEvaluator::WallArrays::FluidRecord* rec = walls.fluid_records.data();
    const std::uint32_t* near_of = pairs.near_of.data();
    const __m512d sup2 = _mm512_set1_pd(support2), gravity = _mm512_set1_pd(ph.gravity);
    const __m512d zero = _mm512_setzero_pd();
    alignas(64) double t_num[8], t_den[8];
    WallSums sums[kChunk];
    for (std::size_t q = begin; q < end; ++q) {
        const __m512d xw = _mm512_set1_pd(walls.x[q]), yw = _mm512_set1_pd(walls.y[q]);
        [[maybe_unused]] __m512d gx = zero, gy = zero;
        if constexpr (kMoving) {
            gx = _mm512_set1_pd(walls.gx[q]);
            gy = _mm512_set1_pd(walls.gy[q]);
        }
        double num = 0, den = 0;
        const std::size_t e0 = pairs.wall_start[q], count = pairs.wall_start[q + 1] - e0;
        for (std::size_t e = 0; e < count; e += 8) {
            const std::size_t lanes = std::min<std::size_t>(8, count - e);
            __m512d r[8];
            for (std::size_t l = 0; l < 8; ++l)
                r[l] = _mm512_load_pd(&rec[near_of[e0 + e + (l < lanes ? l : 0)]].x);
            __m512d x_f, y_f, rho_f, p_f, live, unused0, unused1;
            simd::transpose8(r, x_f, y_f, rho_f, p_f, live, unused0, unused1);
            const __m512d dx = _mm512_sub_pd(xw, x_f), dy = _mm512_sub_pd(yw, y_f);
            const __m512d r2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
            const __m512d W = simd::kernelValue8(k, _mm512_sqrt_pd(r2));
            __m512d summand;
            if constexpr (kMoving) // movingWallPressureSummand
                summand = _mm512_mul_pd(
                    _mm512_add_pd(p_f, _mm512_mul_pd(rho_f, _mm512_add_pd(_mm512_mul_pd(gx, dx),
                                                                          _mm512_mul_pd(gy, dy)))),
                    W);
            else // wallPressureSummand
                summand = _mm512_mul_pd(
                    _mm512_sub_pd(p_f, _mm512_mul_pd(_mm512_mul_pd(rho_f, gravity), dy)), W);
            // Within the support and of a particle in the flow, else +0.0.
            const __mmask8 in = _mm512_cmp_pd_mask(r2, sup2, _CMP_LT_OQ) &
                                _mm512_cmp_pd_mask(live, zero, _CMP_NEQ_UQ);
            _mm512_store_pd(t_num, _mm512_maskz_mov_pd(in, summand));
            _mm512_store_pd(t_den, _mm512_maskz_mov_pd(in, W));
            for (std::size_t l = 0; l < lanes; ++l) {
                num += t_num[l];
                den += t_den[l];
            }
        }
        sums[q - begin] = {num, den};
    }
    (ph.eos == EosType::Linear ? wallStates<true>
                               : wallStates<false>)(begin, end, sums, ph, walls.volume.data(),
                                                    walls.rho.data(), walls.inv_rho.data(),
                                                    walls.mass.data(), walls.p_over_rho2.data());
    for (std::size_t q = begin; q < end; ++q)
        walls.records[q] = {
            walls.x[q],       walls.y[q],    kMoving ? walls.u[q] : 0.0, kMoving ? walls.v[q] : 0.0,
            walls.inv_rho[q], walls.mass[q], walls.p_over_rho2[q],       0.0};
}
SPH_AVX512_END
#endif

/// wallPressures for one kernel. Each wall particle's sums run over its fluid pairs, in the fluid
/// grid's order, those of lost particles and those beyond the support left out.
template <class Kernel, bool kMoving>
void wallPressuresFor(const ParticleSet& s, const SolverConfig& cfg, const WallPairs& pairs,
                      const std::vector<double>& pressure, RateEvaluator::WallArrays& walls) {
    const Kernel k(cfg.h());
    const double support2 = k.support() * k.support();
    const std::size_t nq = walls.x.size();
    for (auto* v : {&walls.rho, &walls.inv_rho, &walls.mass, &walls.p_over_rho2})
        v->resize(nq);
#ifdef SPH_X86_SIMD
    if (wallTermsAvx512()) {
        walls.records.resize(nq);
        const std::vector<std::uint32_t>& near = pairs.near_fluid;
        walls.fluid_records.resize(near.size());
        const auto n_near = static_cast<std::ptrdiff_t>(near.size());
        const auto chunks = static_cast<std::ptrdiff_t>((nq + kChunk - 1) / kChunk);
        // The near-wall fluid particles' records, then the wall particles in chunks, as
        // forChunks hands them out, on one team.
        detail::team(true, [&](std::size_t, std::size_t) {
#pragma omp for schedule(static)
            for (std::ptrdiff_t kk = 0; kk < n_near; ++kk) {
                const auto kn = static_cast<std::size_t>(kk);
                const std::size_t f = near[kn];
                walls.fluid_records[kn] = {
                    s.x[f], s.y[f], s.rho[f], pressure[f], s.lost[f] ? 0.0 : 1.0, {}};
            }
#pragma omp for schedule(dynamic) nowait
            for (std::ptrdiff_t c = 0; c < chunks; ++c) {
                const auto begin = static_cast<std::size_t>(c) * kChunk;
                wallPressureRangeAvx512<Kernel, kMoving>(begin, std::min(nq, begin + kChunk), k,
                                                         support2, cfg.physics, pairs, walls);
            }
        });
        return;
    }
#endif
    walls.records.clear();
    // In chunks: the wall particles away from the water have no work.
    forChunks(nq, [&](std::size_t begin, std::size_t end) {
        wallPressureRange<Kernel, kMoving>(begin, end, s, k, support2, cfg.physics, pairs, pressure,
                                           walls);
    });
}

/// The wall particles' share of each fluid particle's pressure and continuity sums: the same
/// pair terms as between fluid particles (momentumPair with pressurePair, continuityPair), with
/// the wall's mass rho_w V_w, at rest. Added to `out`; wallRange does particles [begin, end).
/// A particle's wall pairs (WallPairs, in the wall grid's order) are walked in blocks: the
/// terms of every pair into arrays (vectorised), then the sums in order. A pair beyond the
/// support gets F = 0 in the terms' pass, so its terms are zeros, and the sums are those of
/// adding the pairs within the support one by one (see fluid_pairs.cpp's fluidRowAvx2).
template <class Kernel, bool kMoving>
SPH_ISA_CLONES void
wallRange(std::size_t begin, std::size_t end, const ParticleSet& s, const Kernel& k,
          double support2, const WallPairs& pairs, const std::vector<double>& pressure,
          const RateEvaluator::WallArrays& walls, const std::uint32_t* which, Rates& out) {
    const double* __restrict wx = walls.x.data();
    const double* __restrict wy = walls.y.data();
    const double* __restrict wrho = walls.rho.data();
    const double* __restrict winv = walls.inv_rho.data();
    const double* __restrict wmass = walls.mass.data();
    const double* __restrict wpor2 = walls.p_over_rho2.data();
    [[maybe_unused]] const double* __restrict wu = walls.u.data();
    [[maybe_unused]] const double* __restrict wv = walls.v.data();
    double t_ax[kPairBlock], t_ay[kPairBlock], t_div[kPairBlock];
    for (std::size_t at = begin; at < end; ++at) {
        const std::size_t i = which ? which[at] : at;
        if (s.lost[i])
            continue;
        const double xi = s.x[i], yi = s.y[i], ui = s.u[i], vi = s.v[i], rhoi = s.rho[i];
        const double pi_over = pressureOverDensity2(pressure[i], rhoi);
        double ax = 0, ay = 0, div = 0;
        const std::uint32_t* walls_of_i = pairs.wall_of.data() + pairs.fluid_start[i];
        const std::size_t count = pairs.fluid_start[i + 1] - pairs.fluid_start[i];
        for (std::size_t b0 = 0; b0 < count; b0 += kPairBlock) {
            const std::size_t len = std::min(kPairBlock, count - b0);
            for (std::size_t c = 0; c < len; ++c) {
                const std::size_t q = walls_of_i[b0 + c];
                const double dx = xi - wx[q], dy = yi - wy[q], r2 = dx * dx + dy * dy;
                const double F = kernelGradientFactor(k, std::sqrt(r2));
                const FluidPair pair{.dx = dx,
                                     .dy = dy,
                                     .r2 = r2,
                                     .F = r2 < support2 ? F : 0.0,
                                     .du = kMoving ? ui - wu[q] : ui,
                                     .dv = kMoving ? vi - wv[q] : vi,
                                     .rho_i = rhoi,
                                     .rho_j = wrho[q],
                                     .inv_rho_j = winv[q]};
                const Eigen::Vector2d a = momentumPair(pair, pressurePair(pi_over, wpor2[q]));
                t_ax[c] = wmass[q] * a.x();
                t_ay[c] = wmass[q] * a.y();
                t_div[c] = wmass[q] * continuityPair(pair);
            }
            for (std::size_t c = 0; c < len; ++c) {
                ax += t_ax[c];
                ay += t_ay[c];
                div += t_div[c];
            }
        }
        out.ax[i] += ax;
        out.ay[i] += ay;
        out.drho[i] += rhoi * div;
    }
}

#ifdef SPH_X86_SIMD
SPH_AVX512_BEGIN
/// wallRange in AVX-512, eight of a particle's wall pairs to a vector, the wall particles'
/// values from their records (walls.records): each lane's terms are wallRange's, the same
/// operations on the same operands in the same order (the pair terms of physics.hpp, no FMA;
/// the kernel's gradient factor by simd::gradientFactor8, gradientFactor's bits; F = 0 beyond the
/// support by a mask), and the sums take them one by one in the pairs' order, as wallRange's
/// do: the same bits.
template <class Kernel, bool kMoving>
__attribute__((target(SPH_AVX512))) void
wallRangeAvx512(std::size_t begin, std::size_t end, const ParticleSet& s, const Kernel& k,
                double support2, const WallPairs& pairs, const std::vector<double>& pressure,
                const RateEvaluator::WallArrays& walls, const std::uint32_t* which, Rates& out) {
    const RateEvaluator::WallArrays::Record* rec = walls.records.data();
    const __m512d inv_h = _mm512_set1_pd(k.inv_h), lead = _mm512_set1_pd(simd::gradientLead(k));
    const __m512d sup2 = _mm512_set1_pd(support2), sign = _mm512_set1_pd(-0.0);
    alignas(64) double t_ax[8], t_ay[8], t_div[8];
    for (std::size_t at = begin; at < end; ++at) {
        const std::size_t i = which ? which[at] : at;
        if (s.lost[i])
            continue;
        const double rhoi = s.rho[i];
        const __m512d xi = _mm512_set1_pd(s.x[i]), yi = _mm512_set1_pd(s.y[i]);
        const __m512d ui = _mm512_set1_pd(s.u[i]), vi = _mm512_set1_pd(s.v[i]);
        const __m512d pi_over = _mm512_set1_pd(pressureOverDensity2(pressure[i], rhoi));
        double ax = 0, ay = 0, div = 0;
        const std::uint32_t* walls_of_i = pairs.wall_of.data() + pairs.fluid_start[i];
        const std::size_t count = pairs.fluid_start[i + 1] - pairs.fluid_start[i];
        for (std::size_t e = 0; e < count; e += 8) {
            const std::size_t lanes = std::min<std::size_t>(8, count - e);
            __m512d r[8];
            for (std::size_t l = 0; l < 8; ++l)
                r[l] = _mm512_load_pd(&rec[walls_of_i[e + (l < lanes ? l : 0)]].x);
            __m512d x_j, y_j, u_j, v_j, inv_rho_j, mass_j, por2_j;
            simd::transpose8(r, x_j, y_j, u_j, v_j, inv_rho_j, mass_j, por2_j);
            const __m512d dx = _mm512_sub_pd(xi, x_j), dy = _mm512_sub_pd(yi, y_j);
            const __m512d r2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
            const __m512d F =
                _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(r2, sup2, _CMP_LT_OQ),
                                    simd::gradientFactor8<Kernel>(_mm512_sqrt_pd(r2), inv_h, lead));
            const __m512d du = kMoving ? _mm512_sub_pd(ui, u_j) : ui;
            const __m512d dv = kMoving ? _mm512_sub_pd(vi, v_j) : vi;
            // momentumPair(pressurePair(P_i/rho_i^2, P_w/rho_w^2)): -(coef F) r_iw; times m_w.
            const __m512d minus_c =
                _mm512_xor_pd(_mm512_mul_pd(_mm512_add_pd(pi_over, por2_j), F), sign);
            _mm512_store_pd(t_ax, _mm512_mul_pd(mass_j, _mm512_mul_pd(minus_c, dx)));
            _mm512_store_pd(t_ay, _mm512_mul_pd(mass_j, _mm512_mul_pd(minus_c, dy)));
            // continuityPair: (u_iw . r_iw) F / rho_w; times m_w.
            const __m512d vr = _mm512_add_pd(_mm512_mul_pd(du, dx), _mm512_mul_pd(dv, dy));
            _mm512_store_pd(t_div,
                            _mm512_mul_pd(mass_j, _mm512_mul_pd(_mm512_mul_pd(vr, F), inv_rho_j)));
            for (std::size_t l = 0; l < lanes; ++l) {
                ax += t_ax[l];
                ay += t_ay[l];
                div += t_div[l];
            }
        }
        out.ax[i] += ax;
        out.ay[i] += ay;
        out.drho[i] += rhoi * div;
    }
}
SPH_AVX512_END
#endif

/// Where thread t's share of the near-wall particles (pairs.near_fluid) starts, of nt shares
/// (nt for the end): equal shares of their work, counted as their wall pairs and
/// kNearParticleWork for each particle (its boundary force's search and its own loads), each
/// particle's pair count the difference of successive fluid_start offsets, so that the share's
/// start is a binary search. Which thread does a particle changes no result.
std::size_t nearShareStart(const WallPairs& pairs, std::size_t t, std::size_t nt) {
    constexpr std::size_t kNearParticleWork = 4;
    const std::vector<std::uint32_t>& near = pairs.near_fluid;
    const std::size_t n = near.size();
    if (t == 0 || n == 0)
        return 0;
    if (t >= nt)
        return n;
    // Work before near[k]: the particles before it in the fluid order that have no pairs add
    // nothing to fluid_start.
    const auto before = [&](std::size_t k) {
        return static_cast<std::size_t>(pairs.fluid_start[near[k]]) + kNearParticleWork * k;
    };
    const std::size_t total =
        static_cast<std::size_t>(pairs.fluid_start.back()) + kNearParticleWork * n;
    const std::size_t target = total * t / nt;
    std::size_t lo = 0, hi = n; // the first k with before(k) >= target, in [lo, hi]
    while (lo < hi) {
        const std::size_t mid = lo + (hi - lo) / 2;
        if (before(mid) < target)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/// The boundary forces (boundaryRange) and, when `pairs` is given (the wall pressure on), the
/// wall terms (wallRange) on every fluid particle, in one pass over each thread's range of
/// particles: the range's boundary forces, then its wall terms, added in that order as two
/// passes would add them, with one team of threads instead of two. Returns the closest
/// fluid-boundary distance within r0, squared (infinity if none): a minimum, the same whatever the
/// threads' shares. `near_only`: the pairs hold every boundary particle within r0 of a fluid
/// particle (r0 within their reach), so only the fluid particles that have a pair are visited.
template <BoundaryModel kModel, class Kernel, bool kMoving>
double boundaryAndWallForcesFor(const ParticleSet& s, const SolverConfig& cfg,
                                const NeighbourGrid& boundary_grid, bool near_only,
                                const WallPairs* pairs, const std::vector<double>& pressure,
                                const RateEvaluator::WallArrays& walls, Rates& out) {
    const Kernel k(cfg.h());
    const double support2 = k.support() * k.support();
    const auto range = [&](std::size_t begin, std::size_t end, const std::uint32_t* which) {
        const double dmin2 =
            boundaryRange<kModel>(begin, end, s, cfg.physics, boundary_grid, which, out);
        if (!pairs)
            return dmin2;
#ifdef SPH_X86_SIMD
        if (!walls.records.empty()) {
            wallRangeAvx512<Kernel, kMoving>(begin, end, s, k, support2, *pairs, pressure, walls,
                                             which, out);
            return dmin2;
        }
#endif
        wallRange<Kernel, kMoving>(begin, end, s, k, support2, *pairs, pressure, walls, which, out);
        return dmin2;
    };
    if (!(near_only && pairs))
        return minOverRanges(
            s.n_fluid,
            [&](std::size_t begin, std::size_t end) { return range(begin, end, nullptr); }, 0);
    // Near the walls only: the rest have no boundary particle within r0 nor a wall in their
    // support. One contiguous share of them per thread: they are bunched (the floor's rows are
    // the first particles), so shares of all the fluid would leave one thread most of the work,
    // while shares of the near-wall ones by their pairs (nearShareStart) are about as even as
    // the work, and cheaper than small chunks handed to the next free thread
    // (docs/PERFORMANCE.md, "Work sharing").
    return reduceOverShares(
        true, [&](std::size_t t, std::size_t nt) { return nearShareStart(*pairs, t, nt); },
        std::numeric_limits<double>::infinity(),
        [&](std::size_t begin, std::size_t end) {
            return range(begin, end, pairs->near_fluid.data());
        },
        [](double a, double b) { return std::min(a, b); });
}

/// boundaryAndWallForces for moving walls: the same passes with the walls' velocities.
double movingBoundaryAndWallForces(const ParticleSet& s, const SolverConfig& cfg,
                                   const NeighbourGrid& boundary_grid, const WallPairs* pairs,
                                   const std::vector<double>& pressure,
                                   const RateEvaluator::WallArrays& walls, Rates& out) {
    const bool near_only = pairs && cfg.physics.r0 <= 2.0 * cfg.h();
    const bool tang_mao = cfg.physics.boundary == BoundaryModel::TangMao;
    const bool spline = cfg.physics.kernel == KernelType::CubicSpline;
    if (tang_mao && spline)
        return boundaryAndWallForcesFor<BoundaryModel::TangMao, CubicSplineKernel, true>(
            s, cfg, boundary_grid, near_only, pairs, pressure, walls, out);
    if (tang_mao)
        return boundaryAndWallForcesFor<BoundaryModel::TangMao, WendlandC2Kernel, true>(
            s, cfg, boundary_grid, near_only, pairs, pressure, walls, out);
    if (spline)
        return boundaryAndWallForcesFor<BoundaryModel::LennardJones, CubicSplineKernel, true>(
            s, cfg, boundary_grid, near_only, pairs, pressure, walls, out);
    return boundaryAndWallForcesFor<BoundaryModel::LennardJones, WendlandC2Kernel, true>(
        s, cfg, boundary_grid, near_only, pairs, pressure, walls, out);
}

} // namespace

void wallVolumes(const ParticleSet& s, const SolverConfig& cfg, const NeighbourGrid& wall_grid,
                 RateEvaluator::WallArrays& walls) {
    if (cfg.physics.kernel == KernelType::CubicSpline)
        wallVolumesFor<CubicSplineKernel>(s, cfg, wall_grid, walls);
    else
        wallVolumesFor<WendlandC2Kernel>(s, cfg, wall_grid, walls);
}

void wallPressures(const ParticleSet& s, const SolverConfig& cfg, const WallPairs& pairs,
                   const std::vector<double>& pressure, RateEvaluator::WallArrays& walls,
                   bool moving) {
    const bool spline = cfg.physics.kernel == KernelType::CubicSpline;
    if (spline && !moving)
        wallPressuresFor<CubicSplineKernel, false>(s, cfg, pairs, pressure, walls);
    else if (!moving)
        wallPressuresFor<WendlandC2Kernel, false>(s, cfg, pairs, pressure, walls);
    else if (spline)
        wallPressuresFor<CubicSplineKernel, true>(s, cfg, pairs, pressure, walls);
    else
        wallPressuresFor<WendlandC2Kernel, true>(s, cfg, pairs, pressure, walls);
}

void boundaryAndWallForces(const ParticleSet& s, const SolverConfig& cfg,
                           const NeighbourGrid& boundary_grid, const WallPairs* pairs,
                           const std::vector<double>& pressure,
                           const RateEvaluator::WallArrays& walls, bool moving, Rates& out) {
    if (moving) {
        out.min_boundary_distance = std::sqrt(
            movingBoundaryAndWallForces(s, cfg, boundary_grid, pairs, pressure, walls, out));
        return;
    }
    // The wall pairs, when made, hold every boundary particle within 2h of a fluid particle.
    const bool near_only = pairs && cfg.physics.r0 <= 2.0 * cfg.h();
    const bool tang_mao = cfg.physics.boundary == BoundaryModel::TangMao;
    const bool spline = cfg.physics.kernel == KernelType::CubicSpline;
    double dmin2 = 0;
    if (tang_mao && spline)
        dmin2 = boundaryAndWallForcesFor<BoundaryModel::TangMao, CubicSplineKernel, false>(
            s, cfg, boundary_grid, near_only, pairs, pressure, walls, out);
    else if (tang_mao)
        dmin2 = boundaryAndWallForcesFor<BoundaryModel::TangMao, WendlandC2Kernel, false>(
            s, cfg, boundary_grid, near_only, pairs, pressure, walls, out);
    else if (spline)
        dmin2 = boundaryAndWallForcesFor<BoundaryModel::LennardJones, CubicSplineKernel, false>(
            s, cfg, boundary_grid, near_only, pairs, pressure, walls, out);
    else
        dmin2 = boundaryAndWallForcesFor<BoundaryModel::LennardJones, WendlandC2Kernel, false>(
            s, cfg, boundary_grid, near_only, pairs, pressure, walls, out);
    out.min_boundary_distance = std::sqrt(dmin2);
}

} // namespace sph
