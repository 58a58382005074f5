#include "sph/metrics.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>

namespace sph {
namespace {

/// Number of fluid neighbours of fluid particle i within the kernel support.
int fluidNeighbours(const Simulation& sim, std::size_t i) {
    const ParticleSet& s = sim.storedParticles();
    const double support = 2.0 * sim.config().h();
    const double r2max = support * support;
    int count = 0;
    sim.fluidGrid().forEachCandidate(s.x[i], s.y[i], [&](std::size_t j) {
        if (j == i)
            return;
        const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
        if (dx * dx + dy * dy < r2max)
            ++count;
    });
    return count;
}

/// wall_layer_excess (Metrics) at the side walls of the containment box.
double wallLayerExcess(const Simulation& sim, const MetricsSpec& spec) {
    const Bounds& c = sim.containment();
    const Bounds& d = sim.domain();
    if (c.xmin == d.xmin && c.xmax == d.xmax)
        return 0.0; // no walls contain the fluid
    const ParticleSet& s = sim.storedParticles();
    const double dx = sim.config().dx, half = 0.5 * dx;
    // Distances from the walls' particle lines: the first fluid column stands about one
    // spacing off the line, so [0.5, 1.5) dx holds it; the surface three spacings further in
    // is the highest particle in [3, 5) dx. That band is two spacings wide because, once the
    // flow has sheared the lattice, a band one spacing wide can hold no surface particle: in the
    // dam break at t = 0.31 s the surface particles near x = 0.035 m had moved into the bands
    // on either side, and the band's highest particle lay 3.4 dx below the surface there.
    double top[2][2];
    for (auto& side : top)
        side[0] = side[1] = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < s.n_fluid; ++i) {
        if (s.lost[i])
            continue;
        const double dist[2] = {(s.x[i] - c.xmin) / dx, (c.xmax - s.x[i]) / dx};
        for (int w = 0; w < 2; ++w) {
            const int band = dist[w] < 1.5 ? 0 : (dist[w] >= 3.0 && dist[w] < 5.0) ? 1 : -1;
            if (band >= 0 && s.y[i] + half > top[w][band] &&
                fluidNeighbours(sim, i) >= spec.min_neighbours)
                top[w][band] = s.y[i] + half;
        }
    }
    double excess = 0;
    for (const auto& side : top) // fluid against the wall, and a surface to compare with
        if (std::isfinite(side[0]) && std::isfinite(side[1]))
            excess = std::max(excess, side[0] - side[1]);
    return excess;
}

} // namespace

