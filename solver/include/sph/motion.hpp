#pragma once
// Prescribed rigid-body motion of a wall or an obstacle, evaluated in closed form at any time t:
// the body's displacement from its case position (a translation d and a rotation theta about a
// centre c), the rates of both, and from them the position, velocity and acceleration of any of
// the body's material points. A point at p0 in the case sits at
//     p(t) = c + d(t) + R(theta(t)) (p0 - c),
// and, with r = p(t) - (c + d(t)) its arm from the moved centre (2D: omega x r = omega (-r_y,
// r_x)),
//     v = d' + omega x r,        a = d'' + alpha x r - omega^2 r,     omega = theta', alpha =
//     theta''.
// Plain data in (SI units; angles in degrees as the case file gives them), no case-file parsing:
// the loader fills the structs below, calls validate() and adds the file and key to its message.
//
// Every kind starts from the case position (d = 0, theta = 0 at t = 0; the table from its first
// row) and rests there for t < 0. Where a kind has a `ramp`, it is the quintic smootherstep
//     s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5,    tau = (t - t_ramp_start) / ramp in [0, 1],
// whose first and second derivatives vanish at both ends (s' = 30 tau^2 (1 - tau)^2): what it
// scales (a velocity, an acceleration, an amplitude) then starts and ends with a continuous rate
// and a continuous rate of that rate, so the wall's acceleration, which the wall pressure uses,
// never jumps. (A smoothstep 3 tau^2 - 2 tau^3 or a half cosine of velocity keeps the
// acceleration continuous but not of an amplitude: its s'' jumps at the ramp's ends.) Every
// derivative below is exact: the product rule through the ramp, no finite differences.
#include <cstdint>
#include <limits>
#include <string>
#include <variant>
#include <vector>

namespace sph::motion {

struct Vec2 {
    double x = 0, y = 0;
};

/// kind = "linear": velocity `velocity` from `start` to `stop` (stop = infinity: never stops).
/// With a ramp, the speed rises as s over [start, start + ramp] and falls as s over
/// [stop - ramp, stop] (so the ramp-up covers velocity * ramp / 2, and so does the ramp-down);
/// without one it jumps (its acceleration is then 0 but for the jumps, which are not reported).
struct Linear {
    Vec2 velocity; ///< m/s
    double start = 0;
    double stop = std::numeric_limits<double>::infinity();
    double ramp = 0; ///< s, 0 = none; 2 ramp <= stop - start
};

/// kind = "sine": d(t) = amplitude r(t) (sin(w t + phase) - sin(phase)), w = 2 pi / period, with
/// r(t) = s(t / ramp) during the ramp and 1 after it (r = 1 without a ramp). The body starts at
/// its case position for any phase and, once the ramp is over, oscillates with `amplitude` about
/// case position - amplitude sin(phase) (phase = 0: about the case position, moving towards
/// +amplitude first; phase = 90: from one extreme of the stroke).
struct Sine {
    Vec2 amplitude;       ///< m
    double period = 0;    ///< s, > 0
    double phase_deg = 0; ///< degrees
    double ramp = 0;      ///< s, 0 = none
};

/// kind = "rotate": theta(t) = amplitude r(t) (sin(w t + phase) - sin(phase)) about `centre`, with
/// r(t) as for "sine" (a flap wave-maker hinged at `centre`). Counter-clockwise positive.
struct Rotate {
    Vec2 centre;              ///< m, in the case frame
    double amplitude_deg = 0; ///< degrees
    double period = 0;        ///< s, > 0
    double phase_deg = 0;     ///< degrees
    double ramp = 0;          ///< s, 0 = none
};

/// One row of a motion table: the body's displacement at time t.
struct TableRow {
    double t = 0;         ///< s
    double x = 0, y = 0;  ///< translation, m
    double angle_deg = 0; ///< rotation about the table's centre, degrees
};

/// How a table is read between its rows.
enum class TableInterpolation {
    /// Piecewise linear: the rows exactly, a constant velocity within each interval (the next
    /// interval's at a row) and zero acceleration (a table of positions says nothing finer).
    Linear,
    /// A cubic spline through the rows with zero velocity at the first and last row (a clamped
    /// spline): displacement, velocity and acceleration continuous from the first row to the last,
    /// so the wall pressure gets a meaningful acceleration; the body is at rest at the end rows,
    /// where the table meets its held ends, so only the acceleration jumps there. (A natural spline
    /// would leave a velocity jump at the ends; a monotone cubic, one of acceleration at every
    /// row.)
    /// Between rows it may overshoot what linear interpolation gives.
    Cubic,
};

/// kind = "table": rows of (t, x, y, angle), t strictly increasing, at least two. Before the
/// first row and after the last the body holds that row's displacement, at rest.
struct Table {
    std::vector<TableRow> rows;
    Vec2 centre; ///< the rotation's centre in the case frame, m
    TableInterpolation interpolation = TableInterpolation::Linear;
};

/// kind = "accelerate": acceleration `acceleration` from `start`, reached over [start, start +
/// ramp] as s, constant after it (a tank that speeds up and keeps speeding up).
struct Accelerate {
    Vec2 acceleration; ///< m/s^2
    double start = 0;  ///< s
    double ramp = 0;   ///< s, 0 = none
};

using MotionSpec = std::variant<Linear, Sine, Rotate, Table, Accelerate>;

/// What is wrong with a motion's parameters, as one sentence that starts with the key and its
/// value and says what to do (e.g. "period = -1: must be a finite number > 0 (s, the time of one
/// cycle)"); the loader prefixes the file, line and table. "" when the motion is valid. Table
/// rows are numbered from 1 in the table's order.
std::string validate(const MotionSpec& spec);

/// The body's pose and rates at one time.
struct RigidState {
    Vec2 centre;                     ///< c: the rotation's centre in the case frame (m)
    Vec2 displacement;               ///< d (m)
    Vec2 velocity;                   ///< d' (m/s)
    Vec2 acceleration;               ///< d'' (m/s^2)
    double angle = 0;                ///< theta (rad, counter-clockwise)
    double angular_velocity = 0;     ///< omega (rad/s)
    double angular_acceleration = 0; ///< alpha (rad/s^2)

