#include "sph/neighbour_grid.hpp"

#include "sph/error.hpp"
#include "sph/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <omp.h>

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
    start_.resize(ncells + 1);
    cell_of_.resize(n);
    // A counting sort by cell, each cell's particles in index order, then (with a key) each
    // cell's particles sorted by key. On a team: each thread finds the cells of its own range of
    // particles and counts them in its own counts, over the span of cells they fall in; the
    // counts give each thread its places in each cell after those of the threads before it
    // (the ranges' order is the index order), so the sort is the same stable sort whatever the
    // thread count. Particles numbered in grid order fill spans that barely overlap; when a
    // thread's span is wider than its share of the cells plus twice its particles (a few
    // particles scattered over a large grid), and on a team of one, the sort is the serial
    // counting sort.
    const std::size_t max_threads = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
    if (counts_.size() < max_threads)
        counts_.resize(max_threads);
    struct Share {
        std::uint32_t lo, hi; // the span of cells of a thread's particles (lo > hi: none)
        bool wide;            // too wide to count over
        std::size_t placed;   // the particles of its range of cells
    };
    std::vector<Share> shares(max_threads);
    std::size_t total = 0;
    detail::syncedTeam(
        static_cast<std::ptrdiff_t>(n) >= kParallelMinParticles,
        [&](std::size_t t, std::size_t nt, const auto& sync) {
            const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
            std::uint32_t lo = kOutside, hi = 0;
            for (std::size_t i = begin; i < end; ++i) {
                if (skip && skip[i]) {
                    cell_of_[i] = kOutside;
                    continue;
                }
                const auto c = static_cast<std::uint32_t>(
                    static_cast<std::size_t>(cellY(y[i])) * nx_ + cellX(x[i]));
                cell_of_[i] = c;
                lo = std::min(lo, c);
                hi = std::max(hi, c);
            }
            const bool wide = lo <= hi && hi - lo >= ncells / nt + 2 * (end - begin);
            std::vector<std::uint32_t>& mine = counts_[t];
            if (nt > 1 && lo <= hi && !wide) {
                mine.assign(hi - lo + 1, 0);
                for (std::size_t i = begin; i < end; ++i)
                    if (cell_of_[i] != kOutside)
                        ++mine[cell_of_[i] - lo];
            }
            shares[t] = {lo, hi, wide, 0};
            sync();
            bool serial = nt < 2;
            for (std::size_t u = 0; u < nt; ++u)
                serial = serial || shares[u].wide;
            if (serial) {
                if (t == 0)
                    total = countSerially(n, ncells);
            } else {
                // Each thread a range of cells: their particles, then their offsets, and each
                // thread's first place in each of them.
                const std::size_t c_begin = ncells * t / nt, c_end = ncells * (t + 1) / nt;
                const auto each_count = [&](std::size_t c, auto&& f) {
                    for (std::size_t u = 0; u < nt; ++u)
                        if (c >= shares[u].lo && c <= shares[u].hi)
                            f(counts_[u][c - shares[u].lo]);
                };
                std::size_t placed = 0;
                for (std::size_t c = c_begin; c < c_end; ++c)
                    each_count(c, [&](std::uint32_t k) { placed += k; });
                shares[t].placed = placed;
                sync();
                std::size_t offset = 0;
                for (std::size_t u = 0; u < t; ++u)
                    offset += shares[u].placed;
                for (std::size_t c = c_begin; c < c_end; ++c) {
                    start_[c] = static_cast<std::uint32_t>(offset);
                    each_count(c, [&](std::uint32_t& k) {
                        const std::size_t first = offset;
                        offset += k;
                        k = static_cast<std::uint32_t>(first);
                    });
                }
                if (t + 1 == nt) {
                    start_[ncells] = static_cast<std::uint32_t>(offset);
                    total = offset;
                    sorted_.resize(total);
                }
                sync();
                for (std::size_t i = begin; i < end; ++i)
                    if (cell_of_[i] != kOutside)
                        sorted_[mine[cell_of_[i] - lo]++] = static_cast<std::uint32_t>(i);
            }
            if (!key)
                return;
            sync();
            // Each thread the cells whose particles start in its share of the places.
            const auto first_cell = [&](std::size_t u) {
                const auto place = static_cast<std::uint32_t>(total * u / nt);
                return static_cast<std::size_t>(
                    std::lower_bound(start_.begin(), start_.end() - 1, place) - start_.begin());
            };
            sortCells(first_cell(t), t + 1 == nt ? ncells : first_cell(t + 1), key);
        });
}

std::size_t NeighbourGrid::countSerially(std::size_t n, std::size_t ncells) {
    std::fill(start_.begin(), start_.end(), 0u);
    for (std::size_t i = 0; i < n; ++i)
        if (cell_of_[i] != kOutside)
            ++start_[cell_of_[i] + 1];
    for (std::size_t c = 0; c < ncells; ++c)
        start_[c + 1] += start_[c];
    sorted_.resize(start_[ncells]);
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
        if (cell_of_[i] != kOutside)
            sorted_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
    return start_[ncells];
}

void NeighbourGrid::sortCells(std::size_t c_begin, std::size_t c_end, const std::uint32_t* key) {
    // Each cell's particles by key: an insertion sort, a few particles a cell and, for particles
    // stored in the order of an earlier such sort, most of them already in place.
    for (std::size_t c = c_begin; c < c_end; ++c) {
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

void NeighbourGrid::markOccupied() {
    if (!block_dense_.empty())
        return; // marked since the last build
    const std::size_t ncells = start_.size() - 1;
    occupied_.assign((ncells + 63) / 64, 0);
    for (int cy = 0; cy < ny_; ++cy)
        for (int cx = 0; cx < nx_; ++cx) {
            // The block forEachCandidate walks around cell (cx, cy), clamped to the grid.
            const int x_lo = std::max(cx - 1, 0), x_hi = std::min(cx + 1, nx_ - 1);
            bool any = false;
            for (int yy = std::max(cy - 1, 0); yy <= std::min(cy + 1, ny_ - 1); ++yy) {
                const std::size_t row = static_cast<std::size_t>(yy) * nx_;
                any = any || start_[row + x_hi + 1] > start_[row + x_lo];
            }
            const std::size_t c = static_cast<std::size_t>(cy) * nx_ + cx;
            occupied_[c / 64] |= std::uint64_t(any) << (c % 64);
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
    // The build's scratch too, which can be as large as start_.
    std::vector<std::uint32_t>().swap(cell_of_);
    counts_.clear();
}

} // namespace sph
