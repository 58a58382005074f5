#include "sph/neighbour_grid.hpp"

#include "sph/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace sph {

double NeighbourGrid::cellCount(const Bounds& box, double cell) {
    const double cx = std::max(1.0, std::ceil(box.width() / cell));
    const double cy = std::max(1.0, std::ceil(box.height() / cell));
    return cx * cy;
}

void NeighbourGrid::build(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
                          double cell, const Bounds& box, const std::uint32_t* key) {
    if (!(cell > 0.0))
        throw Error("neighbour grid: cell size must be positive");
    x0_ = box.xmin;
    y0_ = box.ymin;
    inv_cell_ = 1.0 / cell;
    // The cell counts are checked as doubles, before the casts to int that they could overflow
    // (a domain of 1e6 m at 1e-4 m cells; a cell of 1e-150 m): a NaN or huge count is refused.
    const double cx = std::max(1.0, std::ceil(box.width() * inv_cell_));
    const double cy = std::max(1.0, std::ceil(box.height() * inv_cell_));
    if (!(cellCount(box, cell) <= kMaxCells))
        throw Error(fmt::format("neighbour grid: domain too large for the kernel support ({:.4g} "
                                "cells); check the geometry and dx",
                                cx * cy));
    nx_ = static_cast<int>(cx);
    ny_ = static_cast<int>(cy);
    const std::size_t ncells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);

    occupied_.clear();
    block_base_.clear();
    block_dense_.clear();
    dense_.clear();
    start_.assign(ncells + 1, 0);
    // The cells of the particles in the grid, in index order: a grid of a few particles among
    // many (the boundary grids skip the fluid) keeps a few. Particles stored in an earlier
    // grid's order come in runs of the same cell: a run's count is added to its cell once (not
    // one increment after another to the same counter).
    std::size_t in_grid = n;
    if (skip)
        for (std::size_t i = 0; i < n; ++i)
            in_grid -= skip[i] != 0;
    cell_of_.resize(in_grid);
    n_built_ = n;
    std::uint32_t* const cell_of = cell_of_.data();
    std::uint32_t* const counts = start_.data();
    const double x0 = x0_, y0 = y0_, inv_cell = inv_cell_;
    const int nx = nx_, ny = ny_;
    std::uint32_t run_cell = 0, run_count = 0;
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (skip && skip[i])
            continue;
        const std::uint32_t c = cellIndex(x[i], y[i], x0, y0, inv_cell, nx, ny);
        cell_of[k++] = c;
        if (c != run_cell) {
            counts[run_cell] += run_count;
            run_cell = c;
            run_count = 0;
        }
        ++run_count;
    }
    counts[run_cell] += run_count;
    // A stable counting sort in place of the offsets: start_[c] the end of cell c, then the
    // particles placed from the last one back, each cell's end moved down to its start (kept in
    // `at` while a run of one cell's particles lasts).
    for (std::size_t c = 1; c < ncells; ++c)
        start_[c] += start_[c - 1];
    start_[ncells] = start_[ncells - 1];
    sorted_.resize(start_[ncells]);
    run_cell = 0;
    std::uint32_t at = start_[0];
    for (std::size_t i = n; i-- > 0;) {
        if (skip && skip[i])
            continue;
        const std::uint32_t c = cell_of[--k];
        if (c != run_cell) {
            start_[run_cell] = at;
            run_cell = c;
            at = start_[c];
        }
        sorted_[--at] = static_cast<std::uint32_t>(i);
    }
    start_[run_cell] = at;
    if (!key)
        return;
    // Each cell's particles by key: an insertion sort, a few particles a cell and, for particles
    // stored in the order of an earlier such sort, most of them already in place.
    for (std::size_t c = 0; c < ncells; ++c) {
        std::uint32_t* const first = sorted_.data() + start_[c];
        std::uint32_t* const last = sorted_.data() + start_[c + 1];
        for (std::uint32_t* p = first + (first != last); p < last; ++p) {
            const std::uint32_t v = *p, kv = key[v];
            std::uint32_t* q = p;
            for (; q > first && key[q[-1]] > kv; --q)
                *q = q[-1];
            *q = v;
        }
    }
}

bool NeighbourGrid::sameCells(const double* x, const double* y, std::size_t n,
                              const std::uint8_t* skip, std::size_t first) const {
    if (n != n_built_ || first > n)
        return false;
    const double x0 = x0_, y0 = y0_, inv_cell = inv_cell_;
    const int nx = nx_, ny = ny_;
    std::size_t k = 0;
    for (std::size_t i = first; i < n; ++i) {
        if (skip && skip[i])
            continue;
        if (k == cell_of_.size() || cellIndex(x[i], y[i], x0, y0, inv_cell, nx, ny) != cell_of_[k])
            return false;
        ++k;
    }
    return k == cell_of_.size();
}

void NeighbourGrid::markOccupied() {
    if (!block_dense_.empty())
        return; // marked since the last build
    const std::size_t ncells = start_.size() - 1;
    occupied_.assign((ncells + 63) / 64, 0);
    // Cell c's 3x3 block (clamped to the grid, as forEachCandidate walks it) holds a particle
    // exactly when c is within one cell of a particle's cell in both directions: each cell
    // that holds particles marks the block around it. From the particles' cells, not by a scan
    // of every cell's block: a grid searched often is mostly empty (the boundary particles'
    // grid, sorted again in a scene with moving walls whenever one of them changes cell: 20 k
    // cells on a flume, of which a few thousand hold a particle), so this is the few
    // particles' work, not the cells'.
    std::uint32_t previous = UINT32_MAX;
    for (const std::uint32_t c : cell_of_) {
        if (c == previous)
            continue; // a run of one cell's particles (stored in a grid's order) marks it once
        previous = c;
        const int cx = static_cast<int>(c % static_cast<std::uint32_t>(nx_));
        const int cy = static_cast<int>(c / static_cast<std::uint32_t>(nx_));
        const int x_lo = std::max(cx - 1, 0), x_hi = std::min(cx + 1, nx_ - 1);
        for (int yy = std::max(cy - 1, 0); yy <= std::min(cy + 1, ny_ - 1); ++yy)
            for (int xx = x_lo; xx <= x_hi; ++xx) {
                const std::size_t m = static_cast<std::size_t>(yy) * nx_ + xx;
                occupied_[m / 64] |= std::uint64_t(1) << (m % 64);
            }
    }
    // The offsets of the cells 0 .. ncells (the end included) by blocks.
    const std::size_t nblocks = ncells / kOffsetBlock + 1;
    block_base_.resize(nblocks);
    block_dense_.resize(nblocks);
    std::vector<std::uint32_t> dense;
    for (std::size_t b = 0; b < nblocks; ++b) {
        const std::size_t first = b * kOffsetBlock;
        const std::size_t last = std::min(first + kOffsetBlock, ncells + 1); // past the block
        block_base_[b] = start_[first];
        if (start_[last - 1] == start_[first]) {
            block_dense_[b] = kConstantBlock;
            continue;
        }
        block_dense_[b] = static_cast<std::uint32_t>(dense.size() / kOffsetBlock);
        dense.insert(dense.end(), start_.begin() + long(first), start_.begin() + long(last));
        dense.resize(dense.size() + (kOffsetBlock - (last - first)), start_[last - 1]);
    }
    dense_ = std::move(dense);
    dense_.shrink_to_fit();
    start_.clear();
    start_.shrink_to_fit();
}

} // namespace sph
