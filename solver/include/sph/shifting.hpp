#pragma once
// Particle shifting (physics.shifting = "delta_plus"), the form of Sun, Colagrossi, Marrone &
// Zhang (2017), "The delta-plus-SPH model: simple procedures for a further improvement of the
// SPH scheme", CMAME 315: after each step every fluid particle is moved a little down the
// gradient of the particle concentration, which evens out the lattice (clumps and voids are
// what make the pressure speckled), with the free-surface treatment that keeps the surface
// from dispersing:
//
//   delta r_i = -Ma (2h) c0 dt sum_j [1 + R (W_ij / W(dx))^n] grad_i W_ij V_j
//
// over fluid neighbours (V_j = m / rho_j) and the active wall particles (V_w = wallVolume, the
// layer a wall particle stands for, so the concentration is complete at a wall and a wall is not
// mistaken for a free surface). R = 0.2, n = 4 is Monaghan's (2000) anti-clumping term. By
// lambda_i, the smallest eigenvalue of the renormalisation matrix L_i^-1 = -sum_j F r_ij r_ij^T V_j
// (1 in a full kernel, about 0.5 on a straight free surface, small on a splash):
//   lambda_i >= 0.75: the whole shift;
//   0.4 <= lambda_i < 0.75 (the surface layer): its tangential part, (I - n n^T) delta r_i, with
//   n_i the direction of grad lambda_i = sum_j (lambda_j - lambda_i) L_i grad_i W_ij V_j;
//   lambda_i < 0.4 (the surface row itself, splashes): no shift.
// The shift is limited to half the reference flow's travel in the step, Ma c0 dt / 2 (see
// kShiftLimit). Density and velocity are not corrected for the move (no Taylor term), as in
// delta-plus SPH: the shift is small and the density diffusion smooths what it leaves.
// Boundary particles never move.
#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_list.hpp"
#include "sph/params.hpp"
#include "sph/particles.hpp"

#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace sph {

/// Anti-clumping weight of Sun et al. (2017): 1 + R (W_ij / W(dx))^n with R = 0.2, n = 4.
inline constexpr double kShiftingR = 0.2;
/// lambda below which a particle is on the free surface (or a splash) and is not shifted.
inline constexpr double kSurfaceLambda = 0.4;
/// lambda below which a particle is in the surface layer and keeps the tangential shift only.
inline constexpr double kInteriorLambda = 0.75;
/// Largest shift per step, as a fraction of the reference flow's travel Ma c0 dt: the shift
/// velocity stays below half the flow speed it regularises, so shifting never outruns the
/// advection. It binds only where the concentration gradient exceeds 0.25 / h (strongly
/// disordered particles); in the bulk the shift is far below it.
inline constexpr double kShiftLimit = 0.5;

/// A neighbour's summand of the shifting gradient, [1 + R (W_ij / W(dx))^4] F V_j (1/m^3),
/// to be multiplied by r_ij: W = W_ij, w_dx = W(dx) (1/m^2), F the kernel gradient factor
/// (1/m^4), V the neighbour's volume (m^2).
inline double shiftingSummand(double W, double w_dx, double F, double V) {
    const double q = W / w_dx, q2 = q * q;
    return (1.0 + kShiftingR * q2 * q2) * F * V;
}

/// Smallest eigenvalue of the symmetric 2x2 matrix [[a, b], [b, c]].
inline double minEigenvalue(double a, double b, double c) {
    const double mean = 0.5 * (a + c), half = 0.5 * (a - c);
    return mean - std::sqrt(half * half + b * b);
}

/// The shift of one particle (m) from its gradient sum g = sum_j [..] F r_ij V_j (1/m),
/// the scale s = Ma (2h) c0 dt (m^2), lambda and the surface normal n (unit, or zero when it has
/// none), limited to `limit` (m): the free-surface rule of the header comment.
inline Eigen::Vector2d shiftDisplacement(const Eigen::Vector2d& g, double s, double lambda,
                                         const Eigen::Vector2d& n, double limit) {
    if (lambda < kSurfaceLambda)
        return Eigen::Vector2d::Zero();
    Eigen::Vector2d d = -s * g;
    if (lambda < kInteriorLambda)
        d -= n * n.dot(d);
    const double len = d.norm();
    if (len > limit)
        d *= limit / len;
    return d;
}

/// The shifting pass: its own sums over the fluid neighbour list of the last rate evaluation
/// (valid for the positions at the end of a step) and over the wall particles, then the move.
/// Every loop writes only its own particle and reads its neighbours in list order, so the
/// result is the same for any thread count.
class Shifter {
public:
    explicit Shifter(const SolverConfig& cfg) : cfg_(cfg) {}

    /// Shifts the active fluid particles of `s` for a step of `dt`. `nbrs` is the fluid list
    /// valid at the current positions; `wall_grid` holds the active boundary particles (cell =
    /// 2h) and `wall_volume` their volumes (indexed by boundary particle - n_fluid). The
    /// neighbour list sees the move at its next update (it measures displacements from its
    /// build).
    void apply(ParticleSet& s, double dt, const NeighbourList& nbrs, const NeighbourGrid& wall_grid,
               const std::vector<double>& wall_volume);

    /// The last pass's per-particle results (for tests and diagnostics): lambda and the
    /// displacement applied (m).
    const std::vector<double>& lambda() const { return lambda_; }
    const std::vector<double>& shiftX() const { return dx_; }
    const std::vector<double>& shiftY() const { return dy_; }
    /// The gradient sum g of the last pass (1/m): the shift before the surface rule and the
    /// limit is -Ma (2h) c0 dt g.
    const std::vector<double>& gradientX() const { return gx_; }
    const std::vector<double>& gradientY() const { return gy_; }

private:
    SolverConfig cfg_;
    std::vector<double> volume_, lambda_, gx_, gy_, linv_[3], dx_, dy_;
};

} // namespace sph
