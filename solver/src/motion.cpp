#include "sph/motion.hpp"

#include "sph/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <initializer_list>
#include <numbers>
#include <type_traits>

namespace sph::motion {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// A scalar of time and its first two derivatives.
struct Profile {
    double value = 0, rate = 0, rate2 = 0;
};

// The ramp s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on [0, 1] (see the header), its derivatives
// with respect to tau, and its first two integrals from 0:
//     S1(tau) = 5/2 tau^4 - 3 tau^5 + tau^6,        S1(1) = 1/2,
//     S2(tau) = 1/2 tau^5 - 1/2 tau^6 + tau^7 / 7,   S2(1) = 1/7.
double rampValue(double u) {
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}
double rampSlope(double u) {
    const double w = u * (1.0 - u);
    return 30.0 * w * w;
}
double rampCurvature(double u) {
    return 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u);
}
double rampIntegral(double u) {
    return u * u * u * u * (2.5 + u * (-3.0 + u));
}
double rampIntegral2(double u) {
    return u * u * u * u * u * (0.5 + u * (-0.5 + u / 7.0));
}

/// The envelope r(t) of "sine" and "rotate": s(t / ramp) during the ramp, 1 after it.
Profile envelope(double t, double ramp) {
    if (!(t < ramp))
        return {1.0, 0.0, 0.0};
    const double u = t / ramp;
    return {rampValue(u), rampSlope(u) / ramp, rampCurvature(u) / (ramp * ramp)};
}

/// r(t) (sin(w t + phase) - sin(phase)) and its rates, for t >= 0 (0 before).
Profile oscillation(double t, double period, double phase_deg, double ramp) {
    if (!(t > 0))
        return {};
    const double w = 2.0 * std::numbers::pi / period;
    const double phase = phase_deg * kDeg;
    const double arg = w * t + phase;
    const double sn = std::sin(arg), cs = std::cos(arg);
    const double shape = sn - std::sin(phase);
    const Profile r = envelope(t, ramp);
    return {r.value * shape, r.rate * shape + r.value * w * cs,
            r.rate2 * shape + 2.0 * r.rate * w * cs - r.value * w * w * sn};
}

/// "linear" for a unit velocity: displacement, velocity and acceleration.
Profile linearProfile(double t, const Linear& m) {
    const double tr = m.ramp;
    if (!(t > m.start))
        return {};
    const double full = m.stop - m.start - tr; // distance of the whole run at unit speed
    if (t >= m.stop)
        return {full, 0.0, 0.0};
    if (tr > 0 && t < m.start + tr) {
        const double u = (t - m.start) / tr;
        return {tr * rampIntegral(u), rampValue(u), rampSlope(u) / tr};
    }
    if (tr > 0 && t > m.stop - tr) {
        const double u = (m.stop - t) / tr;
        return {full - tr * rampIntegral(u), rampValue(u), -rampSlope(u) / tr};
    }
    return {0.5 * tr + (t - m.start - tr), 1.0, 0.0};
}

/// "accelerate" for a unit acceleration.
Profile accelerateProfile(double t, const Accelerate& m) {
    const double tr = m.ramp;
    if (!(t > m.start))
        return {};
    if (t < m.start + tr) {
        const double u = (t - m.start) / tr;
        return {tr * tr * rampIntegral2(u), tr * rampIntegral(u), rampValue(u)};
    }
    const double s = t - m.start - tr; // time since the ramp ended
    return {tr * tr / 7.0 + 0.5 * tr * s + 0.5 * s * s, 0.5 * tr + s, 1.0};
}

