#pragma once
// Cell-linked list for fixed-radius neighbour search. Cells are square with side = kernel support,
// so every neighbour of a particle lies in the 3x3 block of cells around it. Particles are sorted
// into cells by a stable counting sort, so the visiting order is fixed by the positions alone,
// which keeps every gather loop bitwise reproducible for any thread count.
#include "sph/snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace sph {

class NeighbourGrid {
public:
    /// The passes build runs: the AVX-512 ones where the CPU has them (Widest), or the portable
    /// ones everywhere; both give the same grid (a test compares them).
    enum class Passes { Widest, Portable };
    /// Sorts the particles [0, n) into cells of side `cell` covering `box`. Particles outside the
    /// box are clamped into its edge cells, which keeps the search exact (clamping never moves two
    /// particles more than one cell apart if they were within one cell) but slower there.
    /// Particles with skip[i] != 0 are left out (skip may be null). Within a cell the particles
    /// are in index order, or in the order of key[i] when a key is given (distinct values, e.g.
    /// the particles' ids).
    void build(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
               double cell, const Bounds& box, const std::uint32_t* key = nullptr,
               Passes passes = Passes::Widest);
    /// Whether Passes::Widest runs the AVX-512 passes on this CPU and build.
    static bool hasVectorPasses();

    /// Whether build(x, y, n, skip, ...) again, with this grid's cell and box, no key and the
    /// same skip flags as its last build (the caller's to ensure; a grid built without a key
    /// and not renumbered since), would give the grid as it stands: the same n and every particle
    /// in the grid in the cell it is in. A caller whose particles mostly stay in their cells (the
    /// boundary particles of a scene with moving walls, asked at every evaluation) then keeps the
    /// grid and its marks: one pass over the particles instead of the build's passes over them and
    /// over every cell. The particles before `first` are skipped ones (skip[i] != 0 there, as
    /// the fluid is in the boundary grids) and not looked at.
    bool sameCells(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
                   std::size_t first = 0) const;

    /// The most cells a grid may have (a larger box is refused by build).
    static constexpr double kMaxCells = 50'000'000;
    /// The cells a grid of side `cell` over `box` needs, as a double (NaN or huge for boxes the
    /// int cell indices could not hold), so callers can refuse a geometry before building.
    static double cellCount(const Bounds& box, double cell);

