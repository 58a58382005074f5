#pragma once
// The solver's team size chosen while a run steps. Every step ends at a handful of barriers;
// when another process holds a core, the thread that lost its core makes the others wait at
// each of them, and two threads can run several times slower than one. The solver's results
// are bitwise the same for any team size, so the team may change between any two steps.
#include <string>
#include <vector>

namespace sph::app {

/// One window of steps that ran with the same team: its steps, its wall time and the thread
/// waits (thread-s idle at the end of the solver's parallel regions) within it.
struct GovernorWindow {
    int team = 1;
    long steps = 0;
    double wall_s = 0;
    double wait_s = 0;
};

/// Chooses the solver's team, never above the user's -j (`max_team`), from windows of about
/// kWindowSeconds of wall time: while the waits are under kWaitTrigger of the window's
/// thread-seconds, the team stays; above it, the team one thread smaller is tried for a window
/// and kept when it steps faster (steps per wall second), else the larger team comes back and the
/// next try down waits twice as many windows as the last. A smaller team tries the next larger
/// one after a wait that doubles with each try that was not faster (kFirstBackoff windows to
/// kMaxBackoff), so a run goes back to its whole team when the load goes. A try that steps at
/// under half its base team's rate ends after a quarter of a window.
class ThreadGovernor {
public:
    enum class Mode {
        Adaptive, ///< the policy above
        Fixed,    ///< always max_team (--fixed-threads)
        Schedule, ///< a test hook: max_team, max_team - 1, ..., 1, each for `period` steps
    };
    /// Window length and trigger. Quiet 2-core machine, 2 threads: the waits are 0.7 % of the
    /// thread-seconds at dx = 0.005 (0.084 thread-s in 5.7 s) and 1.7 % at dx = 0.01 (0.022 in
    /// 0.63 s); with other jobs taking a core 12-14 % (2.4 in 9.9 s, 6.1 in 22.5 s). 5 % is three
    /// times the quiet worst and a third of the loaded runs'.
    static constexpr double kWindowSeconds = 0.08;
    static constexpr double kWaitTrigger = 0.05;
    static constexpr long kMinWindowSteps = 2;
    static constexpr int kFirstBackoff = 4;
    static constexpr int kMaxBackoff = 64;

    explicit ThreadGovernor(int max_team, Mode mode = Mode::Adaptive, long period = 0);

    /// One solver step ran with `team` threads and ended at `now_s` (any steady clock, seconds);
    /// `wait_total_s` is the run's thread waits so far. Returns the team for the next step.
    /// The first step after a change of team opens the next window (its thread start-up and
    /// cold caches are not the team's speed).
    int stepped(int team, double now_s, double wait_total_s);
    /// The policy's decision on one finished window (Adaptive mode); windows of another team
    /// than cap() (the output thread borrowed a thread) are not the policy's choice and are
    /// ignored.
    void observe(const GovernorWindow& w);

    int cap() const { return cap_; }
    int maxTeam() const { return max_; }
    Mode mode() const { return mode_; }
    /// Steps by team size (index = threads, 0 unused), as given to stepped().
    const std::vector<long>& stepsByTeam() const { return steps_by_team_; }
    /// How many times the governor changed its team.
    long changes() const { return changes_; }
    static std::string modeName(Mode m);

private:
    enum class Probe { None, Down, Up };
    void setCap(int c);

    const int max_;
    const Mode mode_;
    const long period_;
    int cap_;
    std::vector<double> rate_; ///< the last window's steps per second, by team
    Probe probe_ = Probe::None;
    int base_ = 0; ///< the team a probe started from
    int down_backoff_ = kFirstBackoff, down_hold_ = 0;
    int up_backoff_ = kFirstBackoff, up_wait_ = kFirstBackoff;
    std::vector<long> steps_by_team_;
    long steps_ = 0, changes_ = 0;
    // The open window.
    int win_team_ = 0;
    long win_steps_ = 0;
    double win_t0_ = 0, win_wait0_ = 0;
};

} // namespace sph::app
