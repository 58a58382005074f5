#pragma once
// Pure per-pair and per-particle physics terms of Tang & Mao (2001) and of the options beyond it.
// Each is what the unit tests call; the loops of fluid_pairs.cpp and wall_terms.cpp drive them
// (all inline, so the loops compile to the same arithmetic as if written out). Units are SI; "per
// unit mass" forces are accelerations (m/s^2).
#include "sph/kernel.hpp"
#include "sph/params.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace sph {

/// Equation of state. Linear form, eq. (9): p = rho0 c0^2 (rho/rho0 - 1) = c0^2 (rho - rho0).
/// Tait form: p = B ((rho/rho0)^gamma - 1), B = rho0 c0^2 / gamma (same sound speed at rho0).
inline double pressureFromDensity(double rho, const PhysicsParams& p) {
    if (p.eos == EosType::Linear)
        return p.c0 * p.c0 * (rho - p.rho0);
    const double B = p.rho0 * p.c0 * p.c0 / p.tait_gamma;
    return B * (std::pow(rho / p.rho0, p.tait_gamma) - 1.0);
}

/// Inverse of the equation of state (used for the hydrostatic start).
inline double densityFromPressure(double pressure, const PhysicsParams& p) {
    if (p.eos == EosType::Linear)
        return p.rho0 + pressure / (p.c0 * p.c0);
    const double B = p.rho0 * p.c0 * p.c0 / p.tait_gamma;
    return p.rho0 * std::pow(1.0 + pressure / B, 1.0 / p.tait_gamma);
}

/// Smallest distance the boundary forces evaluate at: closer pairs are treated as if at this
/// distance, so the force stays finite (A ((r0/r_min)^n - 1) = 6e6 m/s^2 for the paper's values).
constexpr double kBoundaryGuardRatio = 0.1;

/// Tang & Mao boundary force, eq. (7): f = A ((r0/r)^n - 1) r_hat for r < r0, zero beyond.
/// `d` points from the boundary particle to the fluid particle, |d| = r. Per unit mass (m/s^2).
/// Guard: r is clamped to kBoundaryGuardRatio r0; a pair at exactly r = 0 has no direction and
/// gets no force (the time-step and lost-particle guards catch such states).
inline Eigen::Vector2d tangMaoBoundaryForce(const Eigen::Vector2d& d, double A, double n,
                                            double r0) {
    const double r = d.norm();
    if (r >= r0 || r == 0.0)
        return Eigen::Vector2d::Zero();
    const double re = std::max(r, kBoundaryGuardRatio * r0);
    return (A * (std::pow(r0 / re, n) - 1.0) / r) * d;
}

/// Monaghan's Lennard-Jones boundary force, eq. (6): f = D ((r0/r)^n1 - (r0/r)^n2) r_vec / r^2
/// for r < r0, zero beyond; same guard as above. D in m^2/s^2; result per unit mass (m/s^2).
inline Eigen::Vector2d lennardJonesBoundaryForce(const Eigen::Vector2d& d, double D, double n1,
                                                 double n2, double r0) {
    const double r = d.norm();
    if (r >= r0 || r == 0.0)
        return Eigen::Vector2d::Zero();
    const double re = std::max(r, kBoundaryGuardRatio * r0);
    const double q = r0 / re;
    return (D * (std::pow(q, n1) - std::pow(q, n2)) / (re * r)) * d;
}

/// Stiffness |df/dr| of the active boundary force at distance r (1/s^2): sets the step limit
/// dt <= force_factor / sqrt(stiffness).
inline double boundaryStiffness(double r, const PhysicsParams& p) {
    const double re = std::max(r, kBoundaryGuardRatio * p.r0);
    if (p.boundary == BoundaryModel::TangMao)
        return p.A * p.n * std::pow(p.r0 / re, p.n) / re;
    const double q = p.r0 / re;
    return p.D * std::abs((p.n1 + 1.0) * std::pow(q, p.n1) - (p.n2 + 1.0) * std::pow(q, p.n2)) /
           (re * re);
}

