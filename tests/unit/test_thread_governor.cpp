// The thread governor's policy (app/thread_governor.hpp) on synthetic windows of steps: the
// rates and waits below stand for a 2-core machine's dam break at dx = 0.01 (quiet: 2 threads
// 1.6 times as fast as 1, waits 1.7 % of the thread-seconds; loaded: 2 threads 5 times slower
// than 1, waits 13 %), the measured runs the trigger's comment cites.
#include "thread_governor.hpp"

#include <gtest/gtest.h>

namespace {

using sph::app::GovernorWindow;
using sph::app::ThreadGovernor;

/// A window of 0.08 s at `team` threads stepping at `rate` steps/s with waits `fraction` of its
/// thread-seconds.
GovernorWindow window(int team, double rate, double fraction) {
    const double wall = ThreadGovernor::kWindowSeconds;
    return {team, long(rate * wall), wall, fraction * team * wall};
}

struct Machine {
    bool loaded = false;
    /// Steps per second and wait fraction of a team on this machine now.
    GovernorWindow run(int team) const {
        if (loaded)
            return team == 1 ? window(1, 3000, 0) : window(team, 600, 0.13);
        return team == 1 ? window(1, 5700, 0) : window(team, 9300, 0.017);
    }
};

/// `n` windows, each at the governor's team; returns the windows at each team.
std::vector<long> drive(ThreadGovernor& g, const Machine& m, int n) {
    std::vector<long> at(std::size_t(g.maxTeam()) + 1, 0);
    for (int k = 0; k < n; ++k) {
        ++at[std::size_t(g.cap())];
        g.observe(m.run(g.cap()));
        EXPECT_GE(g.cap(), 1);
        EXPECT_LE(g.cap(), g.maxTeam());
    }
    return at;
}

TEST(ThreadGovernor, QuietMachineKeepsTheWholeTeam) {
    ThreadGovernor g(2);
    const auto at = drive(g, Machine{}, 500);
    EXPECT_EQ(at[1], 0); // waits under the trigger: no try with fewer
    EXPECT_EQ(g.cap(), 2);
    EXPECT_EQ(g.changes(), 0);
}

TEST(ThreadGovernor, LoadedMachineFallsBackAndProbesRarely) {
    ThreadGovernor g(2);
    Machine m{true};
    drive(g, m, 1);
    EXPECT_EQ(g.cap(), 1); // the first loaded window tries one thread, which is faster
    const auto at = drive(g, m, 500);
    // Probes of 2 threads after 4, 8, 16, 32, 64, 64, ... windows: 11 in 500 windows.
    EXPECT_GE(at[2], 5);
    EXPECT_LE(at[2], 12);
    EXPECT_EQ(g.cap(), 1);
}

TEST(ThreadGovernor, RecoversWhenTheLoadGoes) {
    ThreadGovernor g(2);
    Machine m{true};
    drive(g, m, 300); // backed off to the longest wait between probes
    m.loaded = false;
    drive(g, m, ThreadGovernor::kMaxBackoff + 2);
    EXPECT_EQ(g.cap(), 2);
    const auto at = drive(g, m, 200);
    EXPECT_EQ(at[1], 0); // and stays there
}

TEST(ThreadGovernor, ManyWaitsButTheWholeTeamFasterStays) {
    // Waits over the trigger while 2 threads still step faster than 1 (a light load): the tries
    // with one thread back off, so nearly every window runs both.
    ThreadGovernor g(2);
    const auto at = [&] {
        std::vector<long> n(3, 0);
        for (int k = 0; k < 500; ++k) {
            ++n[std::size_t(g.cap())];
            g.observe(g.cap() == 1 ? window(1, 5000, 0) : window(2, 7000, 0.08));
        }
        return n;
    }();
    EXPECT_LE(at[1], 12);
    EXPECT_EQ(g.cap(), 2);
}

TEST(ThreadGovernor, NeverAboveTheUsersThreads) {
    for (int max : {1, 2, 4}) {
        ThreadGovernor g(max);
        Machine m;
        for (int k = 0; k < 300; ++k) {
            m.loaded = (k / 50) % 2 == 0;
            drive(g, m, 1);
            ASSERT_LE(g.cap(), max);
            ASSERT_GE(g.cap(), 1);
        }
    }
}

TEST(ThreadGovernor, StepsMakeWindowsAndCountTeams) {
    ThreadGovernor g(2);
    double t = 0;
    // Steps of 1/1024 s (exact in binary) with waits 10 % of 2 threads' time: the window opens
    // at the first step's end and closes at the first step 0.08 s later, the 83rd (82 x 1/1024 =
    // 0.0801 s), which tries one thread.
    const double dt = 1.0 / 1024;
    for (int k = 1; k <= 90 && g.cap() == 2; ++k) {
        t = k * dt;
        g.stepped(2, t, 0.2 * t);
    }
    EXPECT_EQ(g.cap(), 1);
    EXPECT_EQ(g.stepsByTeam()[2], 83);
    EXPECT_EQ(g.stepsByTeam()[1], 0);
    EXPECT_EQ(g.changes(), 1);
}

TEST(ThreadGovernor, ATryAtUnderHalfTheRateEndsEarly) {
    ThreadGovernor g(2);
    double t = 0, wait = 0;
    const double dt = 1.0 / 1024;
    auto step = [&](double seconds, double waits) {
        const int team = g.cap();
        t += seconds;
        wait += waits;
        g.stepped(team, t, wait);
    };
    while (g.cap() == 2) // loaded: 2 threads, 1/1024 s a step, waits 20 % of it
        step(dt, 0.4 * dt);
    for (int k = 0; k < 4000 && g.cap() == 1; ++k) // one thread, 4 times as fast
        step(dt / 4, 0);
    ASSERT_EQ(g.cap(), 2); // the try of two threads after 4 windows
    const long before = g.stepsByTeam()[2];
    while (g.cap() == 2)
        step(dt, 0.4 * dt);
    // 1/1024 s a step against one thread's 4096 steps a second: under half, so the try ends at
    // the first step 0.02 s after its first, the 22nd (21 x 1/1024 = 0.0205 s), not the 83rd.
    EXPECT_EQ(g.stepsByTeam()[2] - before, 22);
}

TEST(ThreadGovernor, FixedAndSchedule) {
    ThreadGovernor fixed(2, ThreadGovernor::Mode::Fixed);
    for (int k = 0; k < 100; ++k)
        fixed.observe(window(2, 600, 0.5));
    EXPECT_EQ(fixed.cap(), 2);
    ThreadGovernor s(3, ThreadGovernor::Mode::Schedule, 2);
    std::vector<int> teams;
    for (int k = 0; k < 7; ++k)
        teams.push_back(s.stepped(s.cap(), k, 0));
    EXPECT_EQ(teams, (std::vector<int>{3, 2, 2, 1, 1, 3, 3}));
}

} // namespace
