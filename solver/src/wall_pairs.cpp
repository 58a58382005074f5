#include "sph/wall_pairs.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <limits>

namespace sph {
namespace {

/// Wall particles per chunk of the wall pairs' search.
constexpr std::size_t kWallPairChunk = 64;

} // namespace

void WallPairs::build(const NeighbourList& fluid, const std::vector<double>& wall_x,
                      const std::vector<double>& wall_y, std::size_t n_fluid) {
    begin(wall_x.size());
    std::atomic<std::size_t> next{0};
#pragma omp parallel
    search(fluid.grid(), fluid.gridX().data(), fluid.gridY().data(), fluid.reach(), wall_x, wall_y,
           next);
    finish(n_fluid);
}

void WallPairs::begin(std::size_t n_wall) {
    wall_start.assign(n_wall + 1, 0);
    chunk_count_ = (n_wall + kWallPairChunk - 1) / kWallPairChunk;
    if (chunks_.size() < chunk_count_)
        chunks_.resize(chunk_count_);
}

void WallPairs::search(const NeighbourGrid& grid, const double* gx, const double* gy, double reach,
                       const std::vector<double>& wall_x, const std::vector<double>& wall_y,
                       std::atomic<std::size_t>& next) {
    // Each wall particle's fluid candidates in the fluid grid (cells as wide as the list's
    // reach, so its 3x3 cells hold every fluid particle within reach), kept when within it. In
    // chunks of wall particles taken in turn by the threads (only those near the water have
    // work), each into its own buffer; finish() sums the counts into offsets and joins the
    // buffers in order, so the result is the same whatever the threads' shares.
    const std::uint32_t* sorted = grid.sorted().data();
    const double reach2 = reach * reach;
    const std::size_t nq = wall_x.size();
    for (std::size_t chunk = next.fetch_add(1, std::memory_order_relaxed); chunk < chunk_count_;
         chunk = next.fetch_add(1, std::memory_order_relaxed)) {
        std::vector<std::uint32_t>& buf = chunks_[chunk];
        std::size_t used = 0;
        for (std::size_t q = chunk * kWallPairChunk; q < std::min(nq, (chunk + 1) * kWallPairChunk);
             ++q) {
            const double xw = wall_x[q], yw = wall_y[q];
            const std::size_t candidates = grid.candidateCount(xw, yw);
            if (candidates == 0) { // most of the walls, away from the water
                wall_start[q + 1] = 0;
                continue;
            }
            if (buf.size() < used + candidates + kSearchOverwrite)
                buf.resize(std::max(used + candidates + kSearchOverwrite, 2 * buf.size()));
            // The fluid list's search (no particle is the wall particle itself).
            std::uint32_t* out = buf.data() + used;
            std::size_t c = 0;
            grid.forEachCandidateRun(xw, yw, [&](std::uint32_t b, std::uint32_t e) {
                c = searchRun(xw, yw, std::numeric_limits<std::uint32_t>::max(), gx, gy, sorted, b,
                              e, reach2, out, c);
            });
            used += c;
            wall_start[q + 1] = static_cast<std::uint32_t>(c);
        }
    }
}

void WallPairs::finish(std::size_t n_fluid) {
    const std::size_t nq = wall_start.size() - 1, nf = n_fluid, chunks = chunk_count_;
    for (std::size_t q = 0; q < nq; ++q)
        wall_start[q + 1] += wall_start[q];
    fluid_of.resize(wall_start[nq]);
    for (std::size_t chunk = 0; chunk < chunks; ++chunk) {
        const std::size_t first = chunk * kWallPairChunk;
        const std::size_t last = std::min(nq, first + kWallPairChunk);
        std::copy_n(chunks_[chunk].begin(), wall_start[last] - wall_start[first],
                    fluid_of.begin() + wall_start[first]);
    }
    // The same pairs by fluid particle (a stable counting sort by fluid index, so each
    // particle's walls are in ascending q): fluid_start[f] is first f's count, then the end of
    // its list (the particles with a pair noted on the way), then, the pairs placed from the
    // last one back, its start.
    fluid_start.assign(nf + 1, 0);
    for (const std::uint32_t f : fluid_of)
        ++fluid_start[f];
    near_fluid.clear();
    near_rank_.resize(nf);
    std::uint32_t total = 0;
    for (std::size_t f = 0; f < nf; ++f) {
        if (fluid_start[f] > 0) {
            near_rank_[f] = static_cast<std::uint32_t>(near_fluid.size());
            near_fluid.push_back(static_cast<std::uint32_t>(f));
        }
        total += fluid_start[f];
        fluid_start[f] = total;
    }
    fluid_start[nf] = total;
    wall_of.resize(fluid_of.size());
    near_of.resize(fluid_of.size());
    for (std::size_t q = nq; q-- > 0;)
        for (std::uint32_t e = wall_start[q + 1]; e-- > wall_start[q];) {
            const std::uint32_t f = fluid_of[e];
            wall_of[--fluid_start[f]] = static_cast<std::uint32_t>(q);
            near_of[e] = near_rank_[f];
        }
}

} // namespace sph
