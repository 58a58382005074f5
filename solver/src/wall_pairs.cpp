#include "sph/wall_pairs.hpp"

#include "sph/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <limits>
#include <omp.h>

namespace sph {
namespace {

/// Wall particles per chunk of the wall pairs' search.
constexpr std::size_t kWallPairChunk = 64;

} // namespace

void WallPairs::build(const NeighbourList& fluid, const std::vector<double>& wall_x,
                      const std::vector<double>& wall_y, std::size_t n_fluid) {
    // Each wall particle's fluid candidates in the fluid grid (cells as wide as the list's
    // reach, so its 3x3 cells hold every fluid particle within reach), kept when within it.
    const NeighbourGrid& grid = fluid.grid();
    const std::uint32_t* sorted = grid.sorted().data();
    const double* gx = fluid.gridX().data();
    const double* gy = fluid.gridY().data();
    const double reach2 = fluid.reach() * fluid.reach();
    const std::size_t nq = wall_x.size(), nf = n_fluid;
    // One team. The search: chunks of wall particles shared among the threads as they come
    // (only those near the water have work), each into its own buffer. Then each thread joins
    // a contiguous range of chunks (by their pairs) into fluid_of and counts its pairs by fluid
    // particle, over the span of fluid particles they reach; each fluid particle's walls are
    // placed by those counts, the threads' (in wall order) one after another, so that they come
    // in ascending q as in a counting sort of all pairs by fluid particle. The result is the
    // same whatever the threads' shares.
    const std::size_t chunks = (nq + kWallPairChunk - 1) / kWallPairChunk;
    if (chunks_.size() < chunks)
        chunks_.resize(chunks);
    chunk_pairs_.resize(chunks);
    wall_start.resize(nq + 1);
    wall_start[0] = 0;
    fluid_start.resize(nf + 1);
    const std::size_t max_threads = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
    if (counts_.size() < max_threads)
        counts_.resize(max_threads);
    struct Share {
        std::uint32_t lo, hi;    // the span of fluid particles of a thread's pairs (lo > hi: none)
        std::size_t pairs, near; // the pairs and the paired particles of its fluid particles
    };
    std::vector<Share> shares(max_threads);
    std::atomic<std::size_t> next_chunk{0};
    detail::syncedTeam(chunks > 1, [&](std::size_t t, std::size_t nt, const auto& sync) {
        for (std::size_t chunk;
             (chunk = next_chunk.fetch_add(1, std::memory_order_relaxed)) < chunks;) {
            std::vector<std::uint32_t>& buf = chunks_[chunk];
            std::size_t used = 0;
            for (std::size_t q = chunk * kWallPairChunk;
                 q < std::min(nq, (chunk + 1) * kWallPairChunk); ++q) {
                const double xw = wall_x[q], yw = wall_y[q];
                const std::size_t candidates = grid.candidateCount(xw, yw);
                if (buf.size() < used + candidates + kSearchOverwrite)
                    buf.resize(std::max(used + candidates + kSearchOverwrite, 2 * buf.size()));
                // The fluid list's search (no particle is the wall particle itself).
                std::uint32_t* out = buf.data() + used;
                std::size_t c = 0;
                grid.forEachCandidateRun(xw, yw, [&](std::uint32_t b, std::uint32_t e) {
                    c = searchRun(xw, yw, std::numeric_limits<std::uint32_t>::max(), gx, gy, sorted,
                                  b, e, reach2, out, c);
                });
                used += c;
                wall_start[q + 1] = static_cast<std::uint32_t>(c);
            }
            chunk_pairs_[chunk] = static_cast<std::uint32_t>(used);
        }
        sync();
        // The chunks' offsets into fluid_of (a few numbers, on every thread), and this thread's
        // chunks: those whose pairs start in its share of the pairs.
        std::vector<std::uint32_t> chunk_start(chunks + 1, 0);
        for (std::size_t chunk = 0; chunk < chunks; ++chunk)
            chunk_start[chunk + 1] = chunk_start[chunk] + chunk_pairs_[chunk];
        const std::size_t pairs = chunk_start[chunks];
        if (t == 0) {
            fluid_of.resize(pairs);
            wall_of.resize(pairs);
        }
        const auto first_chunk = [&](std::size_t u) {
            const auto place = static_cast<std::uint32_t>(pairs * u / nt);
            return static_cast<std::size_t>(
                std::lower_bound(chunk_start.begin(), chunk_start.end() - 1, place) -
                chunk_start.begin());
        };
        const std::size_t c_begin = first_chunk(t),
                          c_end = t + 1 == nt ? chunks : first_chunk(t + 1);
        const std::size_t q_begin = std::min(nq, c_begin * kWallPairChunk);
        const std::size_t q_end = std::min(nq, c_end * kWallPairChunk);
        const auto each_pair = [&](auto&& fn) {
            for (std::size_t chunk = c_begin; chunk < c_end; ++chunk)
                for (std::size_t e = 0; e < chunk_pairs_[chunk]; ++e)
                    fn(chunks_[chunk][e]);
        };
        std::uint32_t lo = std::numeric_limits<std::uint32_t>::max(), hi = 0;
        each_pair([&](std::uint32_t f) {
            lo = std::min(lo, f);
            hi = std::max(hi, f);
        });
        std::vector<std::uint32_t>& mine = counts_[t];
        if (lo <= hi) {
            mine.assign(hi - lo + 1, 0);
            each_pair([&](std::uint32_t f) { ++mine[f - lo]; });
        }
        shares[t] = {lo, hi, 0, 0};
        sync();
        for (std::size_t chunk = c_begin; chunk < c_end; ++chunk) {
            std::copy_n(chunks_[chunk].begin(), chunk_pairs_[chunk],
                        fluid_of.begin() + chunk_start[chunk]);
            std::uint32_t offset = chunk_start[chunk];
            for (std::size_t q = chunk * kWallPairChunk;
                 q < std::min(nq, (chunk + 1) * kWallPairChunk); ++q)
                wall_start[q + 1] = offset += wall_start[q + 1];
        }
        // Each thread a range of fluid particles: their pairs, then their offsets and each
        // thread's first place in each particle's walls, and the particles with a pair.
        const std::size_t f_begin = nf * t / nt, f_end = nf * (t + 1) / nt;
        const auto each_count = [&](std::size_t f, auto&& fn) {
            for (std::size_t u = 0; u < nt; ++u)
                if (f >= shares[u].lo && f <= shares[u].hi)
                    fn(counts_[u][f - shares[u].lo]);
        };
        std::size_t my_pairs = 0, my_near = 0;
        for (std::size_t f = f_begin; f < f_end; ++f) {
            std::size_t k = 0;
            each_count(f, [&](std::uint32_t c) { k += c; });
            my_pairs += k;
            my_near += k > 0;
        }
        shares[t].pairs = my_pairs;
        shares[t].near = my_near;
        sync();
        std::size_t offset = 0, near = 0, all_near = 0;
        for (std::size_t u = 0; u < nt; ++u) {
            offset += u < t ? shares[u].pairs : 0;
            near += u < t ? shares[u].near : 0;
            all_near += shares[u].near;
        }
        for (std::size_t f = f_begin; f < f_end; ++f) {
            fluid_start[f] = static_cast<std::uint32_t>(offset);
            each_count(f, [&](std::uint32_t& c) {
                const std::size_t first = offset;
                offset += c;
                c = static_cast<std::uint32_t>(first);
            });
        }
        if (t + 1 == nt) {
            fluid_start[nf] = static_cast<std::uint32_t>(pairs);
            near_fluid.resize(all_near);
        }
        sync();
        for (std::size_t q = q_begin; q < q_end; ++q)
            for (std::uint32_t e = wall_start[q]; e < wall_start[q + 1]; ++e)
                wall_of[mine[fluid_of[e] - lo]++] = static_cast<std::uint32_t>(q);
        for (std::size_t f = f_begin; f < f_end; ++f)
            if (fluid_start[f + 1] > fluid_start[f])
                near_fluid[near++] = static_cast<std::uint32_t>(f);
    });
}

} // namespace sph