// ---- Fluid-fluid pair terms ---------------------------------------------------------------
// Each returns what one fluid neighbour j adds to a sum over the neighbours of particle i. The
// loop in fluid_pairs.cpp adds them up in a fixed neighbour order and applies the factors every
// pair shares (the particle mass m, rho_i, a coefficient) once per particle, as each comment says.
// The problem is 2D: the particle mass m = rho0 dx^2 is in kg per metre of depth, m / rho is an
// area, W is in 1/m^2 and grad W in 1/m^3. Signs: r_ij = x_i - x_j, u_ij = u_i - u_j.

/// One fluid pair (i, j) as the pair terms see it.
struct FluidPair {
    double dx, dy;       ///< r_ij = x_i - x_j (m)
    double r2;           ///< |r_ij|^2 (m^2)
    double F;            ///< kernel gradient factor (1/m^4): grad_i W_ij = F r_ij
    double du, dv;       ///< u_ij = u_i - u_j (m/s)
    double rho_i, rho_j; ///< kg/m^3
    double inv_rho_j;    ///< 1 / rho_j (m^3/kg), computed once per particle by the loops

    /// u_ij . r_ij (m^2/s): negative while the pair approaches. The same for (j, i).
    double uDotR() const { return du * dx + dv * dy; }
    /// u_ij . grad_i W_ij (1/(m^2 s)). The same for (j, i).
    double uDotGradW() const { return uDotR() * F; }
};

/// The pair (j, i) of the pair (i, j): r_ji = -r_ij, u_ji = -u_ij (exact negations), the
/// densities exchanged; `inv_rho_i` = 1 / rho_i. The pair terms on it are j's terms from i, the
/// same bits as on the pair formed from j's side (F and u_ij . r_ij are the same for both).
inline FluidPair reversedPair(const FluidPair& p, double inv_rho_i) {
    return {.dx = -p.dx,
            .dy = -p.dy,
            .r2 = p.r2,
            .F = p.F,
            .du = -p.du,
            .dv = -p.dv,
            .rho_i = p.rho_j,
            .rho_j = p.rho_i,
            .inv_rho_j = inv_rho_i};
}

/// Kernel gradient factor F = W'(r) / r (1/m^4) of the M4 spline, eq. (4), or the Wendland
/// kernel. W'(r) vanishes linearly at r = 0, so F stays finite as r -> 0; two coinciding
/// particles (r == 0) have no direction and get F = 0, hence no pair force.
template <class Kernel> inline double kernelGradientFactor(const Kernel& kernel, double r) {
    return kernel.gradientFactor(r);
}

/// The kernel's value W(r) (1/m^2) for 0 <= r, as Kernel::W computes it, with each piece
/// computed and the one for r chosen by a select rather than a branch, so that a loop over pairs
/// vectorises: the same bits as Kernel::W (test_wall_terms checks them over the support).
template <class Kernel> inline double kernelValueBranchFree(const Kernel& k, double r) {
    const double q = r * k.inv_h;
    if constexpr (Kernel::type == KernelType::CubicSpline) {
        const double inner = k.sigma * (1.0 - Kernel::kA * q * q + Kernel::kB * q * q * q);
        const double t = Kernel::kSupport - q;
        const double outer = k.sigma * Kernel::kC * t * t * t;
        const double beyond_knot = q < Kernel::kSupport ? outer : 0.0;
        return q < Kernel::kKnot ? inner : beyond_knot;
    } else {
        const double t = 1.0 - Kernel::kInvSupport * q;
        const double w = k.sigma * t * t * t * t * (Kernel::kSlope * q + 1.0);
        return q >= Kernel::kSupport ? 0.0 : w;
    }
}

/// Continuity, eq. (1), evaluated as drho_i/dt = rho_i m sum_j u_ij . grad_i W_ij / rho_j (each
/// neighbour by its volume m / rho_j, as DualSPHysics does). The summand u_ij . grad_i W_ij /
/// rho_j (m/(kg s)); the loop multiplies the sum by m rho_i, giving kg/m^3/s. Positive (density
/// rising) for an approaching pair, since F < 0.
inline double continuityPair(const FluidPair& p) {
    return p.uDotGradW() * p.inv_rho_j;
}

