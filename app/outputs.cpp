#include "outputs.hpp"

#include <algorithm>
#include <chrono>
#include <omp.h>
#include <thread>

namespace sph::app {

OutputThread outputThreadFor(int solver_threads) {
    const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
    if (solver_threads < cores)
        return OutputThread::SpareCore;
    return solver_threads > 1 ? OutputThread::Borrowed : OutputThread::None;
}

Outputs::Outputs(const std::filesystem::path& dir, const Scene& sc, ThreadGovernor::Mode governor,
                 long period)
    // OMP_THREAD_LIMIT caps every team below what omp_get_max_threads() reports.
    : solver_threads_(std::min(omp_get_max_threads(), omp_get_thread_limit())),
      mode_(outputThreadFor(solver_threads_)), team_(solver_threads_),
      governor_(solver_threads_, governor, period), worker_(8, mode_ != OutputThread::None) {
    worker_.post([this, dir, &sc] {
        media_ = std::make_unique<OutputSink>(dir, sc.output, sc.render, sc.title,
                                              movingGaugeMarkers(sc));
    });
}

Outputs::~Outputs() {
    restoreTeam();
    try {
        worker_.post([this] { media_.reset(); });
        worker_.drain();
    } catch (...) { // a failed job: the error was reported; the sink goes on this thread
    }
}

void Outputs::post(std::function<void()> job) {
    worker_.post(std::move(job));
    balance();
}

void Outputs::balance() {
    int want = governor_.cap();
    if (mode_ == OutputThread::Borrowed && !worker_.idle())
        want = std::min(want, solver_threads_ - 1);
    want = std::max(want, 1);
    if (want != team_) {
        omp_set_num_threads(want);
        team_ = want;
    }
}

void Outputs::stepped(const Simulation& sim) {
    double waits = 0;
    for (double w : sim.phaseTimes().wait)
        waits += w;
    const double now =
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    governor_.stepped(team_, now, waits);
    balance();
}

void Outputs::drain() {
    worker_.drain();
}

std::vector<std::filesystem::path> Outputs::finish() {
    std::vector<std::filesystem::path> written;
    worker_.post([&] { written = media_->finish(); });
    worker_.drain();
    return written;
}

void Outputs::restoreTeam() {
    if (team_ != solver_threads_)
        omp_set_num_threads(solver_threads_);
    team_ = solver_threads_;
}

} // namespace sph::app
