#include "thread_governor.hpp"

#include <algorithm>

namespace sph::app {

ThreadGovernor::ThreadGovernor(int max_team, Mode mode, long period)
    : max_(std::max(1, max_team)), mode_(mode), period_(std::max(1L, period)), cap_(max_),
      rate_(std::size_t(max_) + 1, 0.0), steps_by_team_(std::size_t(max_) + 1, 0) {}

std::string ThreadGovernor::modeName(Mode m) {
    switch (m) {
    case Mode::Adaptive:
        return "adaptive";
    case Mode::Fixed:
        return "fixed";
    case Mode::Schedule:
        return "schedule";
    }
    return "adaptive";
}

void ThreadGovernor::setCap(int c) {
    c = std::clamp(c, 1, max_);
    if (c != cap_)
        ++changes_;
    cap_ = c;
}

int ThreadGovernor::stepped(int team, double now_s, double wait_total_s) {
    team = std::clamp(team, 1, max_);
    ++steps_by_team_[std::size_t(team)];
    ++steps_;
    if (mode_ == Mode::Fixed)
        return cap_;
    if (mode_ == Mode::Schedule) {
        setCap(max_ - int((steps_ / period_) % max_));
        return cap_;
    }
    if (team != win_team_) { // a new team: its window opens after this step
        win_team_ = team;
        win_steps_ = 0;
        win_t0_ = now_s;
        win_wait0_ = wait_total_s;
        return cap_;
    }
    ++win_steps_;
    const double wall = now_s - win_t0_;
    // A try that already steps at under half its base team's rate ends after a quarter window:
    // under load a try of the larger team is the slow one, and most of its window is lost time.
    const bool clearly_slower = probe_ != Probe::None && wall >= kWindowSeconds / 4 &&
                                double(win_steps_) < 0.5 * rate_[std::size_t(base_)] * wall;
    if ((wall >= kWindowSeconds || clearly_slower) && win_steps_ >= kMinWindowSteps) {
        observe({team, win_steps_, wall, wait_total_s - win_wait0_});
        win_steps_ = 0;
        win_t0_ = now_s;
        win_wait0_ = wait_total_s;
    }
    return cap_;
}

void ThreadGovernor::observe(const GovernorWindow& w) {
    if (mode_ != Mode::Adaptive || w.team != cap_ || w.steps <= 0 || w.wall_s <= 0)
        return;
    const double rate = double(w.steps) / w.wall_s;
    const double waits = w.team > 1 ? w.wait_s / (double(w.team) * w.wall_s) : 0.0;
    switch (probe_) {
    case Probe::Down: // cap_ = base_ - 1
        probe_ = Probe::None;
        rate_[std::size_t(cap_)] = rate;
        if (rate > rate_[std::size_t(base_)]) { // fewer threads step faster: stay
            up_backoff_ = kFirstBackoff;
            up_wait_ = up_backoff_;
        } else {
            setCap(base_);
            down_backoff_ = std::min(2 * down_backoff_, kMaxBackoff);
            down_hold_ = down_backoff_;
        }
        return;
    case Probe::Up: // cap_ = base_ + 1
        probe_ = Probe::None;
        rate_[std::size_t(cap_)] = rate;
        if (rate > rate_[std::size_t(base_)]) { // the load went: keep the larger team
            up_backoff_ = kFirstBackoff;
            up_wait_ = up_backoff_;
            down_backoff_ = kFirstBackoff;
            down_hold_ = 0;
        } else {
            setCap(base_);
            up_backoff_ = std::min(2 * up_backoff_, kMaxBackoff);
            up_wait_ = up_backoff_;
        }
        return;
    case Probe::None:
        break;
    }
    rate_[std::size_t(cap_)] = rate;
    if (down_hold_ > 0)
        --down_hold_;
    if (cap_ > 1 && waits > kWaitTrigger && down_hold_ == 0) {
        base_ = cap_;
        probe_ = Probe::Down;
        setCap(cap_ - 1);
        return;
    }
    if (cap_ < max_ && --up_wait_ <= 0) {
        base_ = cap_;
        probe_ = Probe::Up;
        setCap(cap_ + 1);
    }
}

} // namespace sph::app
