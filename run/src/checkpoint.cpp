#include "sph/run/checkpoint.hpp"

#include "binary_io.hpp"
#include "sph/atomic_file.hpp"
#include "sph/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <openssl/evp.h>

namespace sph::run {
namespace {

// Version 02 adds the run's cost after the case hash, version 03 the solver phases' thread waits
// after it, version 04 the thread governor's steps by team size and changes after those; version
// 03 (no teams) is still read, as a run that counted no team, version 02 (no waits) as a run
// whose threads waited for nothing before its checkpoint, and version 01 (no cost) as a run that
// cost nothing.
constexpr char kMagic[8] = {'S', 'P', 'H', 'C', 'H', 'K', '0', '4'};
constexpr char kMagicV3[8] = {'S', 'P', 'H', 'C', 'H', 'K', '0', '3'};
constexpr char kMagicV2[8] = {'S', 'P', 'H', 'C', 'H', 'K', '0', '2'};
/// The largest team a run may have (-j's limit).
constexpr auto kMaxTeam = static_cast<std::uint32_t>(kMaxTeamSize);
constexpr char kMagicV1[8] = {'S', 'P', 'H', 'C', 'H', 'K', '0', '1'};

template <class T> void putVec(binary::Writer& w, const std::vector<T>& v) {
    w.putArray(v);
}

void putParticles(binary::Writer& w, const ParticleSet& p) {
    w.put(static_cast<std::uint64_t>(p.n_fluid));
    putVec(w, p.x);
    putVec(w, p.y);
    putVec(w, p.u);
    putVec(w, p.v);
    putVec(w, p.rho);
    putVec(w, p.e);
    std::vector<std::uint8_t> kind(p.kind.size());
    for (std::size_t i = 0; i < kind.size(); ++i)
        kind[i] = static_cast<std::uint8_t>(p.kind[i]);
    putVec(w, kind);
    putVec(w, p.lost);
    putVec(w, p.gate);
}

ParticleSet getParticles(binary::Reader& r, const std::string& path) {
    ParticleSet p;
    p.n_fluid = r.get<std::uint64_t>();
    p.x = r.getArray<double>();
    p.y = r.getArray<double>();
    p.u = r.getArray<double>();
    p.v = r.getArray<double>();
    p.rho = r.getArray<double>();
    p.e = r.getArray<double>();
    const auto kind = r.getArray<std::uint8_t>();
    p.lost = r.getArray<std::uint8_t>();
    p.gate = r.getArray<std::uint8_t>();
    const std::size_t n = p.x.size();
    // The energy is empty when it is off (ParticleSet::e).
    for (const std::size_t m :
         {p.y.size(), p.u.size(), p.v.size(), p.rho.size(), p.e.empty() ? n : p.e.size(),
          kind.size(), p.lost.size(), p.gate.size()})
        if (m != n)
            throw IoError(path + ": damaged checkpoint (particle arrays of different lengths)");
    if (p.n_fluid > n)
        throw IoError(path + ": damaged checkpoint (more fluid particles than particles)");
    p.kind.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (kind[i] > 1)
            throw IoError(path + ": damaged checkpoint (particle kind " + std::to_string(kind[i]) +
                          ")");
        p.kind[i] = static_cast<ParticleKind>(kind[i]);
    }
    return p;
}

} // namespace

RunCost& RunCost::operator+=(const RunCost& o) {
    wall_s += o.wall_s;
    for (std::size_t p = 0; p < solver.size(); ++p) {
        solver[p] += o.solver[p];
        solver_wait[p] += o.solver_wait[p];
    }
    for (std::size_t k = 0; k < media.size(); ++k)
        media[k] += o.media[k];
    if (steps_by_team.size() < o.steps_by_team.size())
        steps_by_team.resize(o.steps_by_team.size(), 0);
    for (std::size_t t = 0; t < o.steps_by_team.size(); ++t)
        steps_by_team[t] += o.steps_by_team[t];
    governor_changes += o.governor_changes;
    return *this;
}