/// One particle's half of the pressure coefficient: P / rho^2 (m^5/(kg s^2)). Computed once per
/// particle in the pressure phase.
inline double pressureOverDensity2(double pressure, double rho) {
    return pressure / (rho * rho);
}

/// Pressure coefficient of the momentum equation, eq. (2) in the form of eq. (8):
/// P_i/rho_i^2 + P_j/rho_j^2 (m^5/(kg s^2)) from each particle's pressureOverDensity2.
/// Symmetric in i and j, which makes the pair forces equal and opposite (momentumPair).
inline double pressurePair(double p_over_rho2_i, double p_over_rho2_j) {
    return p_over_rho2_i + p_over_rho2_j;
}

/// Artificial viscosity Pi_ij of Monaghan (1992), the term added to the pressure coefficient
/// (m^5/(kg s^2)): (-alpha c mu + beta mu^2) / rho_bar with mu = h vr / (r2 + 0.01 h^2) (m/s).
/// Nonzero only for approaching pairs (v_ij . r_ij < 0). `vr` = v_ij . r_ij (m^2/s),
/// `r2` = |r_ij|^2 (m^2), `h` (m), `c` = mean sound speed (m/s), `rho_bar` = (rho_i + rho_j)/2.
/// Branch-free (a select, not a jump) and with one division: mu / rho_bar is formed first.
inline double artificialViscosity(double vr, double r2, double h, double c, double rho_bar,
                                  double alpha, double beta) {
    const double approach = vr < 0.0 ? vr : 0.0;
    const double mu_over_rho = h * approach / ((r2 + 0.01 * h * h) * rho_bar);
    return mu_over_rho * (-alpha * c + beta * (mu_over_rho * rho_bar));
}

/// The same for a pair, with rho_bar = (rho_i + rho_j) / 2. Symmetric in i and j.
inline double artificialViscosity(const FluidPair& p, double h, double c, double alpha,
                                  double beta) {
    return artificialViscosity(p.uDotR(), p.r2, h, c, 0.5 * (p.rho_i + p.rho_j), alpha, beta);
}

/// Momentum, eq. (2) in the form of eq. (8), fluid part: the summand -coef grad_i W_ij
/// (m^2/(kg s^2)) of a_i = m sum_j (...), with coef = pressurePair (+ artificialViscosity)
/// (m^5/(kg s^2)); the loop multiplies the sum by m, giving m/s^2. With the same coef (it is
/// symmetric) and equal masses, the term on j from i is exactly minus the term on i from j.
inline Eigen::Vector2d momentumPair(const FluidPair& p, double coef) {
    const double c = coef * p.F;
    return Eigen::Vector2d(-c * p.dx, -c * p.dy);
}

/// Energy, eq. (3), viscous heating: the summand Pi_ij u_ij . grad_i W_ij / 2 (m^3/(kg s^3));
/// the loop multiplies the sum by m and adds the pressure work (P_i/rho_i^2) rho_i m
/// sum_j u_ij . grad_i W_ij / rho_j, giving J/(kg s). Zero with Pi_ij (separating pairs).
inline double energyPair(const FluidPair& p, double pi_ij) {
    return 0.5 * pi_ij * p.uDotGradW();
}

/// Density gradient of the hydrostatic state, rho0 g / c0^2 (kg/m^4, linearised EOS), that
/// density diffusion leaves alone; zero when `delta_hydrostatic` is off (plain delta-SPH).
inline double hydrostaticDensityGradient(const PhysicsParams& p) {
    return p.delta_hydrostatic ? p.rho0 * p.gravity / (p.c0 * p.c0) : 0.0;
}

