#include "sph/neighbour_grid.hpp"

#include "sph/error.hpp"

#include "pair_simd.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace sph {

/// build's passes. The particles' cells (and the stretches of particles in the grid between
/// skipped ones) and the runs they come in are the two passes over the particles; the counts,
/// the offsets and the placing go by runs (a run: consecutive particles of one stretch in one
/// cell, and with a key in ascending key order), of which particles stored in an earlier
/// grid's order have about one a cell. The AVX-512 forms compute the same cells (the same
/// subtraction and product, cellOf's comparisons as masks), stretches and runs as the portable
/// ones.
struct NeighbourGrid::Impl {
    struct Geometry {
        double x0, y0, inv_cell;
        int nx, ny;
    };

    /// The cells of the particles [i, n) into cell_of[k ..], all of them in the grid. Returns
    /// the place after the last.
    static std::size_t cells(const double* x, const double* y, std::size_t i, std::size_t n,
                             const Geometry& g, std::uint32_t* cell_of, std::size_t k) {
        for (; i < n; ++i)
            cell_of[k++] = cellIndex(x[i], y[i], g.x0, g.y0, g.inv_cell, g.nx, g.ny);
        return k;
    }

    /// The cells of the particles [i, n) in the grid (skip[i] == 0) into cell_of[k ..], and
    /// each stretch's first particle into stretches (`previous_in`: whether particle i - 1 is
    /// in the grid, kept up to date). Returns the place after the last.
    static std::size_t cellsSkipping(const double* x, const double* y, std::size_t i, std::size_t n,
                                     const std::uint8_t* skip, const Geometry& g,
                                     std::uint32_t* cell_of, std::size_t k, bool& previous_in,
                                     std::vector<Stretch>& stretches) {
        for (; i < n; ++i) {
            if (skip[i]) {
                previous_in = false;
                continue;
            }
            if (!previous_in)
                stretches.push_back({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(i)});
            previous_in = true;
            cell_of[k++] = cellIndex(x[i], y[i], g.x0, g.y0, g.inv_cell, g.nx, g.ny);
        }
        return k;
    }

    /// The places k in [k, m) (k - 1 in the same stretch) where a run starts (another cell than
    /// at k - 1, or a smaller key: keys, indexed by place, may be null) into runs[r ..];
    /// returns the r after the last. Every place is written to runs[r] and kept by advancing r:
    /// no branch on the cells.
    static std::size_t runs(const std::uint32_t* cell_of, const std::uint32_t* keys, std::size_t k,
                            std::size_t m, std::uint32_t* runs_out, std::size_t r) {
        for (; k < m; ++k) {
            runs_out[r] = static_cast<std::uint32_t>(k);
            r += static_cast<std::size_t>((cell_of[k] != cell_of[k - 1]) |
                                          (keys && keys[k] < keys[k - 1]));
        }
        return r;
    }

    /// The counts (counts[c] for c < cells) replaced by their running sums: counts[c] the end
    /// of cell c.
    static void ends(std::uint32_t* counts, std::size_t cells) {
        for (std::size_t c = 1; c < cells; ++c)
            counts[c] += counts[c - 1];
    }

    /// Run q's place in sorted: the end of its cell (counts[c]) moved down by its length to the
    /// run's first place; with the index of its first particle (its first place plus its
    /// stretch's offset; s: past the stretch of run q + 1, kept up to date) and its length.
    struct Placed {
        std::uint32_t at, first, len;
    };
    static Placed placeRun(const std::uint32_t* runs_in, std::size_t q,
                           const std::uint32_t* cell_of, const std::vector<Stretch>& stretches,
                           std::size_t& s, std::uint32_t* counts) {
        const std::uint32_t b = runs_in[q], len = runs_in[q + 1] - b, c = cell_of[b];
        while (stretches[s - 1].place > b)
            --s;
        const std::uint32_t at = counts[c] - len;
        counts[c] = at;
        return {at, b + (stretches[s - 1].index - stretches[s - 1].place), len};
    }