std::string sha256Hex(const std::string& text) {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    EVP_Digest(text.data(), text.size(), md, &len, EVP_sha256(), nullptr);
    std::string hex;
    for (unsigned int i = 0; i < len; ++i)
        hex += fmt::format("{:02x}", md[i]);
    return hex;
}

void writeCheckpoint(const std::filesystem::path& file, const Checkpoint& c) {
    const SimulationState& s = c.state;
    binary::Writer w;
    w.raw(kMagic, 8);
    w.putString(c.case_sha256);
    w.put(c.cost.wall_s);
    w.put(static_cast<std::uint32_t>(c.cost.solver.size()));
    for (double v : c.cost.solver)
        w.put(v);
    w.put(static_cast<std::uint32_t>(c.cost.media.size()));
    for (double v : c.cost.media)
        w.put(v);
    w.put(static_cast<std::uint32_t>(c.cost.solver_wait.size()));
    for (double v : c.cost.solver_wait)
        w.put(v);
    w.put(static_cast<std::uint32_t>(c.cost.steps_by_team.size()));
    for (std::int64_t v : c.cost.steps_by_team)
        w.put(v);
    w.put(c.cost.governor_changes);
    w.put(s.time);
    w.put(s.last_dt);
    w.put(s.relax_residual);
    w.put(s.steps);
    w.put(s.relax_steps);
    w.put(static_cast<std::int32_t>(s.last_limit));
    for (auto n : s.limit_counts)
        w.put(n);
    w.put(static_cast<std::uint64_t>(s.lost_count));
    putParticles(w, s.particles);
    putVec(w, s.rates.ax);
    putVec(w, s.rates.ay);
    putVec(w, s.rates.drho);
    putVec(w, s.rates.de);
    putVec(w, s.rates.xu);
    putVec(w, s.rates.xv);
    w.put(s.rates.min_boundary_distance);
    const auto& nb = s.evaluator.neighbours;
    putVec(w, nb.x0);
    putVec(w, nb.y0);
    putVec(w, nb.skip);
    w.put(static_cast<std::uint64_t>(nb.skipped));
    w.put(static_cast<std::uint8_t>(nb.valid));
    putVec(w, s.evaluator.pressure);
    // Moving walls only: where the wall pairs were built (a scene without motion writes none).
    if (!s.evaluator.wall_x0.empty()) {
        putVec(w, s.evaluator.wall_x0);
        putVec(w, s.evaluator.wall_y0);
    }
    writeFileAtomic(file, w.bytes());
}

