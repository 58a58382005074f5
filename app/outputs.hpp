#pragma once
// Where a run's outputs are made, and how they share the cores with the solver: the run
// directory's snapshot and VTK files, the checkpoints and the pictures (OutputSink) run as jobs
// on one output thread (OutputWorker), in the order of the stops.
#include "output_sink.hpp"
#include "output_worker.hpp"
#include "sph/scene.hpp"
#include "sph/simulation.hpp"
#include "thread_governor.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

namespace sph::app {

/// How the output thread shares the cores with the solver's OpenMP threads. With a core to
/// spare, it runs on it. Without one, a thread beside the full team would preempt one of its
/// threads and the others would wait for it at every barrier; so it borrows one instead: while
/// output jobs are queued or running, the solver steps with one thread fewer (its results are
/// bitwise the same for any thread count), and with all of them again once the output thread is
/// idle. One solver thread on one core: no output thread, the jobs run in place.
enum class OutputThread { None, SpareCore, Borrowed };

/// The policy above for `solver_threads` on this machine's cores.
OutputThread outputThreadFor(int solver_threads);

class Outputs {
public:
    /// Starts the output thread and has it make the run's OutputSink (which opens the GL
    /// context there) for `sc`'s output plan, render settings and title, writing into `dir`.
    /// `governor` and `period`: how the solver's team is chosen (ThreadGovernor).
    Outputs(const std::filesystem::path& dir, const Scene& sc,
            ThreadGovernor::Mode governor = ThreadGovernor::Mode::Adaptive, long period = 0);
    /// Gives the solver its whole team back and has the sink go on the output thread.
    ~Outputs();
    Outputs(const Outputs&) = delete;
    Outputs& operator=(const Outputs&) = delete;

    /// Queues `job` behind the ones before it (blocking while the queue is full) and balances.
    /// Rethrows the error of a job that failed.
    void post(std::function<void()> job);
    /// The solver's team for its next step, decided here alone: the governor's team, and with
    /// a borrowed thread one thread fewer than the whole team while the output thread has work.
    void balance();
    /// After each solver step: the governor measures it (the team that ran it, the wall clock,
    /// the run's thread waits), then balance().
    void stepped(const Simulation& sim);
    /// Waits for every job; rethrows a failed one's error.
    void drain();
    /// Closes the movies and writes the figure (after everything queued); lists what it wrote.
    std::vector<std::filesystem::path> finish();
    /// The solver's whole team back (the run's output is finished or abandoned).
    void restoreTeam();

    /// The pictures' sink: for the jobs, and for the caller once drained.
    OutputSink& media() { return *media_; }
    const OutputSink& media() const { return *media_; }
    int solverThreads() const { return solver_threads_; }
    OutputThread mode() const { return mode_; }
    const OutputWorker& worker() const { return worker_; }
    const ThreadGovernor& governor() const { return governor_; }

private:
    std::unique_ptr<OutputSink> media_; // declared first: the worker stops before it goes
    const int solver_threads_;
    const OutputThread mode_;
    int team_; ///< the solver's threads now
    ThreadGovernor governor_;
    OutputWorker worker_;
};

} // namespace sph::app