    /// The runs placed from the last one back into sorted (placeRun), their particles'
    /// indices in order.
    static void place(const std::uint32_t* runs_in, std::size_t r, const std::uint32_t* cell_of,
                      const std::vector<Stretch>& stretches, std::uint32_t* counts,
                      std::uint32_t* sorted) {
        std::size_t s = stretches.size();
        for (std::size_t q = r; q-- > 0;) {
            const Placed p = placeRun(runs_in, q, cell_of, stretches, s, counts);
            for (std::uint32_t j = 0; j < p.len; ++j)
                sorted[p.at + j] = p.first + j;
        }
    }

#ifdef SPH_X86_SIMD
    SPH_AVX512_BEGIN
    /// The particles in the grid, skip[i] == 0 for i < n, 32 flags at a time.
    __attribute__((target(SPH_AVX512))) static std::size_t keptAvx512(const std::uint8_t* skip,
                                                                      std::size_t n) {
        std::size_t kept = 0, i = 0;
        for (; i + 32 <= n; i += 32) {
            const __m256i flags = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(skip + i));
            kept += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(
                _mm256_movemask_epi8(_mm256_cmpeq_epi8(flags, _mm256_setzero_si256())))));
        }
        for (; i < n; ++i)
            kept += skip[i] == 0;
        return kept;
    }

    /// cellOf of eight values: 0 where !(v >= 1) (NaN included), cells - 1 where v >= cells - 1
    /// (infinity included), else the truncation, converted only in those lanes.
    __attribute__((target(SPH_AVX512), always_inline)) static inline __m256i
    cellOf8(__m512d v, __m512d last, __m256i last_cell) {
        const __mmask8 from_one = _mm512_cmp_pd_mask(v, _mm512_set1_pd(1.0), _CMP_GE_OQ);
        const __mmask8 below_last = _mm512_cmp_pd_mask(v, last, _CMP_LT_OQ);
        const __m256i inside =
            _mm512_maskz_cvttpd_epi32(static_cast<__mmask8>(from_one & below_last), v);
        return _mm256_mask_mov_epi32(inside, static_cast<__mmask8>(from_one & ~below_last),
                                     last_cell);
    }

    /// The cells of the particles i .. i + 7, cellIndex's row-major combination.
    struct Cells8 {
        __m512d x0, y0, inv_cell, x_last, y_last;
        __m256i nx_last, ny_last, nx;
    };
    __attribute__((target(SPH_AVX512))) static Cells8 cells8(const Geometry& g) {
        return {_mm512_set1_pd(g.x0),
                _mm512_set1_pd(g.y0),
                _mm512_set1_pd(g.inv_cell),
                _mm512_set1_pd(double(g.nx - 1)),
                _mm512_set1_pd(double(g.ny - 1)),
                _mm256_set1_epi32(g.nx - 1),
                _mm256_set1_epi32(g.ny - 1),
                _mm256_set1_epi32(g.nx)};
    }
    __attribute__((target(SPH_AVX512), always_inline)) static inline __m256i
    cellsOf8(const Cells8& v, const double* x, const double* y) {
        const __m512d u = _mm512_mul_pd(_mm512_sub_pd(_mm512_loadu_pd(x), v.x0), v.inv_cell);
        const __m512d w = _mm512_mul_pd(_mm512_sub_pd(_mm512_loadu_pd(y), v.y0), v.inv_cell);
        return _mm256_add_epi32(_mm256_mullo_epi32(cellOf8(w, v.y_last, v.ny_last), v.nx),
                                cellOf8(u, v.x_last, v.nx_last));
    }

    /// cells(), eight particles at a time.
    __attribute__((target(SPH_AVX512))) static void cellsAvx512(const double* x, const double* y,
                                                                std::size_t n, const Geometry& g,
                                                                std::uint32_t* cell_of) {
        const Cells8 v = cells8(g);
        std::size_t i = 0;
        for (; i + 8 <= n; i += 8)
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(cell_of + i), cellsOf8(v, x + i, y + i));
        cells(x, y, i, n, g, cell_of, i);
    }

    /// cellsSkipping(), eight particles at a time while eight more places of cell_of (of
    /// size in_grid) are left: the kept lanes moved to the front by a compress and stored as
    /// one vector, a stretch's start (a kept lane after a skipped one) noted one by one; the
    /// rest by cellsSkipping().
    __attribute__((target(SPH_AVX512))) static void
    cellsSkippingAvx512(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
                        const Geometry& g, std::uint32_t* cell_of, std::size_t in_grid,
                        std::vector<Stretch>& stretches) {
        const Cells8 v = cells8(g);
        std::size_t i = 0, k = 0;
        unsigned previous_in = 0; // bit 0: particle i - 1 is in the grid
        for (; i + 8 <= n && k + 8 <= in_grid; i += 8) {
            const __m256i flags =
                _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(skip + i)));
            const unsigned in = _mm256_testn_epi32_mask(flags, flags);
            unsigned starts = in & ~((in << 1) | previous_in);
            previous_in = in >> 7;
            if (!in)
                continue;
            _mm256_storeu_si256(
                reinterpret_cast<__m256i*>(cell_of + k),
                _mm256_maskz_compress_epi32(static_cast<__mmask8>(in), cellsOf8(v, x + i, y + i)));
            for (; starts; starts &= starts - 1) {
                const unsigned lane = static_cast<unsigned>(__builtin_ctz(starts));
                const unsigned before =
                    static_cast<unsigned>(__builtin_popcount(in & ((1u << lane) - 1)));
                stretches.push_back(
                    {static_cast<std::uint32_t>(k + before), static_cast<std::uint32_t>(i + lane)});
            }
            k += static_cast<std::size_t>(__builtin_popcount(in));
        }
        bool previous = previous_in != 0;
        cellsSkipping(x, y, i, n, skip, g, cell_of, k, previous, stretches);
    }

    /// runs(), sixteen places at a time: the starts as a mask, their places moved to the front
    /// by a compress and stored as one vector (runs has room: r <= k).
    __attribute__((target(SPH_AVX512))) static std::size_t
    runsAvx512(const std::uint32_t* cell_of, const std::uint32_t* keys, std::size_t k,
               std::size_t m, std::uint32_t* runs_out, std::size_t r) {
        const __m512i lanes =
            _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
        for (; k + 16 <= m; k += 16) {
            __mmask16 starts = _mm512_cmpneq_epi32_mask(_mm512_loadu_si512(cell_of + k),
                                                        _mm512_loadu_si512(cell_of + k - 1));
            if (keys)
                starts = static_cast<__mmask16>(
                    starts | _mm512_cmplt_epu32_mask(_mm512_loadu_si512(keys + k),
                                                     _mm512_loadu_si512(keys + k - 1)));
            _mm512_storeu_si512(
                runs_out + r,
                _mm512_maskz_compress_epi32(
                    starts, _mm512_add_epi32(lanes, _mm512_set1_epi32(static_cast<int>(k)))));
            r += static_cast<std::size_t>(__builtin_popcount(starts));
        }
        return runs(cell_of, keys, k, m, runs_out, r);
    }

    /// ends(), sixteen cells at a time: the sum within the vector by four shifted adds, plus
    /// the vector before's last.
    __attribute__((target(SPH_AVX512))) static void endsAvx512(std::uint32_t* counts,
                                                               std::size_t cells) {
        const __m512i zero = _mm512_setzero_si512(), last = _mm512_set1_epi32(15);
        __m512i carry = zero;
        std::size_t c = 0;
        for (; c + 16 <= cells; c += 16) {
            __m512i v = _mm512_loadu_si512(counts + c);
            v = _mm512_add_epi32(v, _mm512_alignr_epi32(v, zero, 15));
            v = _mm512_add_epi32(v, _mm512_alignr_epi32(v, zero, 14));
            v = _mm512_add_epi32(v, _mm512_alignr_epi32(v, zero, 12));
            v = _mm512_add_epi32(v, _mm512_alignr_epi32(v, zero, 8));
            v = _mm512_add_epi32(v, carry);
            _mm512_storeu_si512(counts + c, v);
            carry = _mm512_permutexvar_epi32(last, v);
        }
        std::uint32_t sum = c > 0 ? counts[c - 1] : 0;
        for (; c < cells; ++c)
            counts[c] = sum += counts[c];
    }

    /// place(), each run's indices stored sixteen at a time by masked stores.
    __attribute__((target(SPH_AVX512))) static void
    placeAvx512(const std::uint32_t* runs_in, std::size_t r, const std::uint32_t* cell_of,
                const std::vector<Stretch>& stretches, std::uint32_t* counts,
                std::uint32_t* sorted) {
        const __m512i lanes =
            _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
        std::size_t s = stretches.size();
        for (std::size_t q = r; q-- > 0;) {
            const Placed p = placeRun(runs_in, q, cell_of, stretches, s, counts);
            for (std::uint32_t j = 0; j < p.len; j += 16) {
                const std::uint32_t left = p.len - j;
                const auto in_run = static_cast<__mmask16>(left >= 16 ? 0xffffu : (1u << left) - 1);
                _mm512_mask_storeu_epi32(
                    sorted + p.at + j, in_run,
                    _mm512_add_epi32(lanes, _mm512_set1_epi32(static_cast<int>(p.first + j))));
            }
        }
    }
    SPH_AVX512_END
