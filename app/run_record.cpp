#include "run_record.hpp"

#include "sph/run/checkpoint.hpp"
#include "version.hpp"

#include <algorithm>
#include <csignal>
#include <unistd.h>

namespace sph::app {

RunRecord::RunRecord(const RunOptions& opt, const Scene& sc, const std::string& case_text) {
    origin_["version"] = kVersion;
    origin_["case_file"] = opt.case_file.string();
    origin_["case_sha256"] = run::sha256Hex(case_text);
    origin_["overrides"] = opt.sets;
    origin_["quality"] = opt.quality;
    origin_["notes"] = sc.notes;
}

RunRecord::RunRecord(const nlohmann::json& previous, double from_t, const run::RunCost& prior)
    : prior_(prior) {
    // How the first run was asked for; everything else describes the run up to now, which the
    // resumed simulation holds (steps, time, step limits), and is built afresh.
    for (const char* k : {"version", "case_file", "case_sha256", "overrides", "quality", "notes"})
        if (previous.contains(k))
            origin_[k] = previous[k];
    origin_["resumed_from_t"] = from_t;
    origin_["resumes"] = previous.value("resumes", 0) + 1;
}

nlohmann::json RunRecord::json(const Scene& sc, const RunState& st) const {
    nlohmann::json j;
    if (st.sim) {
        j = run::runRecord(sc, *st.sim, st.status, st.error, *st.rows);
    } else {
        j["status"] = st.status;
        if (!st.error.empty())
            j["error"] = st.error;
    }
    j.update(origin_);
    if (st.status == "running")
        j["pid"] = static_cast<long>(getpid());
    // The times are the whole run's: this process's added to what the run cost before it, in
    // one RunCost total for the solver's phases, their waits and the media stages alike.
    run::RunCost total = prior_;
    const bool with_media = st.outputs && st.files && st.sim;
    if (with_media)
        total += processCost(st.wall_s, *st.sim, *st.outputs, *st.files);
    else if (st.sim)
        total += solverCost(*st.sim);
    if (st.sim && j.contains("solver_seconds"))
        for (int p = 0; p < PhaseTimes::Count; ++p)
            j["solver_seconds"][std::string(PhaseTimes::names[p])] = total.solver[p];
    if (st.sim && j.contains("thread_wait_seconds")) {
        double sum = 0;
        for (int p = 0; p < PhaseTimes::Count; ++p) {
            j["thread_wait_seconds"][std::string(PhaseTimes::names[p])] = total.solver_wait[p];
            sum += total.solver_wait[p];
        }
        j["thread_wait_seconds"]["total"] = sum;
    }
    if (with_media) {
        const OutputSink& media = st.outputs->media();
        using S = run::RunCost::Stage;
        const auto& m = total.media;
        j["wall_s"] = total.wall_s;
        j["threads"] = st.outputs->solverThreads();
        nlohmann::json stages;
        for (std::size_t k = 0; k < m.size(); ++k)
            stages[std::string(run::RunCost::stage_names[k])] = m[k];
        j["media_seconds"] = stages;
        j["media_fraction"] =
            (m[S::Draw] + m[S::Png] + m[S::Encode] + m[S::Figure]) / std::max(total.wall_s, 1e-9);
        j["output_thread"] = st.outputs->worker().threaded();
        j["output_thread_borrowed"] = st.outputs->mode() == OutputThread::Borrowed;
        nlohmann::json teams = nlohmann::json::object();
        for (std::size_t t = 1; t < total.steps_by_team.size(); ++t)
            if (total.steps_by_team[t] > 0)
                teams[std::to_string(t)] = total.steps_by_team[t];
        j["solver_teams"] = teams;
        j["thread_governor"] = ThreadGovernor::modeName(st.outputs->governor().mode());
        j["thread_governor_changes"] = total.governor_changes;
        if (!media.videoCodec().empty())
            j["video_codec"] = media.videoCodec();
        if (const render::GlContext* gl = media.glContext()) {
            j["render_backend"] = gl->backend();
            j["render_context"] = gl->description();
        }
    }
    if (st.status == "interrupted") {
        j["interrupted_by"] = st.stop_signal == SIGTERM ? "SIGTERM" : "SIGINT";
        j["resumable"] = st.resumable;
    }
    return j;
}

void addOutputThreadStages(run::RunCost& cost, const SinkTimes& media, double snapshot_io) {
    using S = run::RunCost::Stage;
    cost.media[S::Draw] += media.draw;
    cost.media[S::Png] += media.png;
    cost.media[S::Encode] += media.encode;
    cost.media[S::Figure] += media.figure;
    cost.media[S::SnapshotIo] += snapshot_io;
}

run::RunCost solverCost(const Simulation& sim) {
    run::RunCost c;
    c.solver = sim.phaseTimes().seconds;
    c.solver_wait = sim.phaseTimes().wait;
    return c;
}

run::RunCost processCost(double wall_s, const Simulation& sim, const Outputs& out,
                         const run::RunDirectoryWriter& files) {
    run::RunCost c = solverCost(sim);
    c.wall_s = wall_s;
    addOutputThreadStages(c, out.media().times(), files.ioSeconds());
    c.media[run::RunCost::SolverWaited] = out.worker().waitedSeconds();
    addGovernor(c, out.governor());
    return c;
}

void addGovernor(run::RunCost& cost, const ThreadGovernor& gov) {
    run::RunCost g;
    g.steps_by_team.assign(gov.stepsByTeam().begin(), gov.stepsByTeam().end());
    g.governor_changes = gov.changes();
    cost += g;
}

void RunRecord::write(const std::filesystem::path& dir, const Scene& sc, const RunState& st) const {
    run::writeRunJson(dir, json(sc, st));
}

void RunRecord::writeFailure(const std::filesystem::path& dir, const Scene& sc,
                             const RunState& st) const noexcept {
    try {
        write(dir, sc, st);
    } catch (const std::exception&) {
    }
}

} // namespace sph::app
