#pragma once
// The wall-fluid pairs within the fluid neighbour list's reach at its last build, both ways: for
// each wall particle (by its place q in the wall grid's order) its fluid particles in the fluid
// grid's order, and for each fluid particle its wall particles by q, ascending (the order its
// wall-grid candidates come in). Walls do not move, so the pairs within the kernel's support
// stay among these while the list is valid; the wall loops (the Adami wall pressure and the
// wall terms of the fluid sums) walk them instead of the 3x3 cells of a grid, most of whose
// candidates are beyond the support, and add the same terms in the same order.
#include "sph/neighbour_list.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sph {

class WallPairs {
public:
    /// Makes the pairs of the wall particles at (wall_x[q], wall_y[q]) with the fluid particles
    /// [0, n_fluid) of `fluid`, whose build positions must be the current ones (it has just
    /// been built). Searches `fluid`'s grid with its own search (searchRun), so a wall particle's
    /// fluid particles are those its list would hold.
    void build(const NeighbourList& fluid, const std::vector<double>& wall_x,
               const std::vector<double>& wall_y, std::size_t n_fluid);

    /// build() in three parts, for a search on a team the caller has started (the fluid
    /// list's build, NeighbourList::TeamWork): begin() before the team, search() on each of its
    /// threads with the fluid grid's build positions gx, gy in its order and its reach (the
    /// threads take chunks of wall particles in turn from `next`, which begins at 0), finish()
    /// after it. The same pairs as build().
    void begin(std::size_t n_wall);
    void search(const NeighbourGrid& grid, const double* gx, const double* gy, double reach,
                const std::vector<double>& wall_x, const std::vector<double>& wall_y,
                std::atomic<std::size_t>& next);
    void finish(std::size_t n_fluid);

    std::vector<std::uint32_t> wall_start; ///< Q + 1 offsets into fluid_of
    std::vector<std::uint32_t> fluid_of;
    std::vector<std::uint32_t> fluid_start; ///< n_fluid + 1 offsets into wall_of
    std::vector<std::uint32_t> wall_of;
    std::vector<std::uint32_t> near_fluid; ///< the fluid particles with a pair, ascending
    std::vector<std::uint32_t> near_of;    ///< for each entry of fluid_of, its place in near_fluid

private:
    /// The search's buffers, one a chunk of wall particles, kept from one build to the next.
    std::vector<std::vector<std::uint32_t>> chunks_;
    std::size_t chunk_count_ = 0;
    std::vector<std::uint32_t> near_rank_; ///< finish()'s: each near fluid particle's place
};

} // namespace sph