/// Second derivatives of the cubic spline through (t_i, y_i) with y' = 0 at both ends (the
/// clamped spline; tridiagonal, diagonally dominant, solved by the Thomas algorithm).
std::vector<double> clampedSpline(const std::vector<TableRow>& rows, double TableRow::*column,
                                  double scale) {
    const std::size_t n = rows.size();
    std::vector<double> diag(n), upper(n), rhs(n);
    auto y = [&](std::size_t i) { return rows[i].*column * scale; };
    for (std::size_t i = 0; i < n; ++i) {
        const double hl = i > 0 ? rows[i].t - rows[i - 1].t : 0.0;
        const double hr = i + 1 < n ? rows[i + 1].t - rows[i].t : 0.0;
        const double sl = i > 0 ? (y(i) - y(i - 1)) / hl : 0.0; // slope on the left (0: clamp)
        const double sr = i + 1 < n ? (y(i + 1) - y(i)) / hr : 0.0;
        diag[i] = 2.0 * (hl + hr);
        upper[i] = hr;
        rhs[i] = 6.0 * (sr - sl);
    }
    // Forward sweep: row i reads h_{i-1} M_{i-1} + diag_i M_i + h_i M_{i+1} = rhs_i.
    for (std::size_t i = 1; i < n; ++i) {
        const double lower = rows[i].t - rows[i - 1].t;
        const double f = lower / diag[i - 1];
        diag[i] -= f * upper[i - 1];
        rhs[i] -= f * rhs[i - 1];
    }
    std::vector<double> m(n);
    m[n - 1] = rhs[n - 1] / diag[n - 1];
    for (std::size_t i = n - 1; i-- > 0;)
        m[i] = (rhs[i] - upper[i] * m[i + 1]) / diag[i];
    return m;
}

/// A table column at time t: held before the first and after the last row, linear or the spline
/// with second derivatives `m` (empty: linear) between them.
Profile tableColumn(const std::vector<TableRow>& rows, double TableRow::*column, double scale,
                    const std::vector<double>& m, double t) {
    if (!(t > rows.front().t))
        return {rows.front().*column * scale, 0.0, 0.0};
    if (!(t < rows.back().t))
        return {rows.back().*column * scale, 0.0, 0.0};
    // The interval [t_i, t_{i+1}) holding t.
    const auto it = std::upper_bound(rows.begin(), rows.end(), t,
                                     [](double v, const TableRow& r) { return v < r.t; });
    const std::size_t i = static_cast<std::size_t>(it - rows.begin()) - 1;
    const double t0 = rows[i].t, t1 = rows[i + 1].t, h = t1 - t0;
    const double y0 = rows[i].*column * scale, y1 = rows[i + 1].*column * scale;
    if (m.empty())
        return {y0 + (t - t0) * ((y1 - y0) / h), (y1 - y0) / h, 0.0};
    const double a = t1 - t, b = t - t0;
    const double c0 = y0 / h - m[i] * h / 6.0, c1 = y1 / h - m[i + 1] * h / 6.0;
    return {(m[i] * a * a * a + m[i + 1] * b * b * b) / (6.0 * h) + c0 * a + c1 * b,
            (m[i + 1] * b * b - m[i] * a * a) / (2.0 * h) + c1 - c0, (m[i] * a + m[i + 1] * b) / h};
}

Vec2 scaled(Vec2 v, double s) {
    return {v.x * s, v.y * s};
}

bool finite(double v) {
    return std::isfinite(v);
}
bool finite(Vec2 v) {
    return std::isfinite(v.x) && std::isfinite(v.y);
}
std::string text(Vec2 v) {
    return fmt::format("[{}, {}]", v.x, v.y);
}
std::string text(double v) {
    return fmt::format("{}", v);
}

// The checks every kind shares, each "" when it passes.
template <class V> std::string needFinite(const char* key, V value, const char* what) {
    return finite(value) ? std::string()
                         : fmt::format("{} = {}: must be finite ({})", key, text(value), what);
}
std::string needPeriod(double period) {
    return finite(period) && period > 0
               ? std::string()
               : fmt::format("period = {}: must be a finite number > 0 (s, the time of one cycle)",
                             period);
}
std::string needRamp(double ramp) {
    return finite(ramp) && ramp >= 0
               ? std::string()
               : fmt::format("ramp = {}: must be a finite number >= 0 (s; 0 for no ramp)", ramp);
}
std::string needStart(double start) {
    return finite(start) && start >= 0
               ? std::string()
               : fmt::format("start = {}: must be a finite number >= 0 (s, when the motion "
                             "begins; a run starts at t = 0)",
                             start);
}
/// The first non-empty message.
std::string first(std::initializer_list<std::string> messages) {
    for (const std::string& m : messages)
        if (!m.empty())
            return m;
    return {};
}

