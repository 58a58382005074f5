#include "sph/shifting.hpp"

#include "sph/kernel.hpp"
#include "sph/parallel.hpp"
#include "sph/physics.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace sph {
namespace {

/// The per-particle sums of the shifting pass, gathered over the fluid neighbours in list order,
/// and whether a wall particle is within the kernel's support (`near_wall`): the renormalisation
/// matrix L^-1 = [[a, b], [b, c]] = -sum_j F r_ij r_ij^T V_j, its smallest eigenvalue lambda, and
/// the shifting gradient g = sum_j [1 + R (W_ij / W(dx))^4] F r_ij V_j.
template <class Kernel>
void shiftingSums(const ParticleSet& s, const SolverConfig& cfg, const NeighbourList::Full& nbrs,
                  const NeighbourGrid& wall_grid, const std::vector<double>& volume,
                  std::vector<std::uint8_t>& near_wall, std::vector<double>& lambda,
                  std::vector<double> (&linv)[3], std::vector<double>& gx,
                  std::vector<double>& gy) {
    const Kernel k(cfg.h());
    const double support2 = k.support() * k.support(), w_dx = k.W(cfg.dx);
    const std::size_t nf = s.n_fluid;
    const auto n = static_cast<std::ptrdiff_t>(nf);
#pragma omp parallel for schedule(dynamic, 128)
    for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        double a = 0, b = 0, c = 0, sx = 0, sy = 0;
        bool wall = false;
        if (!s.lost[i]) {
            const double xi = s.x[i], yi = s.y[i];
            nbrs.forEach(i, [&](std::size_t j) {
                const double dx = xi - s.x[j], dy = yi - s.y[j], r2 = dx * dx + dy * dy;
                if (r2 >= support2 || r2 == 0.0)
                    return;
                const double r = std::sqrt(r2), V = volume[j];
                const double F = kernelGradientFactor(k, r);
                a -= V * F * dx * dx;
                b -= V * F * dx * dy;
                c -= V * F * dy * dy;
                const double w = shiftingSummand(k.W(r), w_dx, F, V);
                sx += w * dx;
                sy += w * dy;
            });
            wall_grid.forEachCandidate(xi, yi, [&](std::size_t w) {
                const double dx = xi - s.x[w], dy = yi - s.y[w];
                wall = wall || dx * dx + dy * dy < support2;
            });
        }
        near_wall[i] = wall;
        linv[0][i] = a;
        linv[1][i] = b;
        linv[2][i] = c;
        lambda[i] = minEigenvalue(a, b, c);
        gx[i] = sx;
        gy[i] = sy;
    }
}

/// Each particle's shift from its sums: whether it is in the surface layer (its lambda or a
/// neighbour's below kInteriorLambda) and there the surface normal from grad lambda
/// (renormalised by L_i), then the free-surface rule and the limit (shiftDisplacement).
template <class Kernel>
void shiftingDisplacements(const ParticleSet& s, const SolverConfig& cfg, double dt,
                           const NeighbourList::Full& nbrs, const std::vector<double>& volume,
                           const std::vector<std::uint8_t>& near_wall,
                           const std::vector<double>& lambda, const std::vector<double> (&linv)[3],
                           const std::vector<double>& gx, const std::vector<double>& gy,
                           std::vector<double>& out_x, std::vector<double>& out_y) {
    const Kernel k(cfg.h());
    const PhysicsParams& ph = cfg.physics;
    const double support2 = k.support() * k.support();
    const double scale = ph.shifting_mach * 2.0 * cfg.h() * ph.c0 * dt;
    const double limit = kShiftLimit * ph.shifting_mach * ph.c0 * dt;
    const auto n = static_cast<std::ptrdiff_t>(s.n_fluid);
#pragma omp parallel for schedule(dynamic, 128)
    for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        out_x[i] = out_y[i] = 0.0;
        const double li = lambda[i];
        if (s.lost[i] || li < kSurfaceLambda || near_wall[i])
            continue;
        // The surface layer: lambda_i below kInteriorLambda, or a neighbour's (the particle's
        // kernel reaches into the layer, so it is truncated too and its gradient has a normal
        // part that is the surface's, not the lattice's). There the normal is grad lambda.
        double lambda_min = li;
        nbrs.forEach(i, [&](std::size_t j) {
            const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
            if (dx * dx + dy * dy < support2)
                lambda_min = std::min(lambda_min, lambda[j]);
        });
        const bool layer = lambda_min < kInteriorLambda;
        Eigen::Vector2d normal = Eigen::Vector2d::Zero();
        if (layer) {
            double nx = 0, ny = 0;
            nbrs.forEach(i, [&](std::size_t j) {
                const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], r2 = dx * dx + dy * dy;
                if (r2 >= support2)
                    return;
                const double f =
                    (lambda[j] - li) * kernelGradientFactor(k, std::sqrt(r2)) * volume[j];
                nx += f * dx;
                ny += f * dy;
            });
            // Renormalised by L_i = (L_i^-1)^-1 where that is invertible (the direction is all
            // that is used).
            const double a = linv[0][i], b = linv[1][i], c = linv[2][i], det = a * c - b * b;
            if (det > 1e-12 * (a * a + c * c)) {
                const double rx = (c * nx - b * ny) / det, ry = (a * ny - b * nx) / det;
                nx = rx;
                ny = ry;
            }
            const double len = std::hypot(nx, ny);
            if (len > 0.0)
                normal = Eigen::Vector2d(nx / len, ny / len);
        }
        const Eigen::Vector2d d =
            shiftDisplacement(Eigen::Vector2d(gx[i], gy[i]), scale, li, layer, normal, limit);
        out_x[i] = d.x();
        out_y[i] = d.y();
    }
}

} // namespace

void Shifter::apply(ParticleSet& s, double dt, const NeighbourList& nbrs,
                    const NeighbourGrid& wall_grid) {
    const std::size_t nf = s.n_fluid;
    near_wall_.resize(nf);
    for (auto* v : {&volume_, &lambda_, &gx_, &gy_, &linv_[0], &linv_[1], &linv_[2], &dx_, &dy_})
        v->resize(nf);
    const double m = cfg_.mass();
    const auto n = static_cast<std::ptrdiff_t>(nf);
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
    for (std::ptrdiff_t ii = 0; ii < n; ++ii)
        volume_[static_cast<std::size_t>(ii)] = m / s.rho[static_cast<std::size_t>(ii)];
    const NeighbourList::Full& full = nbrs.full(); // before the parallel loops
    if (cfg_.physics.kernel == KernelType::CubicSpline) {
        shiftingSums<CubicSplineKernel>(s, cfg_, full, wall_grid, volume_, near_wall_, lambda_,
                                        linv_, gx_, gy_);
        shiftingDisplacements<CubicSplineKernel>(s, cfg_, dt, full, volume_, near_wall_, lambda_,
                                                 linv_, gx_, gy_, dx_, dy_);
    } else {
        shiftingSums<WendlandC2Kernel>(s, cfg_, full, wall_grid, volume_, near_wall_, lambda_,
                                       linv_, gx_, gy_);
        shiftingDisplacements<WendlandC2Kernel>(s, cfg_, dt, full, volume_, near_wall_, lambda_,
                                                linv_, gx_, gy_, dx_, dy_);
    }
    // The move, after every shift is known (the sums read the neighbours' old positions).
#pragma omp parallel for schedule(static) if (n >= kParallelMinParticles)
    for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        s.x[i] += dx_[i];
        s.y[i] += dy_[i];
    }
}

} // namespace sph