/// Density diffusion: the delta-SPH term of Molteni & Colagrossi (2009),
/// delta h c0 sum_j psi_ij . grad_i W_ij m / rho_j with psi_ij = 2 (rho_j - rho_i) r_ji / r^2,
/// with the hydrostatic part of rho_j - rho_i removed (Antuono et al.; DualSPHysics):
/// rho_j - rho_i - G (y_i - y_j), G = hydrostaticDensityGradient. Since r_ji . r_ij = -r^2 the
/// summand is -2 (rho_j - rho_i - G (y_i - y_j)) F / rho_j (1/m^4); the loop multiplies the sum
/// by delta h c0 m, giving kg/m^3/s. Zero for a pair in hydrostatic balance.
inline double densityDiffusionPair(const FluidPair& p, double hydrostatic_gradient) {
    const double drho_dynamic = (p.rho_j - p.rho_i) - hydrostatic_gradient * p.dy;
    return -2.0 * drho_dynamic * p.F * p.inv_rho_j;
}

/// XSPH velocity correction of Monaghan (1989): the summand (u_j - u_i) W_ij / rho_bar_ij
/// (m^2/(kg s)), rho_bar_ij = (rho_i + rho_j) / 2, `W` = W_ij (1/m^2); the loop multiplies the
/// sum by epsilon m, giving m/s. Particles then move with u_i plus that correction.
inline Eigen::Vector2d xsphPair(const FluidPair& p, double W) {
    const double w = W / (0.5 * (p.rho_i + p.rho_j));
    return Eigen::Vector2d(-p.du * w, -p.dv * w);
}

// ---- Wall particles in the fluid sums (physics.wall_model = "adami") ---------------------------
// Adami, Hu & Adams (2012), J. Comput. Phys. 231, 7057: a wall particle w within the kernel
// support of fluid particle i takes part in i's pressure and continuity sums with a pressure
// extrapolated from the fluid around it and the density of that pressure (EOS), so that the
// fluid next to a wall sees a whole kernel; eq. (7) stays as the no-penetration force. The wall
// is free-slip (no viscosity with the wall); a moving wall's particles carry its velocity u_w
// (the continuity term takes u_i - u_w) and acceleration a_w (movingWallPressureSummand).

/// One fluid neighbour f's summand of the wall pressure's numerator,
/// p_w = sum_f (p_f + rho_f g . r_wf) W_wf / sum_f W_wf (Pa/m^2), with g the gravity vector
/// (0, -gravity) and r_wf = x_w - x_f; `W` = W_wf (1/m^2). Below the fluid (r_wf_y < 0) the
/// hydrostatic part raises p_w above p_f by rho_f gravity |dy|.
inline double wallPressureSummand(double p_f, double rho_f, double gravity, double r_wf_y,
                                  double W) {
    return (p_f - rho_f * gravity * r_wf_y) * W;
}

/// The same for a moving wall particle (Adami et al. 2012, eq. 27 with the wall's acceleration):
/// (p_f + rho_f (g - a_w) . r_wf) W, with `gx`, `gy` the components of g - a_w (m/s^2) and
/// r_wf = (rx, ry) = x_w - x_f (m). At a_w = 0, wallPressureSummand's value (to rounding).
inline double movingWallPressureSummand(double p_f, double rho_f, double gx, double gy, double rx,
                                        double ry, double W) {
    return (p_f + rho_f * (gx * rx + gy * ry)) * W;
}

/// The wall pressure from the sums (Pa): num / den, clamped at zero (a wall pushes, it never
/// pulls fluid onto itself), zero for a wall particle with no fluid in its support (den = 0).
inline double wallPressure(double num, double den) {
    return den > 0.0 ? std::max(0.0, num / den) : 0.0;
}

/// Volume a wall particle stands for (m^2): the fluid spacing times its spacing along the wall
/// for a particle line (a layer one fluid spacing thick: with h = 1.3 dx that completes the
/// first fluid column's kernel to 99 %), and 1 / sum_k W_wk over the wall particles around it
/// where they are denser than that (a filled obstacle, corners). `wall_number_density` =
/// sum_k W_wk, self included (1/m^2).
inline double wallVolume(double dx, double spacing, double wall_number_density) {
    const double layer = dx * spacing;
    return wall_number_density > 0.0 ? std::min(layer, 1.0 / wall_number_density) : layer;
}

} // namespace sph