Metrics measureMetrics(const Simulation& sim, const MetricsSpec& spec) {
    const ParticleSet& s = sim.storedParticles();
    const SolverConfig& cfg = sim.config();
    const double m = cfg.mass(), g = cfg.physics.gravity, half = 0.5 * cfg.dx;
    Metrics out;
    out.t = sim.time();
    out.dt = sim.lastDt();
    out.steps = sim.steps();
    out.rho_min = std::numeric_limits<double>::infinity();
    out.rho_max = -out.rho_min;
    double umax2 = 0;
    // The sums in id order (the particles are stored in another); the maxima and minima of the
    // other loops do not depend on the order.
    const std::vector<std::uint32_t> slots = sim.fluidSlots();
    for (const std::uint32_t i : slots) {
        if (s.lost[i])
            continue;
        const double u2 = s.u[i] * s.u[i] + s.v[i] * s.v[i];
        out.ekin += 0.5 * m * u2;
        out.epot += m * g * s.y[i];
        if (!s.e.empty()) // empty: energy is not integrated, and stays 0
            out.eint += m * s.e[i];
        umax2 = std::max(umax2, u2);
        out.rho_min = std::min(out.rho_min, s.rho[i]);
        out.rho_max = std::max(out.rho_max, s.rho[i]);
        ++out.n_fluid_inside;
    }
    out.umax = std::sqrt(umax2);
    out.wall_layer_excess = wallLayerExcess(sim, spec);
    if (spec.kind == MetricsSpec::Kind::DamBreak) {
        double front = -std::numeric_limits<double>::infinity(), column = 0;
        for (std::size_t i = 0; i < s.n_fluid; ++i) {
            if (s.lost[i])
                continue;
            const bool in_band = s.x[i] < spec.column_band;
            if ((s.x[i] > front || (in_band && s.y[i] + half > column)) &&
                fluidNeighbours(sim, i) >= spec.min_neighbours) {
                if (s.x[i] > front)
                    front = s.x[i];
                if (in_band)
                    column = std::max(column, s.y[i] + half);
            }
        }
        out.front_x = front + half; // the fluid's edge lies half a spacing beyond the centre
        out.column_height = column;
    } else if (spec.kind == MetricsSpec::Kind::Bore) {
        // Surface elevation per column of width dx (highest connected particle's top edge).
        const Bounds& d = sim.domain();
        const auto ncol = static_cast<std::size_t>(std::ceil(d.width() / cfg.dx)) + 1;
        std::vector<double> eta(ncol, -1.0);
        for (std::size_t i = 0; i < s.n_fluid; ++i) {
            if (s.lost[i])
                continue;
            const auto c = static_cast<std::size_t>(
                std::clamp(std::floor((s.x[i] - d.xmin) / cfg.dx), 0.0, double(ncol - 1)));
            if (s.y[i] + half > eta[c] && fluidNeighbours(sim, i) >= spec.min_neighbours)
                eta[c] = s.y[i] + half;
        }
        // The front is where the surface falls through pond_depth + bore_threshold, interpolated
        // linearly between the centres of the last column above it and the next, so that a
        // sloping front is followed between columns (the column's edge alone moves in steps of
        // dx). A plunging breaker's tip still advances in jumps of about dx as it reaches the
        // next column: a 0.01 m step is 1.6 % of the 0.62 m the bore runs in the 0.2 s over
        // which its speed is fitted.
        const double level = spec.pond_depth + spec.bore_threshold;
        std::size_t last = ncol;
        for (std::size_t c = 0; c < ncol; ++c)
            if (eta[c] > level)
                last = c;
        double front = d.xmin;
        if (last < ncol) {
            const double xc = d.xmin + (double(last) + 0.5) * cfg.dx;
            const double next = last + 1 < ncol ? std::max(eta[last + 1], 0.0) : 0.0;
            front = xc + cfg.dx * (eta[last] - level) / (eta[last] - next);
        }
        out.bore_x = front;
        double sum = 0;
        int cnt = 0;
        for (std::size_t c = 0; c < ncol; ++c) {
            const double xc = d.xmin + (double(c) + 0.5) * cfg.dx;
            if (eta[c] > 0 && xc >= front - spec.bore_window_far &&
                xc <= front - spec.bore_window_near) {
                sum += eta[c];
                ++cnt;
            }
        }
        out.bore_height = cnt ? sum / cnt - spec.pond_depth : 0.0;
    } else if (spec.kind == MetricsSpec::Kind::Hydrostatic) {
        const double rho0 = cfg.physics.rho0;
        double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin;
        for (std::size_t i = 0; i < s.n_fluid; ++i)
            if (!s.lost[i]) {
                xmin = std::min(xmin, s.x[i]);
                xmax = std::max(xmax, s.x[i]);
                ymin = std::min(ymin, s.y[i]);
            }
        const double band0 = xmin + 0.2 * (xmax - xmin), band1 = xmax - 0.2 * (xmax - xmin);
        const auto central = [&](std::size_t i) { return s.x[i] > band0 && s.x[i] < band1; };
        double surface = -std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < s.n_fluid; ++i)
            if (!s.lost[i] && central(i))
                surface = std::max(surface, s.y[i] + half);
        const auto& p = sim.pressure();
        double pb = 0, yb = 0, dev2 = 0;
        long nb = 0, nd = 0;
        for (const std::uint32_t i : slots) {
            if (s.lost[i])
                continue;
            const double dev = p[i] - rho0 * g * (surface - s.y[i]);
            dev2 += dev * dev;
            ++nd;
            if (central(i) && s.y[i] < ymin + 1.5 * cfg.dx) {
                pb += p[i];
                yb += s.y[i];
                ++nb;
            }
        }
        const double depth = surface - (ymin - half);
        out.p_bottom_ratio =
            nb ? (pb / double(nb)) / (rho0 * g * (surface - yb / double(nb))) : 0.0;
        out.p_spread = nd && depth > 0 ? std::sqrt(dev2 / double(nd)) / (rho0 * g * depth) : 0.0;
    }
    return out;
}

std::string metricsCsvHeader(const MetricsSpec& spec) {
    std::string h = "t,dt,steps,ekin,epot,eint,umax,rho_min,rho_max,n_fluid_inside,"
                    "wall_layer_excess";
    if (spec.kind == MetricsSpec::Kind::DamBreak)
        h += ",front_x,column_height";
    else if (spec.kind == MetricsSpec::Kind::Bore)
        h += ",bore_x,bore_height";
    else if (spec.kind == MetricsSpec::Kind::Hydrostatic)
        h += ",p_bottom_ratio,p_spread";
    return h;
}

std::string metricsCsvRow(const Metrics& m, const MetricsSpec& spec) {
    std::string r =
        fmt::format("{:.9g},{:.9g},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{:.9g}", m.t,
                    m.dt, m.steps, m.ekin, m.epot, m.eint, m.umax, m.rho_min, m.rho_max,
                    m.n_fluid_inside, m.wall_layer_excess);
    if (spec.kind == MetricsSpec::Kind::DamBreak)
        r += fmt::format(",{:.9g},{:.9g}", m.front_x, m.column_height);
    else if (spec.kind == MetricsSpec::Kind::Bore)
        r += fmt::format(",{:.9g},{:.9g}", m.bore_x, m.bore_height);
    else if (spec.kind == MetricsSpec::Kind::Hydrostatic)
        r += fmt::format(",{:.9g},{:.9g}", m.p_bottom_ratio, m.p_spread);
    return r;
}

} // namespace sph