    /// Where the material point at `case_position` is: c + d + R(theta) (p0 - c). Compiled in
    /// the solver's library (its floating-point flags), whichever library calls it.
    Vec2 position(Vec2 case_position) const;
    /// position() with cos(theta) and sin(theta) given, for placing a body's many points with
    /// one evaluation of each.
    Vec2 position(Vec2 p0, double cos_angle, double sin_angle) const {
        const double rx = p0.x - centre.x, ry = p0.y - centre.y;
        return {centre.x + displacement.x + cos_angle * rx - sin_angle * ry,
                centre.y + displacement.y + sin_angle * rx + cos_angle * ry};
    }
    /// The velocity of the body's material point now at `position`: d' + omega x r.
    Vec2 pointVelocity(Vec2 p) const {
        const double rx = p.x - centre.x - displacement.x, ry = p.y - centre.y - displacement.y;
        return {velocity.x - angular_velocity * ry, velocity.y + angular_velocity * rx};
    }
    /// Its acceleration: d'' + alpha x r - omega^2 r.
    Vec2 pointAcceleration(Vec2 p) const {
        const double rx = p.x - centre.x - displacement.x, ry = p.y - centre.y - displacement.y;
        const double w2 = angular_velocity * angular_velocity;
        return {acceleration.x - angular_acceleration * ry - w2 * rx,
                acceleration.y + angular_acceleration * rx - w2 * ry};
    }
};

/// A validated motion, ready to evaluate (a table's spline is set up once here).
class PrescribedMotion {
public:
    /// Throws sph::InputError with validate()'s message (after "motion: ") when the motion is not
    /// valid.
    explicit PrescribedMotion(MotionSpec spec);

    /// The pose and rates at time t (s).
    RigidState at(double t) const;

    const MotionSpec& spec() const { return spec_; }

    /// The times that bound the motion's pieces: 0, start / stop and the ends and middles of the
    /// ramps, a table's rows (only those in [0, t_end], sorted, with t_end last).
    std::vector<double> knots(double t_end) const;

private:
    MotionSpec spec_;
    /// Cubic tables: the spline's second derivatives at the rows, per column (x, y, angle in
    /// radians).
    std::vector<double> m_x_, m_y_, m_angle_;
};

/// A wall or obstacle that moves: its motion and its boundary particles, each at its case
/// position. The simulation places every one of them at state.position(case position) for the
/// time of each rate evaluation (not integrated: no drift), with the point's velocity and
/// acceleration.
struct MovingBody {
    std::string name; ///< "wall.1", "obstacle.0": the case entry, for messages
    PrescribedMotion motion;
    std::vector<std::uint32_t> particles; ///< indices into the particle arrays (boundary only)
    std::vector<Vec2> case_positions;     ///< the same particles at t = 0 (m)
};

/// How far and how fast a motion takes its body over [0, t_end].
struct MotionTravel {
    Vec2 displacement_min, displacement_max; ///< bounds of d (m)
    double angle_min = 0, angle_max = 0;     ///< bounds of theta (rad)
    double max_speed = 0;                    ///< largest |d'| (m/s)
    double max_acceleration = 0;             ///< largest |d''| (m/s^2)
    double max_angular_speed = 0;            ///< largest |omega| (rad/s)
    double max_angular_acceleration = 0;     ///< largest |alpha| (rad/s^2)
    /// An upper bound of the largest speed of a point at most `radius` (m) from the centre:
    /// max |d'| + max |omega| radius (for `sphmovie check`, against c0).
    double maxPointSpeed(double radius) const { return max_speed + max_angular_speed * radius; }
};

/// The motion's travel over [0, t_end], from its state at the knots and at samples between
/// them: 2000 per interval between knots, and for "sine" and "rotate" at least 2000 per period
/// (at most 1e6 per interval; the motion being periodic once its ramp is over, only over the ramp
/// and one period after it). Exact at the knots, where "linear", "accelerate" and linear tables
/// have their extremes; elsewhere a sampled maximum of f misses the true one by at most max|f''|
/// dt^2 / 8, below 2e-6 of a sine's amplitude. Throws sph::InputError for t_end < 0 or not finite.
MotionTravel travel(const PrescribedMotion& motion, double t_end);

} // namespace sph::motion