    /// Marks the cells whose 3x3 block holds a particle (a bit a cell), for a grid searched much
    /// more often than it is built, most often where it is empty (the boundary particles' grid),
    /// and keeps the cells' offsets in a compact form until the next build: blocks of
    /// kOffsetBlock cells in which no particle starts hold one offset, the others all theirs (the
    /// same offsets, so the same runs: a grid of a few particles along the walls of a large box
    /// keeps some 0.25 bytes a cell instead of 5).
    void markOccupied();
    static constexpr std::size_t kOffsetBlock = 64;
    /// False when forEachCandidate(px, py, f) would call f for no particle: after
    /// markOccupied() one lookup, before it always true.
    bool hasCandidates(double px, double py) const {
        if (occupied_.empty())
            return true;
        const std::size_t c = cellIndex(px, py, x0_, y0_, inv_cell_, nx_, ny_);
        return (occupied_[c / 64] >> (c % 64)) & 1u;
    }
    /// Calls f(j) for every particle j in the 3x3 cells around (px, py), including the particle
    /// itself if it is in the grid. The caller does the distance test.
    template <class F> void forEachCandidate(double px, double py, F&& f) const {
        forEachCandidateRun(px, py, [&](std::uint32_t begin, std::uint32_t end) {
            for (std::uint32_t k = begin; k < end; ++k)
                f(static_cast<std::size_t>(sorted_[k]));
        });
    }
    /// The same candidates as runs of the grid order: f(begin, end) for each row of the 3x3
    /// block, whose particles are sorted()[begin .. end), in the order forEachCandidate visits
    /// them. For loops over copies of the particles' data kept in grid order.
    template <class F> void forEachCandidateRun(double px, double py, F&& f) const {
        const int cx = cellX(px), cy = cellY(py);
        const int x_lo = std::max(cx - 1, 0), x_hi = std::min(cx + 1, nx_ - 1);
        for (int yy = std::max(cy - 1, 0); yy <= std::min(cy + 1, ny_ - 1); ++yy) {
            const std::size_t row = static_cast<std::size_t>(yy) * nx_;
            f(start(row + x_lo), start(row + x_hi + 1));
        }
    }
    /// The candidates after the particle of place `rank` in sorted() (at (px, py), in the grid),
    /// as runs of the grid order: the rest of its own row of the 3x3 block from the next place
    /// on, then the row above. Every candidate before it comes in the runs of the particles
    /// before it, so each pair is in one run of one of the two.
    template <class F>
    void forEachForwardRun(double px, double py, std::uint32_t rank, F&& f) const {
        const ForwardRuns r = forwardRuns(px, py);
        f(rank + 1, r.own_end);
        if (r.next_begin != r.next_end)
            f(r.next_begin, r.next_end);
    }
    /// What forEachForwardRun gives every particle of one cell: the cell's particles are
    /// sorted()[begin(cell) .. cell_end), and a particle at place k of them has the runs [k + 1,
    /// own_end) and [next_begin, next_end) (empty when the cell is in the top row). A loop over
    /// the grid's order takes it once a cell instead of twice a particle.
    struct ForwardRuns {
        std::uint32_t cell_end, own_end, next_begin, next_end;
    };
    /// forEachForwardRun's runs for the cell of (px, py), a particle's position in the grid.
    ForwardRuns forwardRuns(double px, double py) const {
        const int cx = cellX(px), cy = cellY(py);
        const int x_lo = std::max(cx - 1, 0), x_hi = std::min(cx + 1, nx_ - 1);
        const std::size_t row = static_cast<std::size_t>(cy) * nx_;
        ForwardRuns r{start(row + cx + 1), start(row + x_hi + 1), 0, 0};
        if (cy + 1 < ny_) {
            const std::size_t next = row + nx_;
            r.next_begin = start(next + x_lo);
            r.next_end = start(next + x_hi + 1);
        }
        return r;
    }
    /// How many candidates forEachCandidate(px, py, f) visits: the room a search around the
    /// point needs.
    std::size_t candidateCount(double px, double py) const {
        std::size_t n = 0;
        forEachCandidateRun(px, py,
                            [&](std::uint32_t begin, std::uint32_t end) { n += end - begin; });
        return n;
    }
    /// The same grid for particles renumbered into its order (particle sorted()[k] now numbered
    /// k, those outside the grid after them): sorted()[k] = k, the cells as they were.
    void renumbered() {
        for (std::size_t k = 0; k < sorted_.size(); ++k)
            sorted_[k] = static_cast<std::uint32_t>(k);
    }
    /// The particles in the grid, grouped by cell (row by row), in index (or key) order within a
    /// cell.
    const std::vector<std::uint32_t>& sorted() const { return sorted_; }
    /// Rows of cells (along y); row r's particles are sorted()[rowBegin(r) .. rowBegin(r + 1)).
    int rows() const { return ny_; }
    std::uint32_t rowBegin(int row) const { return start(static_cast<std::size_t>(row) * nx_); }
    /// Where share `share` of `shares` of the rows starts when the rows are shared by their
    /// particles (the flow fills some rows and leaves others empty): the first row whose
    /// particles start at or after share / shares of the grid's, rows() for share == shares.
    /// Successive shares hold successive particles, so a thread that takes rows
    /// [rowShareStart(t, nt), rowShareStart(t + 1, nt)) takes about the particles forRanges
    /// gives it.
    int rowShareStart(std::size_t share, std::size_t shares) const {
        if (share >= shares)
            return ny_;
        const auto first = static_cast<std::uint32_t>(sorted_.size() * share / shares);
        int lo = 0, hi = ny_;
        while (lo < hi) {
            const int mid = lo + (hi - lo) / 2;
            if (rowBegin(mid) < first)
                lo = mid + 1;
            else
                hi = mid;
        }
        return lo;
    }
    /// Cells in a row (along x); the cell in column cx of row cy is cy * columns() + cx, and its
    /// particles are sorted()[cellBegin(cell) .. cellBegin(cell + 1)).
    int columns() const { return nx_; }
    std::uint32_t cellBegin(std::size_t cell) const { return start(cell); }
    /// The column and row of the cell build puts a particle at (px, py) in (clamped into the
    /// grid as build clamps).
    int column(double px) const { return cellX(px); }
    int row(double py) const { return cellY(py); }
    /// Where the cells are: two grids of the same geometry put every point in the same cell.
    struct Geometry {
        double x0, y0, inv_cell;
        int nx, ny;
        bool operator==(const Geometry&) const = default;
    };
    Geometry geometry() const { return {x0_, y0_, inv_cell_, nx_, ny_}; }

private:
    // The cell floor((p - origin) / cell) clamped to [0, cells - 1], without the floor: below
    // 1 the cell is 0 and from there on the floor is the truncation, and floor(v) < k for an
    // integer k where v < k. NaN compares false both ways and lands in cell 0: the guards report
    // it after the step.
    static int cellOf(double v, int cells) {
        if (!(v >= 1.0))
            return 0;
        return v < double(cells - 1) ? static_cast<int>(v) : cells - 1;
    }
    int cellX(double px) const { return cellOf((px - x0_) * inv_cell_, nx_); }
    int cellY(double py) const { return cellOf((py - y0_) * inv_cell_, ny_); }
    /// The cell of the point, row by row: build's and sameCells' arithmetic (the grid's
    /// values as arguments, so that build's loop keeps them in registers).
    static std::uint32_t cellIndex(double px, double py, double x0, double y0, double inv_cell,
                                   int nx, int ny) {
        return static_cast<std::uint32_t>(
            static_cast<std::size_t>(cellOf((py - y0) * inv_cell, ny)) * nx +
            cellOf((px - x0) * inv_cell, nx));
    }

