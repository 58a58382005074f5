#include "sph/wall_pairs.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>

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
    wall_start.assign(nq + 1, 0);
    // In chunks of wall particles shared among the threads (only those near the water have
    // work), each into its own buffer; then the counts summed into offsets and the buffers
    // joined in order. The result is the same whatever the threads' shares.
    const std::size_t chunks = (nq + kWallPairChunk - 1) / kWallPairChunk;
    if (chunks_.size() < chunks)
        chunks_.resize(chunks);
#pragma omp parallel for schedule(dynamic)
    for (std::ptrdiff_t cc = 0; cc < static_cast<std::ptrdiff_t>(chunks); ++cc) {
        const auto chunk = static_cast<std::size_t>(cc);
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
    std::uint32_t total = 0;
    for (std::size_t f = 0; f < nf; ++f) {
        if (fluid_start[f] > 0)
            near_fluid.push_back(static_cast<std::uint32_t>(f));
        total += fluid_start[f];
        fluid_start[f] = total;
    }
    fluid_start[nf] = total;
    wall_of.resize(fluid_of.size());
    for (std::size_t q = nq; q-- > 0;)
        for (std::uint32_t e = wall_start[q + 1]; e-- > wall_start[q];)
            wall_of[--fluid_start[fluid_of[e]]] = static_cast<std::uint32_t>(q);
}

} // namespace sph
