// CPU reference of the field renderer: kernels, smoothing length, colour quantity, and the
// interpolation at one point.
#include "sph/render/field.hpp"

#include <cmath>
#include <numbers>

#include "sph/error.hpp"

namespace sph::render {

FieldKernel fieldKernel(const std::string& name) {
    if (name == "cubic_spline") {
        return FieldKernel::CubicSpline;
    }
    if (name == "wendland_c2") {
        return FieldKernel::WendlandC2;
    }
    throw InputError("physics.kernel = \"" + name +
                     "\" is unknown to the field renderer; allowed values: \"cubic_spline\", "
                     "\"wendland_c2\"");
}

double kernelW(FieldKernel kernel, double r, double h) {
    const double q = r / h;
    if (q >= 2.0) {
        return 0.0;
    }
    if (kernel == FieldKernel::WendlandC2) {
        const double t = 1.0 - 0.5 * q;
        return 7.0 / (4.0 * std::numbers::pi * h * h) * t * t * t * t * (2.0 * q + 1.0);
    }
    const double sigma = 10.0 / (7.0 * std::numbers::pi * h * h);
    if (q < 1.0) {
        return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    }
    const double t = 2.0 - q;
    return sigma * 0.25 * t * t * t;
}

double smoothingLength(const Snapshot& snap, const RenderSettings& settings) {
    if (snap.h > 0) {
        return snap.h;
    }
    if (!(settings.h_factor > 0) || !(snap.dx > 0)) {
        throw InputError("field renderer: no smoothing length (the snapshot has none and "
                         "h_factor * dx = " +
                         std::to_string(settings.h_factor * snap.dx) +
                         " is not positive); set particles.h_factor");
    }
    return settings.h_factor * snap.dx;
}

double particleQuantity(const Snapshot& snap, std::size_t i, const std::string& color_by) {
    if (color_by == "pressure") {
        return snap.p[i];
    }
    if (color_by == "speed") {
        return std::sqrt(snap.u[i] * snap.u[i] + snap.v[i] * snap.v[i]);
    }
    if (color_by == "density") {
        return snap.rho[i];
    }
    return 0.0;
}

FieldSample interpolateField(const Snapshot& snap, const RenderSettings& settings, double x,
                             double y) {
    const FieldKernel kernel = fieldKernel(settings.kernel);
    const double h = smoothingLength(snap, settings);
    const double mass = snap.rho0 * snap.dx * snap.dx;
    double sum_w = 0, sum_aw = 0;
    for (std::size_t j = 0; j < snap.size(); ++j) {
        if (snap.kind[j] != ParticleKind::Fluid || !(snap.rho[j] > 0)) {
            continue;
        }
        const double w =
            mass / snap.rho[j] * kernelW(kernel, std::hypot(x - snap.x[j], y - snap.y[j]), h);
        sum_w += w;
        sum_aw += w * particleQuantity(snap, j, settings.color_by);
    }
    FieldSample s;
    s.fraction = sum_w;
    s.value = sum_w > 0 ? sum_aw / sum_w : 0.0;
    return s;
}

} // namespace sph::render