    /// The offset into sorted_ of cell c's first particle (c = ncells: the end).
    std::uint32_t start(std::size_t c) const {
        if (block_dense_.empty())
            return start_[c];
        const std::uint32_t d = block_dense_[c / kOffsetBlock];
        return d == kConstantBlock ? block_base_[c / kOffsetBlock]
                                   : dense_[std::size_t(d) * kOffsetBlock + c % kOffsetBlock];
    }
    static constexpr std::uint32_t kConstantBlock = UINT32_MAX;

    double x0_ = 0, y0_ = 0, inv_cell_ = 1;
    int nx_ = 1, ny_ = 1;
    std::vector<std::uint32_t> start_;  ///< nx*ny + 1 offsets into sorted_
    std::vector<std::uint32_t> sorted_; ///< particle indices grouped by cell
    /// The cells of the particles in the grid, in index order (build; markOccupied and
    /// sameCells read them).
    std::vector<std::uint32_t> cell_of_;
    std::size_t n_built_ = 0; ///< build's n
    /// build's scratch, kept for the next build: the first place in cell_of_ of each run of
    /// particles in one cell (and, with a key, in ascending key order) and in_grid after them;
    /// the cells whose particles the key may not leave in index order; the first place and
    /// index of each stretch of particles in the grid between skipped ones.
    std::vector<std::uint32_t> runs_, unsorted_;
    struct Stretch {
        std::uint32_t place, index;
    };
    std::vector<Stretch> stretches_;
    struct Impl; // build's passes (neighbour_grid.cpp)
    friend struct Impl;
    std::vector<std::uint64_t> occupied_; ///< see markOccupied, bit c % 64 of word c / 64
    /// The compact offsets (markOccupied; empty: start_ holds them): block b's offsets are
    /// all block_base_[b] where block_dense_[b] = kConstantBlock, else dense_[block_dense_[b] *
    /// kOffsetBlock ..].
    std::vector<std::uint32_t> block_base_, block_dense_, dense_;
};

} // namespace sph
