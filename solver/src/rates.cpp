#include "sph/rates.hpp"

#include "sph/parallel.hpp"
#include "sph/physics.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace sph {
namespace {

// The pair loops' bodies are compiled for any x86-64 and for AVX2 (SPH_ISA_CLONES,
// parallel.hpp); bench/run.sh measures them.

/// Wall particles per chunk of the wall pressures' loop. Which thread runs a chunk changes no
/// result: every wall particle's sums are its own, in the order of its pair list.
constexpr std::size_t kChunk = 128;

/// Runs f(begin, end) over [0, n) in chunks of kChunk, each chunk given to the next free thread
/// (the wall particles away from the water have no work, so equal shares would not balance).
template <class F> void forChunks(std::size_t n, F&& f) {
    const auto chunks = static_cast<std::ptrdiff_t>((n + kChunk - 1) / kChunk);
#pragma omp parallel for schedule(dynamic)
    for (std::ptrdiff_t c = 0; c < chunks; ++c) {
        const auto begin = static_cast<std::size_t>(c) * kChunk;
        f(begin, std::min(n, begin + kChunk));
    }
}

/// Neighbours per block of the fluid pair loop (see fluidRange), and the multiple of neighbours
/// its vector pass runs over (the widest vector of list indices, 8 x 32 bits with AVX2).
constexpr std::size_t kPairBlock = 64, kPairVector = 8;
static_assert(kPairBlock % kPairVector == 0 && kPairVector <= NeighbourList::kListPadding);

/// Fluid-fluid pair sums for particle i, gathered over its neighbours: the pair terms of
/// physics.hpp (continuity eq. 1, momentum eq. 2/8 with artificial viscosity, density
/// diffusion, energy eq. 3, XSPH), then the factors every pair shares. Template flags compile
/// switched-off terms away entirely. The list is walked in blocks of kPairBlock neighbours, each
/// in two passes: every pair's terms into arrays (no dependence from one pair to the next, so
/// the compiler vectorises it; the pass runs on to a whole number of vectors, into the next
/// list), then the sums in list order. A pair beyond the kernel's support gets F = 0 (and W = 0)
/// from the same test as ever, r^2 < (2h)^2, so each of its terms is a zero (+0 or -0: every
/// term is a product with F or W, of finite values; the density guard keeps 1/rho and P/rho^2
/// finite). A sum starts at +0 and can never be -0 (in round-to-nearest, x + y is -0 only when
/// both are), so adding a zero leaves it as it was: the result is that of adding the pairs
/// within the support one by one. (The sums used to select -0 for those pairs, which cost the
/// sums' pass a compare and a select a term: 255 -> 233 us an evaluation at dx = 0.01 m on one
/// thread without it, BM_RatePhases; the same bits.)
template <class Kernel, bool kViscosity, bool kDiffusion, bool kEnergy, bool kXsph>
SPH_ISA_CLONES void fluidRange(std::size_t begin, std::size_t end, const ParticleSet& s,
                               const SolverConfig& cfg, const Kernel& kernel,
                               const NeighbourList& nbrs, const std::vector<double>& p_over_rho2,
                               const std::vector<double>& inv_rho, Rates& out) {
    const PhysicsParams& ph = cfg.physics;
    const double m = cfg.mass();
    const double h = cfg.h();
    const double support2 = kernel.support() * kernel.support();
    const double diffusion_coef = ph.delta * h * ph.c0;
    const double hydro_grad = hydrostaticDensityGradient(ph);
    const double* __restrict x = s.x.data();
    const double* __restrict y = s.y.data();
    const double* __restrict u = s.u.data();
    const double* __restrict v = s.v.data();
    const double* __restrict rho = s.rho.data();
    const double* __restrict por2 = p_over_rho2.data();
    const double* __restrict irho = inv_rho.data();
    // One block's pair terms (the optional ones are left unused when their term is off).
    double t_ax[kPairBlock], t_ay[kPairBlock], t_div[kPairBlock];
    double t_diff[kPairBlock], t_heat[kPairBlock], t_xu[kPairBlock], t_xv[kPairBlock];
    for (std::size_t i = begin; i < end; ++i) {
        if (s.lost[i]) { // zero rates: a particle that has left the flow stays where it is
            out.ax[i] = out.ay[i] = out.drho[i] = 0.0;
            if constexpr (kEnergy)
                out.de[i] = 0.0;
            if constexpr (kXsph)
                out.xu[i] = out.xv[i] = 0.0;
            continue;
        }
        const double xi = x[i], yi = y[i], ui = u[i], vi = v[i];
        const double rhoi = rho[i];
        const double pi_over = por2[i];
        double ax = 0, ay = 0, div = 0, diff = 0, visc_heat = 0, xs_u = 0, xs_v = 0;
        const std::uint32_t* list = nbrs.list(i);
        const std::size_t count = nbrs.count(i);
        for (std::size_t b0 = 0; b0 < count; b0 += kPairBlock) {
            const std::uint32_t* blk = list + b0;
            const std::size_t len = std::min(kPairBlock, count - b0);
            const std::size_t len_vec = (len + kPairVector - 1) / kPairVector * kPairVector;
            for (std::size_t k = 0; k < len_vec; ++k) {
                const std::uint32_t j = blk[k];
                const double dx = xi - x[j], dy = yi - y[j];
                const double r2 = dx * dx + dy * dy;
                const double r = std::sqrt(r2);
                const bool inside = r2 < support2;
                const double F = kernelGradientFactor(kernel, r);
                const FluidPair pair{.dx = dx,
                                     .dy = dy,
                                     .r2 = r2,
                                     .F = inside ? F : 0.0,
                                     .du = ui - u[j],
                                     .dv = vi - v[j],
                                     .rho_i = rhoi,
                                     .rho_j = rho[j],
                                     .inv_rho_j = irho[j]};
                t_div[k] = continuityPair(pair);
                double coef = pressurePair(pi_over, por2[j]);
                if constexpr (kViscosity) {
                    const double pij = artificialViscosity(pair, h, ph.c0, ph.alpha, ph.beta);
                    coef += pij;
                    if constexpr (kEnergy)
                        t_heat[k] = energyPair(pair, pij);
                }
                const Eigen::Vector2d a = momentumPair(pair, coef);
                t_ax[k] = a.x();
                t_ay[k] = a.y();
                if constexpr (kXsph) {
                    const double W = kernel.W(r);
                    const Eigen::Vector2d c = xsphPair(pair, inside ? W : 0.0);
                    t_xu[k] = c.x();
                    t_xv[k] = c.y();
                }
                if constexpr (kDiffusion)
                    t_diff[k] = densityDiffusionPair(pair, hydro_grad);
            }
            for (std::size_t k = 0; k < len; ++k) {
                div += t_div[k];
                ax += t_ax[k];
                ay += t_ay[k];
                if constexpr (kViscosity && kEnergy)
                    visc_heat += t_heat[k];
                if constexpr (kXsph) {
                    xs_u += t_xu[k];
                    xs_v += t_xv[k];
                }
                if constexpr (kDiffusion)
                    diff += t_diff[k];
            }
        }
        // + 0.0: the boundary passes add at least +0.0 to every particle in the flow (which
        // turns a -0 into +0); those that skip a particle far from the walls leave it as if
        // they had.
        out.ax[i] = m * ax + 0.0;
        out.ay[i] = (m * ay - ph.gravity) + 0.0;
        double drho = rhoi * m * div;
        if constexpr (kDiffusion)
            drho += diffusion_coef * m * diff;
        out.drho[i] = drho + 0.0;
        // Energy: pressure work (P_i/rho_i^2) times the continuity rate, plus viscous heating.
        if constexpr (kEnergy)
            out.de[i] = m * (pi_over * rhoi * div + visc_heat);
        if constexpr (kXsph) {
            out.xu[i] = ph.xsph * m * xs_u;
            out.xv[i] = ph.xsph * m * xs_v;
        }
    }
}

template <class Kernel, bool kViscosity, bool kDiffusion, bool kEnergy, bool kXsph>
void fluidInteractions(const ParticleSet& s, const SolverConfig& cfg, const Kernel& kernel,
                       const NeighbourList& nbrs, const std::vector<double>& p_over_rho2,
                       const std::vector<double>& inv_rho, Rates& out) {
    // One contiguous range per thread, the shares of the element-wise loops (forRanges): each
    // thread's particles keep their rates, positions and lists in its own core's cache from one
    // phase and step to the next. Measured against chunks of 128 handed to the next free thread
    // (dynamic): the dam break at dx = 0.005 m, 2 threads, 0.7 -> 0.66 ms a step from rest
    // (BM_DamBreak) and 7.2 -> 6.7 s for the moving flow to t = 0.4 s; the splash's
    // imbalance costs less than the cache lines that dynamic shares move between the cores.
    forRanges(
        s.n_fluid,
        [&](std::size_t begin, std::size_t end) {
            fluidRange<Kernel, kViscosity, kDiffusion, kEnergy, kXsph>(
                begin, end, s, cfg, kernel, nbrs, p_over_rho2, inv_rho, out);
        },
        0);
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

/// Wall particles' volumes (wallVolume), from the boundary particles around each one, and
/// their positions, in the wall grid's order.
template <class Kernel>
void wallVolumes(const ParticleSet& s, const SolverConfig& cfg, const NeighbourGrid& wall_grid,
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

/// Wall pressures extrapolated from the fluid (wallPressureSummand, wallPressure), their
/// densities (EOS) and what the wall-pair loop takes from them, for every active boundary
/// particle, in the wall grid's order. Each wall particle's sums run over its fluid pairs
/// (RateEvaluator::WallPairs), in the fluid grid's order, those beyond the support left out.
/// (In blocks like wallRange, the kernel of every pair into arrays, then the sums, it was
/// slower: 0.17 against 0.15 s in the default dam break on one thread.)
template <class Kernel>
void wallPressures(const ParticleSet& s, const SolverConfig& cfg,
                   const RateEvaluator::WallPairs& pairs, const std::vector<double>& pressure,
                   RateEvaluator::WallArrays& walls) {
    const Kernel k(cfg.h());
    const PhysicsParams& ph = cfg.physics;
    const double support2 = k.support() * k.support();
    const std::size_t nq = walls.x.size();
    for (auto* v : {&walls.rho, &walls.inv_rho, &walls.mass, &walls.p_over_rho2})
        v->resize(nq);
    // In chunks: the wall particles away from the water have no work.
    forChunks(nq, [&](std::size_t begin, std::size_t end) {
        for (std::size_t q = begin; q < end; ++q) {
            const double xw = walls.x[q], yw = walls.y[q];
            double num = 0, den = 0;
            for (std::uint32_t e = pairs.wall_start[q]; e < pairs.wall_start[q + 1]; ++e) {
                const std::size_t f = pairs.fluid_of[e];
                if (s.lost[f])
                    continue;
                const double dx = xw - s.x[f], dy = yw - s.y[f], r2 = dx * dx + dy * dy;
                if (r2 >= support2)
                    continue;
                const double W = k.W(std::sqrt(r2));
                num += wallPressureSummand(pressure[f], s.rho[f], ph.gravity, dy, W);
                den += W;
            }
            const double p = wallPressure(num, den);
            const double rho = densityFromPressure(p, ph);
            walls.rho[q] = rho;
            walls.inv_rho[q] = 1.0 / rho;
            walls.mass[q] = rho * walls.volume[q];
            walls.p_over_rho2[q] = pressureOverDensity2(p, rho);
        }
    });
}

/// The wall particles' share of each fluid particle's pressure and continuity sums: the same
/// pair terms as between fluid particles (momentumPair with pressurePair, continuityPair), with
/// the wall's mass rho_w V_w, at rest. Added to `out`; wallRange does particles [begin, end).
/// A particle's wall pairs (RateEvaluator::WallPairs, in the wall grid's order) are walked like
/// its list in fluidRange: in blocks, the terms of every pair into arrays (vectorised), then the
/// sums in order, where a pair beyond the support adds -0: the result of adding those within it
/// one by one.
template <class Kernel>
SPH_ISA_CLONES void
wallRange(std::size_t begin, std::size_t end, const ParticleSet& s, const Kernel& k,
          double support2, const RateEvaluator::WallPairs& pairs,
          const std::vector<double>& p_over_rho2, const RateEvaluator::WallArrays& walls,
          const std::uint32_t* which, Rates& out) {
    const double* __restrict wx = walls.x.data();
    const double* __restrict wy = walls.y.data();
    const double* __restrict wrho = walls.rho.data();
    const double* __restrict winv = walls.inv_rho.data();
    const double* __restrict wmass = walls.mass.data();
    const double* __restrict wpor2 = walls.p_over_rho2.data();
    double t_ax[kPairBlock], t_ay[kPairBlock], t_div[kPairBlock];
    for (std::size_t at = begin; at < end; ++at) {
        const std::size_t i = which ? which[at] : at;
        if (s.lost[i])
            continue;
        const double xi = s.x[i], yi = s.y[i], ui = s.u[i], vi = s.v[i], rhoi = s.rho[i];
        const double pi_over = p_over_rho2[i];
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
                                     .du = ui,
                                     .dv = vi,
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

/// The boundary forces (boundaryRange) and, when `pairs` is given (the wall pressure on), the
/// wall terms (wallRange) on every fluid particle, in one pass over each thread's range of
/// particles: the range's boundary forces, then its wall terms, added in that order as two
/// passes would add them, with one team of threads instead of two. Returns the closest
/// fluid-boundary distance within r0, squared (infinity if none): a minimum, the same whatever the
/// threads' shares. `near_only`: the pairs hold every boundary particle within r0 of a fluid
/// particle (r0 within their reach), so only the fluid particles that have a pair are visited.
template <BoundaryModel kModel, class Kernel>
double boundaryAndWallForces(const ParticleSet& s, const SolverConfig& cfg,
                             const NeighbourGrid& boundary_grid, bool near_only,
                             const RateEvaluator::WallPairs* pairs,
                             const std::vector<double>& p_over_rho2,
                             const RateEvaluator::WallArrays& walls, Rates& out) {
    const Kernel k(cfg.h());
    const double support2 = k.support() * k.support();
    // Near the walls only: the rest have no boundary particle within r0 nor a wall in their
    // support. One contiguous share of them per thread: they are bunched (the floor's rows are
    // the first particles), so shares of all the fluid would leave one thread most of the work,
    // and equal shares of the near-wall ones are as even as their pair counts. Measured against
    // chunks of 16 to the next free thread (default dam break, 2 threads, 3 runs each): the
    // boundary phase 0.124-0.130 -> 0.091-0.093 s, the run 1.38-1.41 -> 1.36-1.39 s.
    const std::uint32_t* which = near_only && pairs ? pairs->near_fluid.data() : nullptr;
    const std::size_t n = which ? pairs->near_fluid.size() : s.n_fluid;
    return minOverRanges(
        n,
        [&](std::size_t begin, std::size_t end) {
            const double dmin2 =
                boundaryRange<kModel>(begin, end, s, cfg.physics, boundary_grid, which, out);
            if (pairs)
                wallRange(begin, end, s, k, support2, *pairs, p_over_rho2, walls, which, out);
            return dmin2;
        },
        0);
}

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
    // One instantiation per combination: each switched-off term is compiled out.
    withFlags(
        [&]<bool V, bool D, bool E, bool X>() {
            fluidInteractions<Kernel, V, D, E, X>(s, cfg, k, nbrs, p_over_rho2, inv_rho, out);
        },
        terms.viscosity, terms.diffusion, terms.energy, terms.xsph);
}

} // namespace

RateEvaluator::RateEvaluator(const SolverConfig& cfg, const ParticleSet& initial, const Bounds& box)
    : cfg_(cfg), terms_(activeTerms(cfg.physics)), box_(box) {
    rebuildBoundaryGrid(initial);
}

void RateEvaluator::rebuildBoundaryGrid(const ParticleSet& s) {
    // The boundary grid holds the active boundary particles only, indexed into the full arrays.
    std::vector<std::uint8_t> skip(s.size(), 0);
    for (std::size_t i = 0; i < s.size(); ++i)
        skip[i] = i < s.n_fluid || s.lost[i];
    const double cell = std::max(cfg_.physics.r0, 1e-12);
    boundary_grid_.build(s.x.data(), s.y.data(), s.size(), skip.data(), cell, box_);
    boundary_grid_.markOccupied();
    if (terms_.wall_pressure || terms_.shifting) {
        wall_grid_.build(s.x.data(), s.y.data(), s.size(), skip.data(), 2.0 * cfg_.h(), box_);
        wall_grid_.markOccupied();
    }
    // The wall particles' own arrays and pairs serve the wall pressure only (shifting reads the
    // grid).
    wall_pairs_stale_ = true;
    if (terms_.wall_pressure) {
        if (cfg_.physics.kernel == KernelType::CubicSpline)
            wallVolumes<CubicSplineKernel>(s, cfg_, wall_grid_, walls_);
        else
            wallVolumes<WendlandC2Kernel>(s, cfg_, wall_grid_, walls_);
    }
}

/// Wall particles per chunk of the wall pairs' search.
constexpr std::size_t kWallPairChunk = 64;

void RateEvaluator::buildWallPairs(const ParticleSet& s) {
    // Each wall particle's fluid candidates in the fluid grid (cells as wide as the list's
    // reach, so its 3x3 cells hold every fluid particle within reach), kept when within it.
    const NeighbourGrid& grid = fluid_list_.grid();
    const std::uint32_t* sorted = grid.sorted().data();
    // The list's build positions are the current ones: it has just been built.
    const double* gx = fluid_list_.gridX().data();
    const double* gy = fluid_list_.gridY().data();
    const double reach2 = fluid_list_.reach() * fluid_list_.reach();
    WallPairs& wp = wall_pairs_;
    const std::size_t nq = walls_.x.size(), nf = s.n_fluid;
    wp.wall_start.assign(nq + 1, 0);
    // In chunks of wall particles shared among the threads (only those near the water have
    // work), each into its own buffer; then the counts summed into offsets and the buffers
    // joined in order. The result is the same whatever the threads' shares.
    const std::size_t chunks = (nq + kWallPairChunk - 1) / kWallPairChunk;
    if (wall_pair_chunks_.size() < chunks)
        wall_pair_chunks_.resize(chunks);
#pragma omp parallel for schedule(dynamic)
    for (std::ptrdiff_t cc = 0; cc < static_cast<std::ptrdiff_t>(chunks); ++cc) {
        const auto chunk = static_cast<std::size_t>(cc);
        std::vector<std::uint32_t>& buf = wall_pair_chunks_[chunk];
        std::size_t used = 0;
        for (std::size_t q = chunk * kWallPairChunk; q < std::min(nq, (chunk + 1) * kWallPairChunk);
             ++q) {
            const double xw = walls_.x[q], yw = walls_.y[q];
            const std::size_t candidates = grid.candidateCount(xw, yw);
            if (buf.size() < used + candidates + kSearchOverwrite)
                buf.resize(std::max(used + candidates + kSearchOverwrite, 2 * buf.size()));
            // The fluid list's search (no particle is the wall particle itself).
            std::uint32_t* out = buf.data() + used;
            std::size_t c = 0;
            grid.forEachCandidateRun(xw, yw, [&](std::uint32_t b, std::uint32_t e) {
                c = searchRun(xw, yw, std::numeric_limits<std::uint32_t>::max(), gx, gy, sorted, b,
                              e, reach2, out, c);
            });
            used += c;
            wp.wall_start[q + 1] = static_cast<std::uint32_t>(c);
        }
    }
    for (std::size_t q = 0; q < nq; ++q)
        wp.wall_start[q + 1] += wp.wall_start[q];
    wp.fluid_of.resize(wp.wall_start[nq]);
    for (std::size_t chunk = 0; chunk < chunks; ++chunk) {
        const std::size_t first = chunk * kWallPairChunk;
        const std::size_t last = std::min(nq, first + kWallPairChunk);
        std::copy_n(wall_pair_chunks_[chunk].begin(), wp.wall_start[last] - wp.wall_start[first],
                    wp.fluid_of.begin() + wp.wall_start[first]);
    }
    // The same pairs by fluid particle (a counting sort by fluid index, walls taken in order,
    // so each particle's walls are in ascending q); fluid_start is first each list's insertion
    // point, then shifted back to its start.
    wp.fluid_start.assign(nf + 1, 0);
    for (const std::uint32_t f : wp.fluid_of)
        ++wp.fluid_start[f + 1];
    for (std::size_t f = 0; f < nf; ++f)
        wp.fluid_start[f + 1] += wp.fluid_start[f];
    wp.wall_of.resize(wp.fluid_of.size());
    for (std::size_t q = 0; q < nq; ++q)
        for (std::uint32_t e = wp.wall_start[q]; e < wp.wall_start[q + 1]; ++e)
            wp.wall_of[wp.fluid_start[wp.fluid_of[e]]++] = static_cast<std::uint32_t>(q);
    for (std::size_t f = nf; f > 0; --f)
        wp.fluid_start[f] = wp.fluid_start[f - 1];
    wp.fluid_start[0] = 0;
    wp.near_fluid.clear();
    for (std::size_t f = 0; f < nf; ++f)
        if (wp.fluid_start[f + 1] > wp.fluid_start[f])
            wp.near_fluid.push_back(static_cast<std::uint32_t>(f));
    wall_pairs_stale_ = false;
}

void RateEvaluator::restore(const State& st, const ParticleSet& s) {
    rebuildBoundaryGrid(s);
    fluid_list_.restore(st.neighbours, 2.0 * cfg_.h(), kNeighbourSkin * cfg_.h(), box_);
    pressure_ = st.pressure;
}

void RateEvaluator::evaluate(const ParticleSet& s, Rates& out, PhaseTimes* times) {
    const std::size_t nf = s.n_fluid;
    {
        PhaseTimer t(times, PhaseTimes::Neighbours);
        // One byte a particle, summed by vector instructions: cheaper than a parallel loop's
        // start and join even at a million particles.
        const auto lost = static_cast<std::size_t>(
            std::count_if(s.lost.begin(), s.lost.begin() + static_cast<std::ptrdiff_t>(nf),
                          [](std::uint8_t l) { return l != 0; }));
        const bool rebuilt = fluid_list_.update(s.x.data(), s.y.data(), nf, s.lost.data(), lost,
                                                2.0 * cfg_.h(), kNeighbourSkin * cfg_.h(), box_);
        if (terms_.wall_pressure && (rebuilt || wall_pairs_stale_))
            buildWallPairs(s);
    }
    {
        PhaseTimer t(times, PhaseTimes::Pressure);
        pressure_.resize(nf);
        p_over_rho2_.resize(nf);
        inv_rho_.resize(nf);
#pragma omp parallel for schedule(static) if (static_cast <std::ptrdiff_t>(nf) >=                  \
                                              kParallelMinParticles)
        for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(nf); ++ii) {
            const auto i = static_cast<std::size_t>(ii);
            pressure_[i] = pressureFromDensity(s.rho[i], cfg_.physics);
            p_over_rho2_[i] = pressureOverDensity2(pressure_[i], s.rho[i]);
            inv_rho_[i] = 1.0 / s.rho[i];
        }
        if (terms_.wall_pressure) {
            if (cfg_.physics.kernel == KernelType::CubicSpline)
                wallPressures<CubicSplineKernel>(s, cfg_, wall_pairs_, pressure_, walls_);
            else
                wallPressures<WendlandC2Kernel>(s, cfg_, wall_pairs_, pressure_, walls_);
        }
    }
    {
        PhaseTimer t(times, PhaseTimes::FluidForces);
        // Sized (and zeroed) once: the fluid pair loop writes every particle's rates, zero for
        // a lost one, and the other loops add to them. (Zeroing them each time was a serial
        // pass over 24 bytes a particle in every step.)
        if (out.ax.size() != nf || out.de.size() != (terms_.energy ? nf : 0) ||
            out.xu.size() != (terms_.xsph ? nf : 0))
            out.resize(nf, terms_.xsph, terms_.energy);
        if (cfg_.physics.kernel == KernelType::CubicSpline)
            dispatchFluid<CubicSplineKernel>(s, cfg_, terms_, fluid_list_, p_over_rho2_, inv_rho_,
                                             out);
        else
            dispatchFluid<WendlandC2Kernel>(s, cfg_, terms_, fluid_list_, p_over_rho2_, inv_rho_,
                                            out);
    }
    {
        PhaseTimer t(times, PhaseTimes::BoundaryForce);
        double dmin2 = 0;
        // The wall pairs, when made, hold every boundary particle within 2h of a fluid particle.
        const bool near_only = terms_.wall_pressure && cfg_.physics.r0 <= 2.0 * cfg_.h();
        const RateEvaluator::WallPairs* pairs = terms_.wall_pressure ? &wall_pairs_ : nullptr;
        const bool tang_mao = cfg_.physics.boundary == BoundaryModel::TangMao;
        const bool spline = cfg_.physics.kernel == KernelType::CubicSpline;
        if (tang_mao && spline)
            dmin2 = boundaryAndWallForces<BoundaryModel::TangMao, CubicSplineKernel>(
                s, cfg_, boundary_grid_, near_only, pairs, p_over_rho2_, walls_, out);
        else if (tang_mao)
            dmin2 = boundaryAndWallForces<BoundaryModel::TangMao, WendlandC2Kernel>(
                s, cfg_, boundary_grid_, near_only, pairs, p_over_rho2_, walls_, out);
        else if (spline)
            dmin2 = boundaryAndWallForces<BoundaryModel::LennardJones, CubicSplineKernel>(
                s, cfg_, boundary_grid_, near_only, pairs, p_over_rho2_, walls_, out);
        else
            dmin2 = boundaryAndWallForces<BoundaryModel::LennardJones, WendlandC2Kernel>(
                s, cfg_, boundary_grid_, near_only, pairs, p_over_rho2_, walls_, out);
        out.min_boundary_distance = std::sqrt(dmin2);
    }
}

template <class Kernel>
void shepardFilter(ParticleSet& s, const SolverConfig& cfg, const NeighbourList& nbrs,
                   std::vector<double>& out) {
    const Kernel k(cfg.h());
    const double support2 = k.support() * k.support(), w0 = k.W(0.0);
    const auto n = static_cast<std::ptrdiff_t>(s.n_fluid);
    out.resize(s.n_fluid);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        if (s.lost[i]) {
            out[i] = s.rho[i];
            continue;
        }
        // rho_i = sum_j W_ij / sum_j (W_ij / rho_j), self term included (the mass cancels).
        double num = w0, den = w0 / s.rho[i];
        nbrs.forEach(i, [&](std::size_t j) {
            const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
            const double r2 = dx * dx + dy * dy;
            if (r2 >= support2)
                return;
            const double w = k.W(std::sqrt(r2));
            num += w;
            den += w / s.rho[j];
        });
        out[i] = num / den;
    }
    std::copy(out.begin(), out.end(), s.rho.begin());
}

void RateEvaluator::shepard(ParticleSet& s) {
    if (cfg_.physics.kernel == KernelType::CubicSpline)
        shepardFilter<CubicSplineKernel>(s, cfg_, fluid_list_, scratch_);
    else
        shepardFilter<WendlandC2Kernel>(s, cfg_, fluid_list_, scratch_);
}

} // namespace sph
