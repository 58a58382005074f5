#include "sph/run/errors.hpp"

#include "sph/analytic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace sph::run {
namespace data {
extern const char* const kMartinMoyceFront;
extern const char* const kMartinMoyceHeight;
} // namespace data

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Two-column CSV text with '#' comment lines and one header row.
std::vector<std::pair<double, double>> parseTable(const char* text) {
    std::vector<std::pair<double, double>> out;
    std::istringstream in(text);
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        if (header) {
            header = false;
            continue;
        }
        std::istringstream ss(line);
        double a, b;
        char comma;
        if (ss >> a >> comma >> b)
            out.emplace_back(a, b);
    }
    return out;
}

struct Stats {
    double rms = kNaN, worst = kNaN;
    int n = 0;
};
Stats stats(const std::vector<double>& d) {
    Stats s;
    if (d.empty())
        return s;
    double sum2 = 0, worst = 0;
    for (double v : d) {
        sum2 += v * v;
        worst = std::max(worst, std::abs(v));
    }
    s.rms = std::sqrt(sum2 / double(d.size()));
    s.worst = worst;
    s.n = int(d.size());
    return s;
}

/// Where the open-floor front comparison ends: half a spacing before the first obstacle
/// particle downstream of the column (the front then climbs the obstacle), or before the far
/// end of the picture when there is no obstacle.
double frontLimit(const Scene& sc, const ParticleSet& p, double column_right) {
    double xmin = sc.view.xmax;
    const std::size_t first = p.n_fluid + sc.n_wall_particles;
    for (std::size_t i = first; i < first + sc.n_obstacle_particles && i < p.size(); ++i)
        if (p.x[i] > column_right)
            xmin = std::min(xmin, p.x[i]);
    return xmin - 0.5 * sc.solver.dx;
}

std::vector<ErrorMetric> damBreakErrors(const Scene& sc, const ParticleSet& particles,
                                        const std::vector<Metrics>& rows) {
    const FluidBlockInfo& col = sc.fluid_blocks.front();
    const double a = col.xmax - col.xmin, g = sc.solver.physics.gravity;
    const double tscale = std::sqrt(a / g), t_end = rows.back().t;
    const double x_stop = frontLimit(sc, particles, col.xmax);
    auto front = [&](double T) { return interpolateRows(rows, T * tscale, &Metrics::front_x) / a; };

    // The experimental points on the open floor that the run covers.
    std::vector<std::pair<double, double>> pts;
    for (const auto& [T, Z] : martinMoyceFront()) {
        if (T * tscale > t_end + 1e-12 || front(T) * a > x_stop)
            break;
        pts.emplace_back(T, Z);
    }
    std::vector<double> d;
    for (const auto& [T, Z] : pts)
        d.push_back(front(T) - Z);
    const Stats f = stats(d);

    // Best-fit time shift s (units of T): Z_sph(T - s) against Z_exp(T). The experiment's
    // release lag makes s > 0. Searched on a 0.001 grid over [-1, 1]; every point must stay
    // inside the run and on the open floor at T - s.
    double best_s = kNaN, best_rms = kNaN;
    if (pts.size() >= 2) {
        for (int k = -1000; k <= 1000; ++k) {
            const double s = 0.001 * k;
            std::vector<double> ds;
            bool ok = true;
            for (const auto& [T, Z] : pts) {
                const double Ts = T - s;
                if (Ts < 0 || Ts * tscale > t_end || front(Ts) * a > x_stop) {
                    ok = false;
                    break;
                }
                ds.push_back(front(Ts) - Z);
            }
            if (!ok)
                continue;
            const double r = stats(ds).rms;
            if (std::isnan(best_rms) || r < best_rms) {
                best_rms = r;
                best_s = s;
            }
        }
    }

    std::vector<double> dh;
    for (const auto& [tau, H] : martinMoyceHeight()) {
        if (tau * tscale > t_end + 1e-12)
            break;
        dh.push_back(interpolateRows(rows, tau * tscale, &Metrics::column_height) / a - H);
    }
    const Stats h = stats(dh);
    const bool enough = f.n >= 2;
    return {
        {"err_front_rms", enough ? f.rms : kNaN,
         "RMS of Z_SPH - Z_M&M (units of a) over the experimental points up to the obstacle"},
        {"err_front_worst", enough ? f.worst : kNaN, "largest |Z_SPH - Z_M&M| (units of a), same"},
        {"err_front_shift", best_s,
         "time shift s (units of T) that best fits Z_SPH(T - s) to Z_M&M(T); > 0: experiment lags"},
        {"err_front_rms_shifted", best_rms, "RMS front error (units of a) left after that shift"},
        {"err_height_rms", h.n >= 2 ? h.rms : kNaN,
         "RMS of H_SPH - H_M&M (units of a) over the whole run"},
        {"err_height_worst", h.n >= 2 ? h.worst : kNaN, "largest |H_SPH - H_M&M| (units of a)"},
    };
}

analytic::StokerSolution stokerFor(const Scene& sc) {
    const FluidBlockInfo& deep = sc.fluid_blocks.front();
    return analytic::solveStoker(deep.ymax - deep.ymin, sc.metrics.pond_depth,
                                 sc.solver.physics.gravity, deep.xmax);
}

