#pragma once
// Pure per-pair and per-particle physics terms. Each is what the unit tests call; the loops in
// rates.cpp drive them. Units are SI; "per unit mass" forces are accelerations (m/s^2).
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

/// Monaghan's artificial viscosity Pi_ij (m^2/s^2 per (kg/m^3)... i.e. the term added to
/// P_i/rho_i^2 + P_j/rho_j^2). Nonzero only for approaching pairs (v_ij . r_ij < 0).
/// `vr` = v_ij . r_ij, `r2` = |r_ij|^2, `rho_bar` = (rho_i + rho_j)/2, `c` = mean sound speed.
inline double artificialViscosity(double vr, double r2, double h, double c, double rho_bar,
                                  double alpha, double beta) {
    if (vr >= 0.0)
        return 0.0;
    const double mu = h * vr / (r2 + 0.01 * h * h);
    return (-alpha * c * mu + beta * mu * mu) / rho_bar;
}

} // namespace sph
