#pragma once
// run.json of `sphmovie run`, put together in one place (RunRecord::json) from the run's state
// at the moment it is written: at the start ("running"), after a failure, and at the end.
#include "outputs.hpp"
#include "run_command.hpp"
#include "sph/metrics.hpp"
#include "sph/run/checkpoint.hpp"
#include "sph/run/run_directory.hpp"
#include "sph/scene.hpp"
#include "sph/simulation.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace sph::app {

/// What run.json reports of a run at one moment. What does not exist yet stays out of the
/// record: before the simulation is made, only the status and the error.
struct RunState {
    explicit RunState(std::string status_, std::string error_ = {})
        : status(std::move(status_)), error(std::move(error_)) {}
    std::string status;              ///< running, completed, interrupted, unstable, failed
    std::string error;               ///< the failure or the instability
    const Simulation* sim = nullptr; ///< steps, time, phase times, error metrics of `rows`
    const std::vector<Metrics>* rows = nullptr; ///< with `sim`: the metrics rows of the run
    /// At the end: the outputs' times, threads, codec and GL context, and this process's wall
    /// time of the run.
    const Outputs* outputs = nullptr;
    const run::RunDirectoryWriter* files = nullptr;
    double wall_s = 0;
    int stop_signal = 0;    ///< interrupted: SIGINT or SIGTERM
    bool resumable = false; ///< interrupted: the checkpoint it can continue from is written
};

class RunRecord {
public:
    /// A new run as the command line asked for it: the version, the case file and the SHA-256
    /// of its text `case_text`, the overrides, the quality preset and the loader's notes.
    RunRecord(const RunOptions& opt, const Scene& sc, const std::string& case_text);
    /// A run resumed from `from_t`, continuing the one whose run.json is `previous`: its origin
    /// (version, case file and hash, overrides, quality, notes), one resume more; `prior` is what
    /// the run cost up to the checkpoint, added to this process's times in every record.
    RunRecord(const nlohmann::json& previous, double from_t, const run::RunCost& prior);

    /// The run's cost before this process (zero for a new run).
    const run::RunCost& prior() const { return prior_; }

    /// run.json of `sc`'s run in state `st`.
    nlohmann::json json(const Scene& sc, const RunState& st) const;
    /// Writes json(sc, st) into `dir`, atomically.
    void write(const std::filesystem::path& dir, const Scene& sc, const RunState& st) const;
    /// The same for a run that failed, on the way out: when run.json cannot be written (the disk
    /// that failed the run, say) the earlier record stays and the run's own error is reported.
    void writeFailure(const std::filesystem::path& dir, const Scene& sc,
                      const RunState& st) const noexcept;

private:
    nlohmann::json origin_; ///< how the run was asked for: the same in every record
    run::RunCost prior_;
};

/// Adds the stages the output thread keeps (drawing, PNG, encoding, the figure) and the snapshot
/// files' I/O to `cost`: read on the output thread, which updates them.
void addOutputThreadStages(run::RunCost& cost, const SinkTimes& media, double snapshot_io);

/// This process's solver part of a run's cost: the simulation's phase times and their waits.
run::RunCost solverCost(const Simulation& sim);

/// Adds the thread governor's steps by team size and its changes of team to `cost`.
void addGovernor(run::RunCost& cost, const ThreadGovernor& gov);

/// This process's part of a run's cost: its wall time `wall_s`, the simulation's phase times,
/// the outputs' stages (media times and snapshot I/O, the solver's wait for the output thread)
/// and the thread governor's teams.
run::RunCost processCost(double wall_s, const Simulation& sim, const Outputs& out,
                         const run::RunDirectoryWriter& files);

} // namespace sph::app