// Windows of the bore comparison, fixed by the physics of the shipped case before looking at
// the result: the breaker has formed by t = 0.3 s (the toe has run 0.9 m), and Stoker's bore
// reaches the far wall at t ~ 0.515 s, so speed is fitted over 0.3..0.5 s and the height
// averaged over 0.35..0.5 s (from 0.35 s the measuring window 0.1..0.4 m behind the front lies
// wholly behind the breaker).
constexpr double kSpeedFrom = 0.3, kHeightFrom = 0.35, kBoreTo = 0.5;

std::vector<ErrorMetric> boreErrors(const Scene& sc, const std::vector<Metrics>& rows) {
    const auto st = stokerFor(sc);
    double s_t = 0, s_x = 0, s_tt = 0, s_tx = 0, hsum = 0;
    int n = 0, nh = 0;
    for (const Metrics& m : rows) {
        if (m.t < kSpeedFrom - 1e-9 || m.t > kBoreTo + 1e-9)
            continue;
        s_t += m.t;
        s_x += m.bore_x;
        s_tt += m.t * m.t;
        s_tx += m.t * m.bore_x;
        ++n;
        if (m.t >= kHeightFrom - 1e-9) {
            hsum += m.bore_height;
            ++nh;
        }
    }
    const double speed = n >= 5 ? (n * s_tx - s_t * s_x) / (n * s_tt - s_t * s_t) : kNaN;
    const double height = nh >= 5 ? hsum / nh : kNaN;
    return {
        {"err_bore_speed", speed / st.bore_speed - 1.0,
         "bore speed (least-squares slope of bore_x over 0.3..0.5 s) / Stoker's - 1"},
        {"err_bore_height", height / (st.h2 - st.h1) - 1.0,
         "bore height above the pond (mean over 0.35..0.5 s) / Stoker's - 1"},
    };
}

// Water at rest: the start-up transient (the wall layers settling after the relaxation) decays
// within about a second in the 0.5 m tank; the last quarter of the run is compared.
std::vector<ErrorMetric> hydrostaticErrors(const std::vector<Metrics>& rows) {
    const double from = 0.75 * rows.back().t;
    double ratio = 0, spread = 0;
    int n = 0;
    for (const Metrics& m : rows)
        if (m.t >= from - 1e-9 && m.t > 0) {
            ratio += m.p_bottom_ratio;
            spread += m.p_spread;
            ++n;
        }
    return {
        {"err_hydro_p", n >= 2 ? ratio / n - 1.0 : kNaN,
         "bottom pressure / (rho0 g depth) - 1, mean over the last quarter of the run"},
        {"err_hydro_spread", n >= 2 ? spread / n : kNaN,
         "RMS of p - rho0 g (surface - y) over the fluid / (rho0 g depth), same window"},
    };
}

} // namespace

const std::vector<std::pair<double, double>>& martinMoyceFront() {
    static const auto t = parseTable(data::kMartinMoyceFront);
    return t;
}

const std::vector<std::pair<double, double>>& martinMoyceHeight() {
    static const auto t = parseTable(data::kMartinMoyceHeight);
    return t;
}

double interpolateRows(const std::vector<Metrics>& rows, double t, double Metrics::*column) {
    if (rows.empty())
        return kNaN;
    if (t <= rows.front().t)
        return rows.front().*column;
    for (std::size_t i = 1; i < rows.size(); ++i)
        if (rows[i].t >= t) {
            const double w = (t - rows[i - 1].t) / (rows[i].t - rows[i - 1].t);
            return (1 - w) * rows[i - 1].*column + w * rows[i].*column;
        }
    return rows.back().*column;
}

std::vector<ErrorMetric> errorMetrics(const Scene& sc, const ParticleSet& particles,
                                      const std::vector<Metrics>& rows) {
    if (rows.empty() || sc.fluid_blocks.empty())
        return {};
    switch (sc.metrics.kind) {
    case MetricsSpec::Kind::DamBreak:
        return damBreakErrors(sc, particles, rows);
    case MetricsSpec::Kind::Bore:
        return boreErrors(sc, rows);
    case MetricsSpec::Kind::Hydrostatic:
        return hydrostaticErrors(rows);
    case MetricsSpec::Kind::None:
        break;
    }
    return {};
}

std::vector<std::pair<std::string, double>> referenceValues(const Scene& sc) {
    if (sc.fluid_blocks.empty())
        return {};
    if (sc.metrics.kind == MetricsSpec::Kind::DamBreak) {
        const FluidBlockInfo& col = sc.fluid_blocks.front();
        return {{"column_width_a", col.xmax - col.xmin}};
    }
    if (sc.metrics.kind == MetricsSpec::Kind::Bore) {
        const auto st = stokerFor(sc);
        return {{"stoker_bore_speed", st.bore_speed},
                {"stoker_bore_height", st.h2 - st.h1},
                {"stoker_h2", st.h2},
                {"pond_depth", st.h1},
                {"gate_x", st.x0}};
    }
    return {};
}

} // namespace sph::run
