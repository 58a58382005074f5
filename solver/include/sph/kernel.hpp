#pragma once
// Smoothing kernels in 2D, both with compact support 2h. Each is a small value type holding the
// precomputed normalisation so the inner loop does no divisions beyond 1/r. W and dWdr follow
// the textbook pieces; gradientFactor, W'(r)/r, is the branch-free form the pair loops use
// (test_kernel compares it with dWdr(r) / r).
#include <algorithm>
#include <cmath>
#include <numbers>

namespace sph {

/// M4 cubic spline, eq. (4) of the paper: w(q) = 1 - 3q^2/2 + 3q^3/4 (q < 1), (2-q)^3/4 (q < 2),
/// with the 2D normalisation sigma = 10 / (7 pi h^2) that the paper leaves out. Units: 1/m^2.
struct CubicSplineKernel {
    double h, inv_h, sigma;
    explicit CubicSplineKernel(double h_)
        : h(h_), inv_h(1.0 / h_), sigma(10.0 / (7.0 * std::numbers::pi * h_ * h_)) {}
    double support() const { return 2.0 * h; }
    double W(double r) const {
        const double q = r * inv_h;
        if (q < 1.0)
            return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
        if (q < 2.0) {
            const double t = 2.0 - q;
            return sigma * 0.25 * t * t * t;
        }
        return 0.0;
    }
    /// dW/dr (1/m^3); the gradient is dWdr(r) * (x_i - x_j) / r.
    double dWdr(double r) const {
        const double q = r * inv_h;
        if (q < 1.0)
            return sigma * inv_h * (-3.0 * q + 2.25 * q * q);
        if (q < 2.0) {
            const double t = 2.0 - q;
            return -sigma * inv_h * 0.75 * t * t;
        }
        return 0.0;
    }
    /// Gradient factor F = W'(r) / r (1/m^4), grad_i W_ij = F r_ij, without branches for the
    /// pair loop: with t = max(2 - q, 0) and a = max(1 - q, 0), W'(r) = sigma/h (3 a^2 -
    /// 0.75 t^2) covers both pieces and vanishes beyond the support. F is 0 at r = 0 (no
    /// direction; the limit would be -3 sigma / h^2).
    double gradientFactor(double r) const {
        const double q = r * inv_h;
        const double t = std::max(2.0 - q, 0.0), a = std::max(1.0 - q, 0.0);
        const double f = sigma * inv_h * (3.0 * a * a - 0.75 * t * t) / r;
        return r > 0.0 ? f : 0.0;
    }
};

/// Wendland C2 in 2D with support 2h: W = 7/(4 pi h^2) (1 - q/2)^4 (2q + 1). Free of the pairing
/// instability of the cubic spline; an option beyond the paper.
struct WendlandC2Kernel {
    double h, inv_h, sigma;
    explicit WendlandC2Kernel(double h_)
        : h(h_), inv_h(1.0 / h_), sigma(7.0 / (4.0 * std::numbers::pi * h_ * h_)) {}
    double support() const { return 2.0 * h; }
    double W(double r) const {
        const double q = r * inv_h;
        if (q >= 2.0)
            return 0.0;
        const double t = 1.0 - 0.5 * q;
        return sigma * t * t * t * t * (2.0 * q + 1.0);
    }
    double dWdr(double r) const {
        const double q = r * inv_h;
        if (q >= 2.0)
            return 0.0;
        const double t = 1.0 - 0.5 * q;
        return -5.0 * sigma * inv_h * q * t * t * t;
    }
    /// F = W'(r) / r = -5 sigma / h^2 t^3 (1/m^4), t = max(1 - q/2, 0): no division, no
    /// branch, 0 beyond the support; 0 at r = 0 as for the spline (no direction).
    double gradientFactor(double r) const {
        const double t = std::max(1.0 - 0.5 * r * inv_h, 0.0);
        return r > 0.0 ? -5.0 * sigma * inv_h * inv_h * t * t * t : 0.0;
    }
};

enum class KernelType { CubicSpline, WendlandC2 };

} // namespace sph