#endif
};

bool NeighbourGrid::hasVectorPasses() {
#ifdef SPH_X86_SIMD
    return simd::cpuHasAvx512();
#else
    return false;
#endif
}

double NeighbourGrid::cellCount(const Bounds& box, double cell) {
    const double cx = std::max(1.0, std::ceil(box.width() / cell));
    const double cy = std::max(1.0, std::ceil(box.height() / cell));
    return cx * cy;
}

void NeighbourGrid::build(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
                          double cell, const Bounds& box, const std::uint32_t* key, Passes passes) {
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
    // The cells of the particles in the grid, in index order: a grid of a few particles among
    // many (the boundary grids skip the fluid) keeps a few. The stretches of particles in the
    // grid between skipped ones: their first places and indices.
    const bool vector = passes == Passes::Widest && hasVectorPasses();
    std::size_t in_grid = n;
    if (skip) {
#ifdef SPH_X86_SIMD
        if (vector)
            in_grid = Impl::keptAvx512(skip, n);
        else
#endif
            for (std::size_t i = 0; i < n; ++i)
                in_grid -= skip[i] != 0;
    }
    cell_of_.resize(in_grid);
    n_built_ = n;
    std::uint32_t* const cell_of = cell_of_.data();
    const Impl::Geometry g{x0_, y0_, inv_cell_, nx_, ny_};
    stretches_.clear();
    if (in_grid == n) {
        if (n > 0)
            stretches_.push_back({0, 0});
#ifdef SPH_X86_SIMD
        if (vector)
            Impl::cellsAvx512(x, y, n, g, cell_of);
        else
#endif
            Impl::cells(x, y, 0, n, g, cell_of, 0);
    } else {
#ifdef SPH_X86_SIMD
        if (vector)
            Impl::cellsSkippingAvx512(x, y, n, skip, g, cell_of, in_grid, stretches_);
        else
#endif
        {
            bool previous_in = false;
            Impl::cellsSkipping(x, y, 0, n, skip, g, cell_of, 0, previous_in, stretches_);
        }
    }
    // The runs: runs[q] the first place of run q, runs[r] = in_grid. A stretch starts one; within
    // it the keys of places k are key[k + its first index - its first place].
    runs_.resize(in_grid + 1);
    std::uint32_t* const runs = runs_.data();
    std::size_t r = 0;
    for (std::size_t t = 0; t < stretches_.size(); ++t) {
        const std::size_t first = stretches_[t].place;
        const std::size_t end = t + 1 < stretches_.size() ? stretches_[t + 1].place : in_grid;
        const std::uint32_t* const keys =
            key ? key + (stretches_[t].index - stretches_[t].place) : nullptr;
        runs[r++] = static_cast<std::uint32_t>(first);
#ifdef SPH_X86_SIMD
        if (vector)
            r = Impl::runsAvx512(cell_of, keys, first + 1, end, runs, r);
        else
#endif
            r = Impl::runs(cell_of, keys, first + 1, end, runs, r);
    }
    runs[r] = static_cast<std::uint32_t>(in_grid);
    // Each run's count added to its cell; a cell reached by a second run is one whose
    // particles the key may not leave in index order (it is noted again at a third).
    start_.assign(ncells + 1, 0);
    std::uint32_t* const counts = start_.data();
    unsorted_.resize(r);
    std::uint32_t* const unsorted = unsorted_.data();
    std::size_t u = 0;
    for (std::size_t q = 0; q < r; ++q) {
        const std::uint32_t c = cell_of[runs[q]];
        const std::uint32_t before = counts[c];
        counts[c] = before + (runs[q + 1] - runs[q]);
        unsorted[u] = c;
        u += before != 0;
    }
    // A stable counting sort in place of the offsets: start_[c] the end of cell c, then the
    // runs placed from the last one back, each cell's end moved down to its start.
    sorted_.resize(in_grid);
    std::uint32_t* const sorted = sorted_.data();
#ifdef SPH_X86_SIMD
    if (vector) {
        Impl::endsAvx512(counts, ncells);
        counts[ncells] = counts[ncells - 1];
        Impl::placeAvx512(runs, r, cell_of, stretches_, counts, sorted);
    } else
#endif
    {
        Impl::ends(counts, ncells);
        counts[ncells] = counts[ncells - 1];
        Impl::place(runs, r, cell_of, stretches_, counts, sorted);
    }
    if (!key)
        return;
    // The particles of each cell reached by more than one run by key: an insertion sort, a few
    // particles a cell, most of them in place (a cell of one run is in key order).
    for (std::size_t q = 0; q < u; ++q) {
        std::uint32_t* const first = sorted + start_[unsorted[q]];
        std::uint32_t* const last = sorted + start_[unsorted[q] + 1];
        for (std::uint32_t* p = first + 1; p < last; ++p) {
            const std::uint32_t v = *p, kv = key[v];
            std::uint32_t* q2 = p;
            for (; q2 > first && key[q2[-1]] > kv; --q2)
                *q2 = q2[-1];
            *q2 = v;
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