std::string check(const Linear& m) {
    std::string e =
        first({needFinite("velocity", m.velocity, "m/s"), needStart(m.start), needRamp(m.ramp)});
    if (!e.empty())
        return e;
    if (std::isnan(m.stop) || !(m.stop > m.start))
        return fmt::format("stop = {}: must be later than start = {} s (leave it out for a motion "
                           "that never stops)",
                           m.stop, m.start);
    if (2.0 * m.ramp > m.stop - m.start)
        return fmt::format("ramp = {}: the ramps up after start and down before stop take 2 ramp "
                           "= {} s, more than stop - start = {} s; shorten the ramp or move stop",
                           m.ramp, 2.0 * m.ramp, m.stop - m.start);
    return {};
}
std::string check(const Sine& m) {
    return first({needFinite("amplitude", m.amplitude, "m"), needPeriod(m.period),
                  needFinite("phase", m.phase_deg, "degrees"), needRamp(m.ramp)});
}
std::string check(const Rotate& m) {
    return first({needFinite("centre", m.centre, "m"),
                  needFinite("amplitude", m.amplitude_deg, "degrees"), needPeriod(m.period),
                  needFinite("phase", m.phase_deg, "degrees"), needRamp(m.ramp)});
}
std::string check(const Table& m) {
    if (m.rows.size() < 2)
        return fmt::format("the table has {} row{}; it needs at least 2 rows of t, x, y, angle",
                           m.rows.size(), m.rows.size() == 1 ? "" : "s");
    for (std::size_t i = 0; i < m.rows.size(); ++i) {
        const TableRow& r = m.rows[i];
        const char* bad = !finite(r.t)           ? "t"
                          : !finite(r.x)         ? "x"
                          : !finite(r.y)         ? "y"
                          : !finite(r.angle_deg) ? "angle"
                                                 : nullptr;
        if (bad)
            return fmt::format("row {}: {} is not a finite number (t = {}, x = {}, y = {}, "
                               "angle = {})",
                               i + 1, bad, r.t, r.x, r.y, r.angle_deg);
        if (i > 0 && !(r.t > m.rows[i - 1].t))
            return fmt::format("row {}: t = {} s does not come after row {}'s t = {} s; the rows "
                               "must be in strictly increasing t",
                               i + 1, r.t, i, m.rows[i - 1].t);
    }
    return needFinite("centre", m.centre, "m");
}
std::string check(const Accelerate& m) {
    return first({needFinite("acceleration", m.acceleration, "m/s^2"), needStart(m.start),
                  needRamp(m.ramp)});
}

} // namespace

std::string validate(const MotionSpec& spec) {
    return std::visit([](const auto& m) { return check(m); }, spec);
}

Vec2 RigidState::position(Vec2 p0) const {
    return position(p0, std::cos(angle), std::sin(angle));
}

PrescribedMotion::PrescribedMotion(MotionSpec spec) : spec_(std::move(spec)) {
    if (const std::string e = validate(spec_); !e.empty())
        throw InputError("motion: " + e);
    if (const auto* table = std::get_if<Table>(&spec_);
        table && table->interpolation == TableInterpolation::Cubic) {
        m_x_ = clampedSpline(table->rows, &TableRow::x, 1.0);
        m_y_ = clampedSpline(table->rows, &TableRow::y, 1.0);
        m_angle_ = clampedSpline(table->rows, &TableRow::angle_deg, kDeg);
    }
}

RigidState PrescribedMotion::at(double t) const {
    RigidState s;
    auto translate = [&](Vec2 along, const Profile& p) {
        s.displacement = scaled(along, p.value);
        s.velocity = scaled(along, p.rate);
        s.acceleration = scaled(along, p.rate2);
    };
    auto rotate = [&](const Profile& p, double scale) {
        s.angle = scale * p.value;
        s.angular_velocity = scale * p.rate;
        s.angular_acceleration = scale * p.rate2;
    };
    std::visit(
        [&](const auto& m) {
            using T = std::decay_t<decltype(m)>;
            if constexpr (std::is_same_v<T, Linear>)
                translate(m.velocity, linearProfile(t, m));
            else if constexpr (std::is_same_v<T, Sine>)
                translate(m.amplitude, oscillation(t, m.period, m.phase_deg, m.ramp));
            else if constexpr (std::is_same_v<T, Rotate>) {
                s.centre = m.centre;
                rotate(oscillation(t, m.period, m.phase_deg, m.ramp), kDeg * m.amplitude_deg);
            } else if constexpr (std::is_same_v<T, Table>) {
                s.centre = m.centre;
                const Profile x = tableColumn(m.rows, &TableRow::x, 1.0, m_x_, t);
                const Profile y = tableColumn(m.rows, &TableRow::y, 1.0, m_y_, t);
                s.displacement = {x.value, y.value};
                s.velocity = {x.rate, y.rate};
                s.acceleration = {x.rate2, y.rate2};
                rotate(tableColumn(m.rows, &TableRow::angle_deg, kDeg, m_angle_, t), 1.0);
            } else
                translate(m.acceleration, accelerateProfile(t, m));
        },
        spec_);
    return s;
}