Checkpoint readCheckpoint(const std::filesystem::path& file) {
    std::error_code ec;
    const auto st = std::filesystem::symlink_status(file, ec);
    if (!std::filesystem::exists(st))
        throw IoError("no checkpoint " + file.string() +
                      " (the run was stopped before its first checkpoint; run it again)");
    if (!std::filesystem::is_regular_file(std::filesystem::status(file, ec)))
        throw IoError(fmt::format("{} is not a regular file ({}): a checkpoint is a file that "
                                  "sphmovie writes; remove it and run the case again",
                                  file.string(),
                                  std::filesystem::is_directory(st) ? "a directory"
                                  : std::filesystem::is_symlink(st) ? "a link to no regular file"
                                                                    : "a device, FIFO or socket"));
    std::ifstream in(file, std::ios::binary);
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bool v1 = data.size() >= 8 && std::memcmp(data.data(), kMagicV1, 8) == 0;
    const bool v2 = data.size() >= 8 && std::memcmp(data.data(), kMagicV2, 8) == 0;
    const bool v3 = data.size() >= 8 && std::memcmp(data.data(), kMagicV3, 8) == 0;
    if (data.size() < 8 || (!v1 && !v2 && !v3 && std::memcmp(data.data(), kMagic, 8) != 0))
        throw IoError(file.string() + " is not a sphmovie checkpoint (bad magic)");
    binary::Reader r(std::move(data), file.string());
    (void)r.get<std::uint64_t>();
    Checkpoint c;
    SimulationState& s = c.state;
    c.case_sha256 = r.getString();
    if (!v1) {
        c.cost.wall_s = r.get<double>();
        // Written as a count and values: a count other than this build's is a damaged file.
        const auto counted = [&](auto& values, const char* what) {
            if (r.get<std::uint32_t>() != values.size())
                throw IoError(fmt::format("{}: damaged checkpoint (the number of {} times)",
                                          file.string(), what));
            for (double& v : values)
                v = r.get<double>();
        };
        counted(c.cost.solver, "solver phase");
        counted(c.cost.media, "output stage");
        if (!v2)
            counted(c.cost.solver_wait, "solver phase wait");
        if (!v2 && !v3) {
            // Team sizes 0 .. kMaxTeam (-j's limit): a longer row is a damaged file, not an
            // allocation to make.
            const auto teams = r.get<std::uint32_t>();
            if (teams > kMaxTeam + 1)
                throw IoError(fmt::format("{}: damaged checkpoint ({} thread team sizes)",
                                          file.string(), teams));
            c.cost.steps_by_team.resize(teams);
            for (std::int64_t& v : c.cost.steps_by_team)
                if ((v = r.get<std::int64_t>()) < 0)
                    throw IoError(file.string() + ": damaged checkpoint (a negative step count)");
            if ((c.cost.governor_changes = r.get<std::int64_t>()) < 0)
                throw IoError(file.string() +
                              ": damaged checkpoint (a negative count of team changes)");
        }
        const auto finite = [](double v) { return std::isfinite(v) && v >= 0; };
        if (!finite(c.cost.wall_s) ||
            !std::all_of(c.cost.solver.begin(), c.cost.solver.end(), finite) ||
            !std::all_of(c.cost.solver_wait.begin(), c.cost.solver_wait.end(), finite) ||
            !std::all_of(c.cost.media.begin(), c.cost.media.end(), finite))
            throw IoError(file.string() + ": damaged checkpoint (a negative or non-finite time)");
    }
    s.time = r.get<double>();
    s.last_dt = r.get<double>();
    s.relax_residual = r.get<double>();
    s.steps = r.get<std::int64_t>();
    s.relax_steps = r.get<std::int64_t>();
    const auto limit = r.get<std::int32_t>();
    if (limit < 0 || limit > 4)
        throw IoError(file.string() + ": damaged checkpoint (step limit " + std::to_string(limit) +
                      ")");
    s.last_limit = static_cast<StepLimit>(limit);
    for (auto& n : s.limit_counts)
        n = r.get<std::int64_t>();
    s.lost_count = r.get<std::uint64_t>();
    s.particles = getParticles(r, file.string());
    s.rates.ax = r.getArray<double>();
    s.rates.ay = r.getArray<double>();
    s.rates.drho = r.getArray<double>();
    s.rates.de = r.getArray<double>();
    s.rates.xu = r.getArray<double>();
    s.rates.xv = r.getArray<double>();
    s.rates.min_boundary_distance = r.get<double>();
    auto& nb = s.evaluator.neighbours;
    nb.x0 = r.getArray<double>();
    nb.y0 = r.getArray<double>();
    nb.skip = r.getArray<std::uint8_t>();
    nb.skipped = r.get<std::uint64_t>();
    const auto valid = r.get<std::uint8_t>();
    if (valid > 1) // written as 0 or 1: anything else would not be written back the same
        throw IoError(file.string() + ": damaged checkpoint (neighbour list flag " +
                      std::to_string(valid) + ")");
    nb.valid = valid != 0;
    s.evaluator.pressure = r.getArray<double>();
    if (!r.atEnd()) {
        s.evaluator.wall_x0 = r.getArray<double>();
        s.evaluator.wall_y0 = r.getArray<double>();
        if (s.evaluator.wall_x0.empty() ||
            s.evaluator.wall_x0.size() != s.evaluator.wall_y0.size() ||
            s.evaluator.wall_x0.size() != s.particles.nBoundary())
            throw IoError(file.string() + ": damaged checkpoint (moving wall positions)");
    }
    if (!r.atEnd())
        throw IoError(file.string() + ": damaged checkpoint (trailing bytes)");
    if (!std::isfinite(s.time))
        throw IoError(file.string() + ": damaged checkpoint (time is not finite)");
    return c;
}

} // namespace sph::run
