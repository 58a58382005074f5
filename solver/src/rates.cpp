#include "sph/rates.hpp"

#include "sph/physics.hpp"

#include <chrono>
#include <limits>

namespace sph {
namespace {

using Clock = std::chrono::steady_clock;

class PhaseTimer {
public:
    PhaseTimer(PhaseTimes* t, PhaseTimes::Phase p) : t_(t), p_(p), start_(Clock::now()) {}
    ~PhaseTimer() {
        if (t_)
            t_->seconds[p_] += std::chrono::duration<double>(Clock::now() - start_).count();
    }
    PhaseTimer(const PhaseTimer&) = delete;
    PhaseTimer& operator=(const PhaseTimer&) = delete;

private:
    PhaseTimes* t_;
    PhaseTimes::Phase p_;
    Clock::time_point start_;
};

/// Fluid-fluid pair sums for particle i, gathered over its neighbours: continuity (eq. 1),
/// pressure (first sum of eq. 8), artificial viscosity, density diffusion, energy (eq. 3).
/// Template flags compile switched-off terms away entirely.
template <class Kernel, bool kViscosity, bool kDiffusion, bool kEnergy, bool kXsph>
void fluidInteractions(const ParticleSet& s, const SolverConfig& cfg, const Kernel& kernel,
                       const NeighbourList& nbrs, const std::vector<double>& pressure, Rates& out) {
    const PhysicsParams& ph = cfg.physics;
    const double m = cfg.mass();
    const double h = cfg.h();
    const double support2 = kernel.support() * kernel.support();
    const double diffusion_coef = ph.delta * h * ph.c0;
    // Hydrostatic density difference per metre of height (linearised EOS): rho0 g / c0^2.
    const double hydro_grad = ph.delta_hydrostatic ? ph.rho0 * ph.gravity / (ph.c0 * ph.c0) : 0.0;
    const auto n = static_cast<std::ptrdiff_t>(s.n_fluid);

#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        if (s.lost[i])
            continue;
        const double xi = s.x[i], yi = s.y[i], ui = s.u[i], vi = s.v[i];
        const double rhoi = s.rho[i];
        const double pi_over = pressure[i] / (rhoi * rhoi);
        double ax = 0, ay = 0, div = 0, diff = 0, visc_heat = 0, xs_u = 0, xs_v = 0;
        nbrs.forEach(i, [&](std::size_t j) {
            const double dx = xi - s.x[j], dy = yi - s.y[j];
            const double r2 = dx * dx + dy * dy;
            if (r2 >= support2)
                return;
            const double r = std::sqrt(r2);
            // grad W = f * (dx, dy). dW/dr vanishes linearly at r = 0, so f stays finite as
            // r -> 0; two coinciding particles (r == 0) have no direction and no force.
            const double f = r > 0.0 ? kernel.dWdr(r) / r : 0.0;
            const double rhoj = s.rho[j];
            const double du = ui - s.u[j], dv = vi - s.v[j];
            const double vgrad = (du * dx + dv * dy) * f; // (u_i - u_j) . grad W
            div += vgrad / rhoj;
            double coef = pi_over + pressure[j] / (rhoj * rhoj);
            if constexpr (kViscosity) {
                const double pij = artificialViscosity(du * dx + dv * dy, r2, h, ph.c0,
                                                       0.5 * (rhoi + rhoj), ph.alpha, ph.beta);
                coef += pij;
                if constexpr (kEnergy)
                    visc_heat += 0.5 * pij * vgrad;
            }
            ax -= coef * f * dx;
            ay -= coef * f * dy;
            if constexpr (kXsph) {
                // XSPH: sum_j m_j / rho_bar_ij (u_j - u_i) W_ij (times epsilon and m below).
                const double w = kernel.W(r) / (0.5 * (rhoi + rhoj));
                xs_u -= du * w;
                xs_v -= dv * w;
            }
            if constexpr (kDiffusion) {
                // psi_ij . grad W with psi_ij = 2 (rho_j - rho_i - hydrostatic part) r_ji / r^2.
                const double drho_dyn = (rhoj - rhoi) - hydro_grad * dy;
                diff += -2.0 * drho_dyn * f / rhoj;
            }
        });
        out.ax[i] = m * ax;
        out.ay[i] = m * ay - ph.gravity;
        double drho = rhoi * m * div;
        if constexpr (kDiffusion)
            drho += diffusion_coef * m * diff;
        out.drho[i] = drho;
        if constexpr (kEnergy)
            out.de[i] = m * (pi_over * rhoi * div + visc_heat);
        if constexpr (kXsph) {
            out.xu[i] = ph.xsph * m * xs_u;
            out.xv[i] = ph.xsph * m * xs_v;
        }
    }
}

/// Boundary sum of eq. (8): the repulsive force of every boundary particle within r0.
template <BoundaryModel kModel>
void boundaryForces(const ParticleSet& s, const PhysicsParams& ph, const NeighbourGrid& grid,
                    Rates& out, std::vector<double>& min_dist) {
    const double r0 = ph.r0, r02 = r0 * r0;
    const auto n = static_cast<std::ptrdiff_t>(s.n_fluid);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        double dmin2 = std::numeric_limits<double>::infinity();
        if (!s.lost[i]) {
            const double xi = s.x[i], yi = s.y[i];
            Eigen::Vector2d f = Eigen::Vector2d::Zero();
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
        min_dist[i] = dmin2;
    }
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
void dispatchFluid(const ParticleSet& s, const SolverConfig& cfg, const NeighbourList& grid,
                   const std::vector<double>& p, Rates& out) {
    const Kernel k(cfg.h());
    const bool visc = cfg.physics.alpha > 0.0 || cfg.physics.beta > 0.0;
    const bool diff = cfg.physics.delta > 0.0;
    const bool energy = cfg.physics.energy;
    const bool xsph = cfg.physics.xsph > 0.0;
    // One instantiation per combination: each switched-off term is compiled out.
    withFlags(
        [&]<bool V, bool D, bool E, bool X>() {
            fluidInteractions<Kernel, V, D, E, X>(s, cfg, k, grid, p, out);
        },
        visc, diff, energy, xsph);
}

} // namespace

RateEvaluator::RateEvaluator(const SolverConfig& cfg, const ParticleSet& initial, const Bounds& box)
    : cfg_(cfg), box_(box) {
    rebuildBoundaryGrid(initial);
}

void RateEvaluator::rebuildBoundaryGrid(const ParticleSet& s) {
    // The boundary grid holds the active boundary particles only, indexed into the full arrays.
    std::vector<std::uint8_t> skip(s.size(), 0);
    for (std::size_t i = 0; i < s.size(); ++i)
        skip[i] = i < s.n_fluid || s.lost[i];
    const double cell = std::max(cfg_.physics.r0, 1e-12);
    boundary_grid_.build(s.x.data(), s.y.data(), s.size(), skip.data(), cell, box_);
}

void RateEvaluator::evaluate(const ParticleSet& s, Rates& out, PhaseTimes* times) {
    const std::size_t nf = s.n_fluid;
    out.resize(nf, cfg_.physics.xsph > 0.0);
    {
        PhaseTimer t(times, PhaseTimes::Neighbours);
        std::size_t lost = 0;
        for (std::size_t i = 0; i < nf; ++i)
            lost += s.lost[i];
        fluid_list_.update(s.x.data(), s.y.data(), nf, s.lost.data(), lost, 2.0 * cfg_.h(),
                           kNeighbourSkin * cfg_.h(), box_);
    }
    {
        PhaseTimer t(times, PhaseTimes::Pressure);
        pressure_.resize(nf);
        for (std::size_t i = 0; i < nf; ++i)
            pressure_[i] = pressureFromDensity(s.rho[i], cfg_.physics);
    }
    {
        PhaseTimer t(times, PhaseTimes::FluidForces);
        if (cfg_.physics.kernel == KernelType::CubicSpline)
            dispatchFluid<CubicSplineKernel>(s, cfg_, fluid_list_, pressure_, out);
        else
            dispatchFluid<WendlandC2Kernel>(s, cfg_, fluid_list_, pressure_, out);
    }
    {
        PhaseTimer t(times, PhaseTimes::BoundaryForce);
        min_dist_.resize(nf);
        if (cfg_.physics.boundary == BoundaryModel::TangMao)
            boundaryForces<BoundaryModel::TangMao>(s, cfg_.physics, boundary_grid_, out, min_dist_);
        else
            boundaryForces<BoundaryModel::LennardJones>(s, cfg_.physics, boundary_grid_, out,
                                                        min_dist_);
        double dmin2 = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < nf; ++i)
            dmin2 = std::min(dmin2, min_dist_[i]);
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