std::vector<double> PrescribedMotion::knots(double t_end) const {
    std::vector<double> k{0.0};
    auto ramp = [&](double from, double length) {
        k.insert(k.end(), {from, from + 0.5 * length, from + length});
    };
    std::visit(
        [&](const auto& m) {
            using T = std::decay_t<decltype(m)>;
            if constexpr (std::is_same_v<T, Linear>) {
                ramp(m.start, m.ramp);
                if (std::isfinite(m.stop))
                    ramp(m.stop - m.ramp, m.ramp);
            } else if constexpr (std::is_same_v<T, Sine> || std::is_same_v<T, Rotate>)
                ramp(0.0, m.ramp);
            else if constexpr (std::is_same_v<T, Table>)
                for (const TableRow& r : m.rows)
                    k.push_back(r.t);
            else
                ramp(m.start, m.ramp);
        },
        spec_);
    std::erase_if(k, [&](double v) { return !(v >= 0 && v < t_end); });
    k.push_back(t_end);
    std::sort(k.begin(), k.end());
    k.erase(std::unique(k.begin(), k.end()), k.end());
    return k;
}

MotionTravel travel(const PrescribedMotion& motion, double t_end) {
    if (!std::isfinite(t_end) || t_end < 0)
        throw InputError(
            fmt::format("motion travel: t_end = {} must be a finite number >= 0 (s)", t_end));
    // Periodic kinds: after the ramp the motion repeats, so one period past it covers the rest.
    double period = 0, horizon = t_end;
    std::visit(
        [&](const auto& m) {
            using T = std::decay_t<decltype(m)>;
            if constexpr (std::is_same_v<T, Sine> || std::is_same_v<T, Rotate>) {
                period = m.period;
                horizon = std::min(t_end, m.ramp + m.period);
            }
        },
        motion.spec());
    constexpr double kSamples = 2000, kMostSamples = 1e6;
    const std::vector<double> knots = motion.knots(horizon);

    MotionTravel out;
    bool any = false;
    auto sample = [&](double t) {
        const RigidState s = motion.at(t);
        if (!any) {
            out.displacement_min = out.displacement_max = s.displacement;
            out.angle_min = out.angle_max = s.angle;
            any = true;
        }
        out.displacement_min = {std::min(out.displacement_min.x, s.displacement.x),
                                std::min(out.displacement_min.y, s.displacement.y)};
        out.displacement_max = {std::max(out.displacement_max.x, s.displacement.x),
                                std::max(out.displacement_max.y, s.displacement.y)};
        out.angle_min = std::min(out.angle_min, s.angle);
        out.angle_max = std::max(out.angle_max, s.angle);
        out.max_speed = std::max(out.max_speed, std::hypot(s.velocity.x, s.velocity.y));
        out.max_acceleration =
            std::max(out.max_acceleration, std::hypot(s.acceleration.x, s.acceleration.y));
        out.max_angular_speed = std::max(out.max_angular_speed, std::fabs(s.angular_velocity));
        out.max_angular_acceleration =
            std::max(out.max_angular_acceleration, std::fabs(s.angular_acceleration));
    };
    sample(knots.front());
    for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
        const double a = knots[i], b = knots[i + 1];
        const double per_period = period > 0 ? std::ceil((b - a) / period * kSamples) : 0.0;
        const double n = std::min(std::max(kSamples, per_period), kMostSamples);
        for (double j = 1; j < n; ++j)
            sample(a + (b - a) * (j / n));
        sample(b);
    }
    return out;
}

} // namespace sph::motion
