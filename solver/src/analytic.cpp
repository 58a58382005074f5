#include "sph/analytic.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace sph::analytic {
namespace {

[[noreturn]] void fail(const char* function, const char* argument, const char* requirement,
                       double value) {
    std::ostringstream msg;
    msg.precision(17);
    msg << function << ": argument " << argument << " " << requirement << " (got " << value << ")";
    throw std::invalid_argument(msg.str());
}

void checkRitter(const char* function, double h0, double g) {
    if (!std::isfinite(h0) || h0 <= 0)
        fail(function, "h0", "(upstream depth, m) must be finite and > 0", h0);
    if (!std::isfinite(g) || g <= 0)
        fail(function, "g", "(gravity, m/s^2) must be finite and > 0", g);
}

// Depth and velocity inside the centred fan at self-similar coordinate xi = (x - x0) / t.
double fanDepth(double xi, double c0, double g) {
    const double c = (2.0 * c0 - xi) / 3.0;
    return c * c / g;
}
double fanVelocity(double xi, double c0) {
    return 2.0 * (c0 + xi) / 3.0;
}

// Residual F(h2) of the Stoker equation (see the header) and its derivative dF/dh2.
struct Residual {
    double value;
    double slope;
};
Residual stokerResidual(double h, double h0, double h1, double g) {
    // a = sqrt(g (h + h1) / (2 h1 h)) so that u2 = (h - h1) a; da/dh = -g / (4 a h^2).
    const double a = std::sqrt(g * (h + h1) / (2.0 * h1 * h));
    const double da = -g / (4.0 * a * h * h);
    const double value = (h - h1) * a + 2.0 * std::sqrt(g * h) - 2.0 * std::sqrt(g * h0);
    const double slope = a + (h - h1) * da + std::sqrt(g / h);
    return {value, slope};
}

} // namespace

// ---- Ritter --------------------------------------------------------------------------------

double ritterDepth(double x, double t, double h0, double g, double x0) {
    checkRitter("ritterDepth", h0, g);
    if (t <= 0)
        return x < x0 ? h0 : 0.0;
    const double c0 = std::sqrt(g * h0);
    const double xi = (x - x0) / t;
    if (xi < -c0)
        return h0;
    if (xi > 2.0 * c0)
        return 0.0;
    return fanDepth(xi, c0, g);
}

double ritterVelocity(double x, double t, double h0, double g, double x0) {
    checkRitter("ritterVelocity", h0, g);
    if (t <= 0)
        return 0.0;
    const double c0 = std::sqrt(g * h0);
    const double xi = (x - x0) / t;
    if (xi < -c0 || xi > 2.0 * c0)
        return 0.0;
    return fanVelocity(xi, c0);
}

double ritterFrontPosition(double t, double h0, double g, double x0) {
    checkRitter("ritterFrontPosition", h0, g);
    return t <= 0 ? x0 : x0 + 2.0 * std::sqrt(g * h0) * t;
}

double ritterRarefactionHead(double t, double h0, double g, double x0) {
    checkRitter("ritterRarefactionHead", h0, g);
    return t <= 0 ? x0 : x0 - std::sqrt(g * h0) * t;
}

// ---- Stoker --------------------------------------------------------------------------------

StokerSolution solveStoker(double h0, double h1, double g, double x0) {
    if (!std::isfinite(h0) || h0 <= 0)
        fail("solveStoker", "h0", "(upstream depth, m) must be finite and > 0", h0);
    if (!std::isfinite(h1) || h1 <= 0)
        fail("solveStoker", "h1", "(downstream depth, m) must be finite and > 0", h1);
    if (h1 >= h0)
        fail("solveStoker", "h1", "(downstream depth, m) must be smaller than h0", h1);
    if (!std::isfinite(g) || g <= 0)
        fail("solveStoker", "g", "(gravity, m/s^2) must be finite and > 0", g);
    if (!std::isfinite(x0))
        fail("solveStoker", "x0", "(dam position, m) must be finite", x0);

    // F is strictly increasing on [h1, h0] with F(h1) < 0 < F(h0): keep [lo, hi] bracketing the
    // root, try a Newton step from the current iterate, and fall back to bisection whenever the
    // step leaves the bracket. The bracket shrinks every iteration, so this always terminates.
    double lo = h1;
    double hi = h0;
    double h = 0.5 * (lo + hi);
    const double tol = 4.0 * std::numeric_limits<double>::epsilon() * h0;
    for (int iter = 0; iter < 200; ++iter) {
        const Residual r = stokerResidual(h, h0, h1, g);
        if (r.value == 0.0)
            break;
        if (r.value < 0)
            lo = h;
        else
            hi = h;
        double next = h - r.value / r.slope;
        if (!(next > lo && next < hi) || !std::isfinite(next))
            next = 0.5 * (lo + hi);
        const double step = std::fabs(next - h);
        h = next;
        if (step <= tol || hi - lo <= tol)
            break;
    }

    StokerSolution s;
    s.h0 = h0;
    s.h1 = h1;
    s.g = g;
    s.x0 = x0;
    s.h2 = h;
    s.c2 = std::sqrt(g * h);
    s.u2 = (h - h1) * std::sqrt(g * (h + h1) / (2.0 * h1 * h));
    s.bore_speed = std::sqrt(g * h * (h + h1) / (2.0 * h1));
    return s;
}

double StokerSolution::rarefactionHead(double t) const {
    return t <= 0 ? x0 : x0 - std::sqrt(g * h0) * t;
}

double StokerSolution::rarefactionTail(double t) const {
    return t <= 0 ? x0 : x0 + (u2 - c2) * t;
}

double StokerSolution::borePosition(double t) const {
    return t <= 0 ? x0 : x0 + bore_speed * t;
}

double StokerSolution::depth(double x, double t) const {
    if (t <= 0)
        return x < x0 ? h0 : h1;
    const double c0 = std::sqrt(g * h0);
    const double xi = (x - x0) / t;
    if (xi < -c0)
        return h0;
    if (xi <= u2 - c2)
        return fanDepth(xi, c0, g);
    if (xi < bore_speed)
        return h2;
    return h1;
}

double StokerSolution::velocity(double x, double t) const {
    if (t <= 0)
        return 0.0;
    const double c0 = std::sqrt(g * h0);
    const double xi = (x - x0) / t;
    if (xi < -c0)
        return 0.0;
    if (xi <= u2 - c2)
        return fanVelocity(xi, c0);
    if (xi < bore_speed)
        return u2;
    return 0.0;
}

} // namespace sph::analytic
