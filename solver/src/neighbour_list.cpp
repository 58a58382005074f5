#include "sph/neighbour_list.hpp"

#include "sph/error.hpp"
#include "sph/parallel.hpp"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <fmt/format.h>
#include <new>
#include <omp.h>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(SPH_NO_ISA_CLONES)
#define SPH_SEARCH_AVX2 1
#include <immintrin.h>
#endif

namespace sph {

#if defined(__linux__)
namespace {
/// Buffers from this size on are mappings of their own, which mremap grows and shrinks in place
/// or moves without a copy. glibc's realloc does the same for the chunks it maps, but which
/// those are depends on its threshold, which it raises to the size of each mapped chunk freed
/// (Simulation fixes it; a library caller may not): a buffer below it is a heap chunk, which
/// realloc may copy and so hold twice. Below this size, malloc's.
constexpr std::size_t kMappedBytes = std::size_t(1) << 16;

std::size_t pageBytes(std::size_t bytes) {
    static const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
    return (bytes + page - 1) / page * page;
}
} // namespace

EntryBuffer::~EntryBuffer() {
    const std::size_t bytes = capacity_ * sizeof(std::uint32_t);
    if (bytes >= kMappedBytes)
        munmap(data_, pageBytes(bytes));
    else
        std::free(data_);
}

void EntryBuffer::reallocate(std::size_t n) {
    const std::size_t old_bytes = capacity_ * sizeof(std::uint32_t);
    if (n > SIZE_MAX / sizeof(std::uint32_t) / 2)
        throw std::bad_alloc();
    const std::size_t bytes = n * sizeof(std::uint32_t);
    const std::size_t keep = std::min(size_, n) * sizeof(std::uint32_t);
    const bool was_mapped = old_bytes >= kMappedBytes, mapped = bytes >= kMappedBytes;
    void* p = nullptr;
    if (was_mapped && mapped) {
        p = pageBytes(bytes) == pageBytes(old_bytes)
                ? data_
                : mremap(data_, pageBytes(old_bytes), pageBytes(bytes), MREMAP_MAYMOVE);
        if (p == MAP_FAILED)
            throw std::bad_alloc();
    } else if (mapped) { // from malloc's (or none) to a mapping: the small buffer copied
        p = mmap(nullptr, pageBytes(bytes), PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1,
                 0);
        if (p == MAP_FAILED)
            throw std::bad_alloc();
        if (keep > 0)
            std::memcpy(p, data_, keep);
        std::free(data_);
    } else { // to malloc's (or none), from either
        if (bytes > 0) {
            p = std::malloc(bytes);
            if (!p)
                throw std::bad_alloc();
            if (keep > 0)
                std::memcpy(p, data_, keep);
        }
        if (was_mapped)
            munmap(data_, pageBytes(old_bytes));
        else
            std::free(data_);
    }
    data_ = static_cast<std::uint32_t*>(p);
    capacity_ = n;
    size_ = std::min(size_, n);
}
#else
EntryBuffer::~EntryBuffer() {
    std::free(data_);
}

void EntryBuffer::reallocate(std::size_t n) {
    if (n > SIZE_MAX / sizeof(std::uint32_t) / 2)
        throw std::bad_alloc();
    void* p = nullptr;
    if (n > 0) {
        p = std::realloc(data_, n * sizeof(std::uint32_t));
        if (!p)
            throw std::bad_alloc();
    } else
        std::free(data_);
    data_ = static_cast<std::uint32_t*>(p);
    capacity_ = n;
    size_ = std::min(size_, n);
}
#endif

namespace {

/// One candidate at a time, branch-free: every candidate is written, and the next one
/// overwrites it unless it is within reach. In a moving flow which candidates are within reach
/// follows no pattern, so a branch on it would be mispredicted often (BM_NeighbourBuild
/// measures the build on the lattice and on a moving flow).
std::size_t searchRunScalar(double xi, double yi, std::uint32_t self, const double* xs,
                            const double* ys, const std::uint32_t* sorted, std::uint32_t begin,
                            std::uint32_t end, double reach2, std::uint32_t* out, std::size_t c) {
    for (std::uint32_t k = begin; k < end; ++k) {
        const double dx = xi - xs[k], dy = yi - ys[k];
        const std::uint32_t j = sorted[k];
        out[c] = j;
        c += static_cast<std::size_t>((dx * dx + dy * dy < reach2) & (j != self));
    }
    return c;
}

#ifdef SPH_SEARCH_AVX2
/// Byte shuffles that move the kept lanes of four 32-bit indices (bit l of the mask: lane l
/// kept) to the front, in order.
struct CompressTable {
    alignas(16) std::uint8_t bytes[16][16] = {};
    constexpr CompressTable() {
        for (int mask = 0; mask < 16; ++mask) {
            int out = 0;
            for (int lane = 0; lane < 4; ++lane)
                if (mask & (1 << lane)) {
                    for (int b = 0; b < 4; ++b)
                        bytes[mask][4 * out + b] = static_cast<std::uint8_t>(4 * lane + b);
                    ++out;
                }
        }
    }
};
constexpr CompressTable kCompress;

/// Four candidates at a time: the same squared distances (a product each, then their sum, no
/// fused multiply-add: the scalar form's arithmetic), their test as a 4-bit mask, and the kept
/// indices moved to the front by one shuffle and stored as one vector; the rest of the run
/// one at a time.
__attribute__((target("avx2"))) std::size_t
searchRunAvx2(double xi, double yi, std::uint32_t self, const double* xs, const double* ys,
              const std::uint32_t* sorted, std::uint32_t begin, std::uint32_t end, double reach2,
              std::uint32_t* out, std::size_t c) {
    const __m256d vx = _mm256_set1_pd(xi), vy = _mm256_set1_pd(yi);
    const __m256d vr2 = _mm256_set1_pd(reach2);
    const __m128i vself = _mm_set1_epi32(static_cast<int>(self));
    std::uint32_t k = begin;
    for (; k + 4 <= end; k += 4) {
        const __m256d dx = _mm256_sub_pd(vx, _mm256_loadu_pd(xs + k));
        const __m256d dy = _mm256_sub_pd(vy, _mm256_loadu_pd(ys + k));
        const __m256d r2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
        const int near = _mm256_movemask_pd(_mm256_cmp_pd(r2, vr2, _CMP_LT_OQ));
        const __m128i j = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sorted + k));
        const int is_self = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(j, vself)));
        const int keep = near & ~is_self;
        const __m128i shuffle =
            _mm_load_si128(reinterpret_cast<const __m128i*>(kCompress.bytes[keep]));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + c), _mm_shuffle_epi8(j, shuffle));
        c += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(keep)));
    }
    return searchRunScalar(xi, yi, self, xs, ys, sorted, k, end, reach2, out, c);
}

/// Eight candidates at a time in AVX-512: the same squared distances and test as a mask, the
/// kept indices moved to the front by one compress and stored (those alone, by a masked
/// store); the run's last one to seven candidates through masked loads, which read nothing
/// past the run.
__attribute__((target("avx2,avx512f,avx512vl"))) std::size_t
searchRunAvx512(double xi, double yi, std::uint32_t self, const double* xs, const double* ys,
                const std::uint32_t* sorted, std::uint32_t begin, std::uint32_t end, double reach2,
                std::uint32_t* out, std::size_t c) {
    const __m512d vx = _mm512_set1_pd(xi), vy = _mm512_set1_pd(yi);
    const __m512d vr2 = _mm512_set1_pd(reach2);
    const __m256i vself = _mm256_set1_epi32(static_cast<int>(self));
    for (std::uint32_t k = begin; k < end; k += 8) {
        const std::uint32_t left = end - k;
        const auto in_run = static_cast<__mmask8>(left >= 8 ? 0xffu : (1u << left) - 1);
        const __m512d dx = _mm512_sub_pd(vx, _mm512_maskz_loadu_pd(in_run, xs + k));
        const __m512d dy = _mm512_sub_pd(vy, _mm512_maskz_loadu_pd(in_run, ys + k));
        const __m512d r2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
        const __mmask8 near = _mm512_mask_cmp_pd_mask(in_run, r2, vr2, _CMP_LT_OQ);
        const __m256i j = _mm256_maskz_loadu_epi32(in_run, sorted + k);
        const __mmask8 keep = _mm256_mask_cmpneq_epi32_mask(near, j, vself);
        const unsigned kept = static_cast<unsigned>(__builtin_popcount(keep));
        _mm256_mask_storeu_epi32(out + c, static_cast<__mmask8>((1u << kept) - 1),
                                 _mm256_maskz_compress_epi32(keep, j));
        c += kept;
    }
    return c;
}

// __builtin_cpu_init first: this initialiser may run before the one that fills in the CPU's
// features.
const bool kHaveAvx2 = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
const bool kHaveAvx512 =
    kHaveAvx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
#endif

} // namespace

bool canSearchWith(SearchForm form) {
#ifdef SPH_SEARCH_AVX2
    return form == SearchForm::Scalar || form == SearchForm::Widest ||
           (form == SearchForm::Avx2 && kHaveAvx2) || (form == SearchForm::Avx512 && kHaveAvx512);
#else
    return form == SearchForm::Scalar || form == SearchForm::Widest;
#endif
}

namespace {

using SearchFn = std::size_t (*)(double, double, std::uint32_t, const double*, const double*,
                                 const std::uint32_t*, std::uint32_t, std::uint32_t, double,
                                 std::uint32_t*, std::size_t);

/// The search searchRun runs for `form` (chosen once for a build's many runs).
SearchFn searchFor(SearchForm form) {
#ifdef SPH_SEARCH_AVX2
    if ((form == SearchForm::Widest || form == SearchForm::Avx512) && kHaveAvx512)
        return &searchRunAvx512;
    if ((form == SearchForm::Widest || form == SearchForm::Avx2) && kHaveAvx2)
        return &searchRunAvx2;
#else
    (void)form;
#endif
    return &searchRunScalar;
}

} // namespace

std::size_t searchRun(double xi, double yi, std::uint32_t self, const double* xs, const double* ys,
                      const std::uint32_t* sorted, std::uint32_t begin, std::uint32_t end,
                      double reach2, std::uint32_t* out, std::size_t c, SearchForm form) {
    return searchFor(form)(xi, yi, self, xs, ys, sorted, begin, end, reach2, out, c);
}

bool NeighbourList::update(const double* x, const double* y, std::size_t n,
                           const std::uint8_t* skip, std::size_t skipped, double radius,
                           double skin, const Bounds& box) {
    if (!stale(x, y, n, skip, skipped, radius, skin))
        return false;
    build(x, y, n, skip, skipped, radius, skin, box);
    return true;
}

bool NeighbourList::stale(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
                          std::size_t skipped, double radius, double skin) const {
    if (!(valid_ && n == n_ && skipped == skipped_ && radius == radius_ && skin == skin_))
        return true;
    return stale(x, y, n, skip, skipped, radius, skin, displacements(x, y, skip));
}

bool NeighbourList::stale(const double* x, const double* y, std::size_t n,
                          const std::uint8_t* /*skip: `moved` left the skipped out*/,
                          std::size_t skipped, double radius, double skin,
                          const Displacements& moved) const {
    if (!(valid_ && n == n_ && skipped == skipped_ && radius == radius_ && skin == skin_))
        return true;
    // Every particle within skin / 2: no pair's distance can have shrunk by the skin, the
    // absolute rule holds and so does the relative one.
    const double moved2 = moved.moved2;
    if (!(moved2 > 0.25 * skin * skin))
        return false;
    if (rule_ == Rule::Absolute)
        return true;
    // Two particles in cells three or more apart were more than two cells (2 radius + 2 skin)
    // apart at the build: they need displacements differing by radius + 2 skin, which two of
    // at most half of that each cannot.
    const double far = 0.5 * (radius + 2.0 * skin);
    if (moved2 > far * far)
        return true;
    // The whole flow's box: every two cells' boxes lie within it, and every displacement within
    // (mx, my) of zero (staleRelative's tests, each passed when these are).
    const double sx = moved.xhi - moved.xlo, sy = moved.yhi - moved.ylo;
    const double mx = std::max(-moved.xlo, moved.xhi), my = std::max(-moved.ylo, moved.yhi);
    if (sx * sx + sy * sy <= skin * skin &&
        (near_fixed_.empty() || mx * mx + my * my <= skin * skin))
        return false;
    return staleRelative(x, y, skin);
}

void NeighbourList::Displacements::add(const Displacements& o) {
    moved2 = std::max(moved2, o.moved2);
    xlo = std::min(xlo, o.xlo);
    xhi = std::max(xhi, o.xhi);
    ylo = std::min(ylo, o.ylo);
    yhi = std::max(yhi, o.yhi);
}

namespace {
/// A double's bits as an integer in the doubles' order (-0 just below +0): the sign bit kept,
/// the other bits flipped for a negative value. Its own inverse.
inline std::int64_t orderedBits(std::int64_t bits) {
    return bits ^ ((bits >> 63) & INT64_MAX);
}

/// Displacements over places [begin, end) of particles stored in the grid's order (skip null:
/// none skipped): the largest squared length from the bits of the non-negative doubles
/// (raiseSquaredLengthBits, as the step's maxima), a NaN and a skipped particle's as +0, and the
/// box as integer minima and maxima of orderedBits, a NaN and a skipped particle's as the
/// integers' ends. The loop vectorises without a branch.
template <bool kSkip>
SPH_ISA_CLONES void displacementsInOrder(std::size_t begin, std::size_t end,
                                         const double* __restrict x, const double* __restrict y,
                                         const double* __restrict xs, const double* __restrict ys,
                                         const std::uint8_t* __restrict skip,
                                         NeighbourList::Displacements& out) {
    std::int64_t best = 0; // the bits of +0.0
    std::int64_t xlo = INT64_MAX, xhi = INT64_MIN, ylo = INT64_MAX, yhi = INT64_MIN;
    for (std::size_t k = begin; k < end; ++k) {
        const double dx = x[k] - xs[k], dy = y[k] - ys[k];
        const std::uint64_t in = kSkip ? inFlowMask(skip[k]) : ~std::uint64_t(0);
        raiseSquaredLengthBits(dx, dy, in, best);
        const auto ok_x =
            static_cast<std::int64_t>(in & (0 - static_cast<std::uint64_t>(dx == dx)));
        const auto ok_y =
            static_cast<std::int64_t>(in & (0 - static_cast<std::uint64_t>(dy == dy)));
        const std::int64_t ox = orderedBits(std::bit_cast<std::int64_t>(dx));
        const std::int64_t oy = orderedBits(std::bit_cast<std::int64_t>(dy));
        xlo = std::min(xlo, (ox & ok_x) | (INT64_MAX & ~ok_x));
        xhi = std::max(xhi, (ox & ok_x) | (INT64_MIN & ~ok_x));
        ylo = std::min(ylo, (oy & ok_y) | (INT64_MAX & ~ok_y));
        yhi = std::max(yhi, (oy & ok_y) | (INT64_MIN & ~ok_y));
    }
    out.moved2 = std::max(out.moved2, std::bit_cast<double>(best));
    const auto value = [](std::int64_t o) { return std::bit_cast<double>(orderedBits(o)); };
    if (xlo <= xhi) {
        out.xlo = std::min(out.xlo, value(xlo));
        out.xhi = std::max(out.xhi, value(xhi));
    }
    if (ylo <= yhi) {
        out.ylo = std::min(out.ylo, value(ylo));
        out.yhi = std::max(out.yhi, value(yhi));
    }
}

void displacementsInOrder(std::size_t begin, std::size_t end, const double* x, const double* y,
                          const double* xs, const double* ys, const std::uint8_t* skip,
                          NeighbourList::Displacements& out) {
    if (skip)
        displacementsInOrder<true>(begin, end, x, y, xs, ys, skip, out);
    else
        displacementsInOrder<false>(begin, end, x, y, xs, ys, skip, out);
}
} // namespace

NeighbourList::Displacements NeighbourList::moved(std::size_t begin, std::size_t end,
                                                  const double* x, const double* y,
                                                  const std::uint8_t* skip) const {
    Displacements d;
    // The particles after the grid's are skipped ones (stored last).
    end = std::min(end, xs_.size());
    if (begin < end)
        displacementsInOrder(begin, end, x, y, xs_.data(), ys_.data(), skip, d);
    return d;
}

NeighbourList::Displacements NeighbourList::displacements(const double* x, const double* y,
                                                          const std::uint8_t* skip) const {
    const std::uint32_t* sorted = grid_.sorted().data();
    const double* xs = xs_.data();
    const double* ys = ys_.data();
    const std::size_t m = xs_.size();
    const auto combined = [](Displacements a, const Displacements& b) {
        a.add(b);
        return a;
    };
    // The particles in the grid's order (sorted()[k] = k, ranks() empty), or not.
    if (rank_.empty())
        return reduceOverRanges(
            m, Displacements{},
            [&](std::size_t begin, std::size_t end) { return moved(begin, end, x, y, skip); },
            combined);
    return reduceOverRanges(
        m, Displacements{},
        [&](std::size_t begin, std::size_t end) {
            Displacements d;
            for (std::size_t k = begin; k < end; ++k) {
                const std::size_t i = sorted[k];
                if (skip && skip[i])
                    continue;
                const double dx = x[i] - xs[k], dy = y[i] - ys[k];
                d.moved2 = std::max(d.moved2, dx * dx + dy * dy); // a NaN left out
                if (dx == dx) {
                    d.xlo = std::min(d.xlo, dx);
                    d.xhi = std::max(d.xhi, dx);
                }
                if (dy == dy) {
                    d.ylo = std::min(d.ylo, dy);
                    d.yhi = std::max(d.yhi, dy);
                }
            }
            return d;
        },
        combined);
}

namespace {
/// The bounding boxes of the displacements of one row of cells' particles, one entry a cell
/// (xlo > xhi: no particle).
struct BoxRow {
    std::vector<double> xlo, xhi, ylo, yhi;
    int first = 0, last = -1; ///< the first and last cells holding particles
    void resize(std::size_t cols) {
        for (auto* v : {&xlo, &xhi, &ylo, &yhi})
            v->resize(cols);
    }
};

/// How two cells' displacements may differ: cells next to each other (or one cell with itself)
/// by the skin in all (the vector's length); cells two apart along an axis, whose particles were
/// a cell (radius + skin) apart along it, by the skin along that axis; two apart along both, by
/// the skin along either.
enum class Apart { Next, TwoAlongX, TwoAlongY, TwoAlongBoth };
constexpr Apart kAparts[] = {Apart::Next, Apart::TwoAlongX, Apart::TwoAlongY, Apart::TwoAlongBoth};

/// How far apart two cells are, from whether they are two apart along x and along y (otherwise
/// next to each other, or the same cell).
constexpr Apart apartOf(bool two_x, bool two_y) {
    return two_x && two_y ? Apart::TwoAlongBoth
           : two_x        ? Apart::TwoAlongX
           : two_y        ? Apart::TwoAlongY
                          : Apart::Next;
}

/// The bit of NeighbourList::near_fixed_ that marks a cell `apart` from one holding a fixed point.
constexpr std::uint8_t bitOf(Apart apart) {
    return static_cast<std::uint8_t>(1u << static_cast<unsigned>(apart));
}

/// Whether displacements that differ by up to sx along x and sy along y may have closed a pair
/// of particles in cells `kApart` apart: 1 or 0, without a branch.
template <Apart kApart> inline int closes(double sx, double sy, double skin) {
    if constexpr (kApart == Apart::Next)
        return sx * sx + sy * sy > skin * skin;
    else if constexpr (kApart == Apart::TwoAlongX)
        return sx > skin;
    else if constexpr (kApart == Apart::TwoAlongY)
        return sy > skin;
    else // the particles need more than the skin along both axes
        return (sx > skin) & (sy > skin);
}
inline int closes(Apart apart, double sx, double sy, double skin) {
    switch (apart) {
    case Apart::Next:
        return closes<Apart::Next>(sx, sy, skin);
    case Apart::TwoAlongX:
        return closes<Apart::TwoAlongX>(sx, sy, skin);
    case Apart::TwoAlongY:
        return closes<Apart::TwoAlongY>(sx, sy, skin);
    case Apart::TwoAlongBoth:
        return closes<Apart::TwoAlongBoth>(sx, sy, skin);
    }
    return 1;
}

/// Whether any cell c of row a in [lo, hi) and cell c + dc of row b, both holding particles,
/// have displacements that differ by more than `kApart` allows (the bounding boxes' largest
/// differences). One pass over the columns without a branch, which the compiler vectorises.
template <Apart kApart>
SPH_ISA_CLONES bool spreadBeyond(std::ptrdiff_t lo, std::ptrdiff_t hi, const double* __restrict axl,
                                 const double* __restrict axh, const double* __restrict ayl,
                                 const double* __restrict ayh, const double* __restrict bxl,
                                 const double* __restrict bxh, const double* __restrict byl,
                                 const double* __restrict byh, double skin) {
    int beyond = 0;
    for (std::ptrdiff_t c = lo; c < hi; ++c) {
        const double sx = std::max(axh[c] - bxl[c], bxh[c] - axl[c]);
        const double sy = std::max(ayh[c] - byl[c], byh[c] - ayl[c]);
        beyond |= (axl[c] <= axh[c]) & (bxl[c] <= bxh[c]) & closes<kApart>(sx, sy, skin);
    }
    return beyond != 0;
}

bool spreadBeyond(Apart apart, std::ptrdiff_t lo, std::ptrdiff_t hi, const BoxRow& a,
                  const BoxRow& b, std::ptrdiff_t dc, double skin) {
    const auto run = [&](auto f) {
        return f(lo, hi, a.xlo.data(), a.xhi.data(), a.ylo.data(), a.yhi.data(), b.xlo.data() + dc,
                 b.xhi.data() + dc, b.ylo.data() + dc, b.yhi.data() + dc, skin);
    };
    switch (apart) {
    case Apart::Next:
        return run(spreadBeyond<Apart::Next>);
    case Apart::TwoAlongX:
        return run(spreadBeyond<Apart::TwoAlongX>);
    case Apart::TwoAlongY:
        return run(spreadBeyond<Apart::TwoAlongY>);
    case Apart::TwoAlongBoth:
        return run(spreadBeyond<Apart::TwoAlongBoth>);
    }
    return true;
}
} // namespace

bool NeighbourList::staleRelative(const double* x, const double* y, double skin) const {
    const NeighbourGrid& grid = grid_;
    const std::uint32_t* sorted = grid.sorted().data();
    const double* xs = xs_.data();
    const double* ys = ys_.data();
    const int cols = grid.columns();
    const auto ucols = static_cast<std::size_t>(cols);
    const bool in_order = rank_.empty(); // sorted[k] = k
    const std::uint8_t* near_fixed = near_fixed_.empty() ? nullptr : near_fixed_.data();
    bool stale = false; // an OR: the same whatever the threads' shares
#pragma omp parallel reduction(|| : stale) if (xs_.size() >= kParallelMinParticles)
    {
        const int nt = omp_get_num_threads(), t = omp_get_thread_num();
        // Rows shared by their particles (the flow fills some rows and leaves others empty).
        const int r_begin =
            grid.rowShareStart(static_cast<std::size_t>(t), static_cast<std::size_t>(nt));
        const int r_end =
            grid.rowShareStart(static_cast<std::size_t>(t) + 1, static_cast<std::size_t>(nt));
        // The boxes of rows r - 2, r - 1 and r: row q in ring[q mod 3].
        thread_local BoxRow ring[3];
        for (BoxRow& b : ring)
            b.resize(ucols);
        const auto boxRow = [&](int r) {
            BoxRow& out = ring[r % 3];
            const std::size_t row = static_cast<std::size_t>(r) * ucols;
            std::uint32_t k = grid.cellBegin(row);
            out.first = cols;
            out.last = -1;
            if (k == grid.cellBegin(row + ucols))
                return;
            for (std::size_t c = 0; c < ucols; ++c) {
                const std::uint32_t end = grid.cellBegin(row + c + 1);
                double xlo = 1.0, xhi = 0.0, ylo = 1.0, yhi = 0.0;
                if (k < end) {
                    out.first = std::min(out.first, static_cast<int>(c));
                    out.last = static_cast<int>(c);
                    const std::size_t i = in_order ? k : sorted[k];
                    xlo = xhi = x[i] - xs[k];
                    ylo = yhi = y[i] - ys[k];
                    for (++k; k < end; ++k) {
                        const std::size_t j = in_order ? k : sorted[k];
                        const double dx = x[j] - xs[k], dy = y[j] - ys[k];
                        xlo = std::min(xlo, dx);
                        xhi = std::max(xhi, dx);
                        ylo = std::min(ylo, dy);
                        yhi = std::max(yhi, dy);
                    }
                }
                out.xlo[c] = xlo;
                out.xhi[c] = xhi;
                out.ylo[c] = ylo;
                out.yhi[c] = yhi;
            }
        };
        for (int r = std::max(r_begin - 2, 0); r < r_begin; ++r)
            boxRow(r);
        for (int r = r_begin; r < r_end && !stale; ++r) {
            boxRow(r);
            const BoxRow& a = ring[r % 3];
            if (a.first > a.last)
                continue; // no particle in the row (its boxes not written)
            // Each fixed point's neighbourhood: the displacements, against a point that does not
            // move, as Apart allows for the cells it is in.
            if (near_fixed) {
                const std::uint8_t* near = near_fixed + static_cast<std::size_t>(r) * ucols;
                for (int c = a.first; c <= a.last && !stale; ++c) {
                    if (near[c] == 0 || !(a.xlo[c] <= a.xhi[c]))
                        continue;
                    // The differences from a displacement of zero.
                    const double mx = std::max(-a.xlo[c], a.xhi[c]);
                    const double my = std::max(-a.ylo[c], a.yhi[c]);
                    for (const Apart apart : kAparts)
                        stale = stale || ((near[c] & bitOf(apart)) && closes(apart, mx, my, skin));
                }
            }
            // Each cell against itself, the two after it in its row and the five around its
            // column in each of the two rows below: every two cells at most two apart, once.
            for (int dr = 0; dr <= 2 && r - dr >= 0 && !stale; ++dr) {
                const BoxRow& b = ring[(r - dr) % 3];
                for (int dc = dr == 0 ? 0 : -2; dc <= 2 && !stale; ++dc) {
                    const Apart apart = apartOf(dc == -2 || dc == 2, dr == 2);
                    // Cell c of row r against cell c + dc of row r - dr, where both hold
                    // particles.
                    const std::ptrdiff_t lo = std::max({0, -dc, a.first, b.first - dc});
                    const std::ptrdiff_t hi =
                        std::min({cols, cols - dc, a.last + 1, b.last + 1 - dc});
                    if (lo >= hi)
                        continue;
                    stale = spreadBeyond(apart, lo, hi, a, b, dc, skin);
                }
            }
        }
    }
    return stale;
}

void NeighbourList::setFixedPoints(const std::vector<double>& x, const std::vector<double>& y) {
    fixed_x_ = x;
    fixed_y_ = y;
    fixed_x_.resize(std::min(x.size(), y.size()));
    fixed_y_.resize(fixed_x_.size());
    near_fixed_.clear(); // made again for the new points
    if (valid_)
        markFixed();
}

void NeighbourList::markFixed() {
    if (fixed_x_.empty()) {
        near_fixed_.clear();
        return;
    }
    // The marks of the last build serve again for a grid of the same geometry.
    if (!near_fixed_.empty() && grid_.geometry() == marked_for_)
        return;
    marked_for_ = grid_.geometry();
    const int rows = grid_.rows(), cols = grid_.columns();
    near_fixed_.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), 0);
    for (std::size_t p = 0; p < fixed_x_.size(); ++p) {
        const int cx = grid_.column(fixed_x_[p]), cy = grid_.row(fixed_y_[p]);
        for (int r = std::max(cy - 2, 0); r <= std::min(cy + 2, rows - 1); ++r)
            for (int c = std::max(cx - 2, 0); c <= std::min(cx + 2, cols - 1); ++c)
                near_fixed_[static_cast<std::size_t>(r) * cols + c] |=
                    bitOf(apartOf(c == cx - 2 || c == cx + 2, r == cy - 2 || r == cy + 2));
    }
}

void NeighbourList::gridOrder(const double* x, const double* y, std::size_t n,
                              const std::uint8_t* skip, double radius, double skin,
                              const Bounds& box, const std::uint32_t* key,
                              std::vector<std::uint32_t>& order) {
    valid_ = false;
    full_valid_ = false;
    grid_.build(x, y, n, skip, radius + skin, box, key);
    n_ordered_ = n;
    ordered_reach_ = radius + skin;
    ordered_box_ = box;
    order.assign(grid_.sorted().begin(), grid_.sorted().end());
    const std::size_t in_grid = order.size();
    if (in_grid != n) {
        for (std::size_t i = 0; i < n; ++i)
            if (skip && skip[i])
                order.push_back(static_cast<std::uint32_t>(i));
        if (key)
            std::sort(order.begin() + static_cast<std::ptrdiff_t>(in_grid), order.end(),
                      [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
    }
    order_checks_.clear();
    if (n == 0)
        return;
    const std::size_t checks = std::min(n, kOrderChecks);
    for (std::size_t c = 0; c < checks; ++c) {
        const std::size_t place = checks == 1 ? 0 : c * (n - 1) / (checks - 1);
        order_checks_.push_back({place, x[order[place]], y[order[place]]});
    }
}

void NeighbourList::checkRenumbered(const double* x, const double* y, std::size_t n, double reach,
                                    const Bounds& box) const {
    // Bit for bit, so that NaN positions (skipped particles) compare equal to themselves.
    const auto same = [](double a, double b) {
        return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
    };
    if (!same(reach, ordered_reach_) || !same(box.xmin, ordered_box_.xmin) ||
        !same(box.ymin, ordered_box_.ymin) || !same(box.xmax, ordered_box_.xmax) ||
        !same(box.ymax, ordered_box_.ymax))
        throw Error(fmt::format(
            "neighbour list: the build after gridOrder was asked for reach {} over [{}, {}] x "
            "[{}, {}], but gridOrder sorted for reach {} over [{}, {}] x [{}, {}] (an internal "
            "error: build with gridOrder's radius, skin and box)",
            reach, box.xmin, box.xmax, box.ymin, box.ymax, ordered_reach_, ordered_box_.xmin,
            ordered_box_.xmax, ordered_box_.ymin, ordered_box_.ymax));
    for (const OrderCheck& c : order_checks_)
        if (!same(x[c.place], c.x) || !same(y[c.place], c.y))
            throw Error(fmt::format(
                "neighbour list: the build after gridOrder was given particle {} of {} at ({}, "
                "{}), but gridOrder put the particle at ({}, {}) there (an internal error: "
                "renumber the particles by gridOrder's order, new index k for order[k], before "
                "the build)",
                c.place, n, x[c.place], y[c.place], c.x, c.y));
}

NeighbourList::State NeighbourList::state() const {
    State st{{}, {}, skip0_, skipped_, valid_};
    if (!valid_)
        return st;
    // Back to particle order; a skipped particle's entry is 0 (a build never reads it).
    st.x0.assign(n_, 0.0);
    st.y0.assign(n_, 0.0);
    const std::vector<std::uint32_t>& sorted = grid_.sorted();
    for (std::size_t k = 0; k < sorted.size(); ++k) {
        st.x0[sorted[k]] = xs_[k];
        st.y0[sorted[k]] = ys_[k];
    }
    return st;
}

void NeighbourList::restore(const State& st, double radius, double skin, const Bounds& box) {
    if (!st.valid) {
        valid_ = false;
        return;
    }
    build(st.x0.data(), st.y0.data(), st.x0.size(), st.skip.empty() ? nullptr : st.skip.data(),
          st.skipped, radius, skin, box);
}

void NeighbourList::build(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
                          std::size_t skipped, double radius, double skin, const Bounds& box,
                          const TeamWork* work) {
    const double reach = radius + skin, reach2 = reach * reach;
    // Particles renumbered into gridOrder's grid: the grid's order is the index order
    // (sorted[k] = k for the particles in the grid), so x, y are the build positions in grid
    // order as they are, and a particle's place is its index.
    const bool in_order = n_ordered_ == n && n > 0;
    n_ordered_ = 0; // gridOrder's order serves this build alone, even one that throws below
    if (in_order) {
        checkRenumbered(x, y, n, reach, box);
        grid_.renumbered();
    } else
        grid_.build(x, y, n, skip, reach, box);
    const std::uint32_t* sorted = grid_.sorted().data();
    const std::size_t m = grid_.sorted().size();
    xs_.resize(m);
    ys_.resize(m);
    count_.resize(n); // every entry written below
    first_.resize(n);
    if (in_order)
        std::vector<std::uint32_t>().swap(rank_); // the identity (see ranks())
    else
        rank_.assign(n, 0);
    double* __restrict xs = xs_.data();
    double* __restrict ys = ys_.data();
    std::uint32_t* __restrict rank = rank_.data();
    // The searches read the positions in grid order: x, y themselves when the particles are in
    // it, else the copies xs, ys (all of them made before any search).
    const double* gx = in_order ? x : xs;
    const double* gy = in_order ? y : ys;
    const SearchFn search = searchFor(SearchForm::Widest);
    // One buffer a thread, made before the team starts (no thread waits for another's).
    const auto max_team = static_cast<std::size_t>(std::max(omp_get_max_threads(), 1));
    if (parts_.size() < max_team)
        parts_.resize(max_team);
    std::size_t team = 1;
    // One search per particle: each thread appends the lists of its own contiguous range of
    // particles to its own buffer, which then stays the storage of those lists. A particle's
    // list is in grid order whatever the thread count, so the sums over it are too.
#pragma omp parallel
    {
        const auto nt = static_cast<std::size_t>(omp_get_num_threads());
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
        if (t == 0)
            team = nt;
        const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
        if (work && work->ranges)
            work->ranges(begin, end);
        if (in_order) {
            // This thread's own places, which no search reads: no wait for the other threads.
            for (std::size_t k = begin; k < std::min(end, m); ++k) {
                xs[k] = x[k];
                ys[k] = y[k];
            }
        } else {
#pragma omp for schedule(static)
            for (std::ptrdiff_t kk = 0; kk < static_cast<std::ptrdiff_t>(m); ++kk) {
                const auto k = static_cast<std::size_t>(kk);
                xs[k] = x[sorted[k]];
                ys[k] = y[sorted[k]];
                rank[sorted[k]] = static_cast<std::uint32_t>(k);
            }
        }
        const auto place = [&](std::size_t i) {
            return in_order ? static_cast<std::uint32_t>(i) : rank[i];
        };
        EntryBuffer& part = parts_[t];
        // The buffer is written through a pointer, with room made for a particle's candidates
        // before its search. From the second build on it starts at the last list plus 10 %
        // (lists change little between builds); the first build counts its entries first. A
        // buffer that is too small, or more than 1.25 times that, is made that size by
        // EntryBuffer::reallocate: a large one is never copied nor held twice (at a million
        // particles the list is 100 MB), and keeps the pages it has.
        const std::size_t last = part.size();
        std::size_t want = last + last / 10;
        if (last == 0) {
            // The same search, into a scratch buffer grown to the longest run, counted.
            std::vector<std::uint32_t> scratch;
            for (std::size_t i = begin; i < end; ++i) {
                if (skip && skip[i])
                    continue;
                const double xi = x[i], yi = y[i];
                grid_.forEachForwardRun(xi, yi, place(i), [&](std::uint32_t b, std::uint32_t e) {
                    if (scratch.size() < e - b + kSearchOverwrite)
                        scratch.resize(e - b + kSearchOverwrite);
                    want += searchRun(xi, yi, static_cast<std::uint32_t>(i), gx, gy, sorted, b, e,
                                      reach2, scratch.data(), 0);
                });
            }
            // A search writes up to kSearchOverwrite entries past its list (candidates after
            // the last one within reach), and the lists are followed by their padding.
            want += kSearchOverwrite + kListPadding;
        }
        if (part.capacity() < want || part.capacity() > want + want / 4)
            part.reallocate(want);
        part.resize(want);
        std::size_t used = 0;
        std::uint32_t* out = part.data();
        std::size_t c = 0;
        // Particle i's search in the run [b, e) of the grid's order, its list so far c entries
        // at out.
        const auto run = [&](std::size_t i, std::uint32_t b, std::uint32_t e) {
            // Room for every candidate of the run (the first build's count is exact: it needs
            // no check).
            static_assert(kSearchOverwrite <= kListPadding);
            const std::size_t need = used + c + (e - b) + kListPadding;
            if (last > 0 && need > part.size()) {
                part.resize(std::max(part.size() + part.size() / 2, need));
                out = part.data() + used;
            }
            c = search(x[i], y[i], static_cast<std::uint32_t>(i), gx, gy, sorted, b, e, reach2, out,
                       c);
        };
        if (in_order) {
            // Places in index order: the runs of each cell's particles taken once a cell (the
            // runs forEachForwardRun gives them; the particles after the grid's, skipped, none),
            // room for both runs' candidates made at once.
            NeighbourGrid::ForwardRuns cell{0, 0, 0, 0};
            for (std::size_t i = begin; i < end; ++i) {
                std::size_t kept = 0;
                if (i < m) {
                    if (i >= cell.cell_end)
                        cell = grid_.forwardRuns(x[i], y[i]);
                    const auto self = static_cast<std::uint32_t>(i);
                    const std::size_t need = used + (cell.own_end - self - 1) +
                                             (cell.next_end - cell.next_begin) + kListPadding;
                    if (last > 0 && need > part.size())
                        part.resize(std::max(part.size() + part.size() / 2, need));
                    std::uint32_t* const at = part.data() + used;
                    const double xi = x[i], yi = y[i];
                    kept =
                        search(xi, yi, self, x, y, sorted, self + 1, cell.own_end, reach2, at, 0);
                    kept = search(xi, yi, self, x, y, sorted, cell.next_begin, cell.next_end,
                                  reach2, at, kept);
                }
                count_[i] = static_cast<std::uint32_t>(kept);
                used += kept;
            }
        } else {
            for (std::size_t i = begin; i < end; ++i) {
                c = 0;
                if (!(skip && skip[i])) {
                    out = part.data() + used;
                    grid_.forEachForwardRun(
                        x[i], y[i], rank[i],
                        [&](std::uint32_t b, std::uint32_t e) { run(i, b, e); });
                }
                count_[i] = static_cast<std::uint32_t>(c);
                used += c;
            }
        }
        part.resize(used);
        part.append(kListPadding, pad_);         // see list(); within the capacity
        const std::uint32_t* list = part.data(); // the buffer no longer moves
        for (std::size_t i = begin; i < end; ++i) {
            first_[i] = list;
            list += count_[i];
        }
        if (work && work->after)
            work->after(gx, gy);
    }
    parts_.resize(team); // the buffers of a larger team given back
    if (skip)
        skip0_.assign(skip, skip + n);
    else
        skip0_.clear();
    n_ = n;
    skipped_ = skipped;
    radius_ = radius;
    skin_ = skin;
    valid_ = true;
    full_valid_ = false;
    ++builds_;
    markFixed();
}

void PairRowShares::prepare(const NeighbourList& list) {
    const NeighbourGrid& grid = list.grid();
    const int rows = grid.rows();
    const auto urows = static_cast<std::size_t>(rows);
    if (!(grid.geometry() == geometry_) || cost_.size() != urows) {
        // A new grid: each row's entries and particles (a particle's record, sums and rates
        // taken as four entries), at about a nanosecond an entry, so that the first times
        // measured on this grid blend with them.
        constexpr double kSecondsPerEntry = 1e-9, kEntriesPerParticle = 4;
        const std::uint32_t* sorted = grid.sorted().data();
        const bool in_order = list.ranks().empty();
        cost_.assign(urows, 0.0);
        for (int r = 0; r < rows; ++r) {
            double entries = 0;
            for (std::uint32_t k = grid.rowBegin(r), e = grid.rowBegin(r + 1); k < e; ++k)
                entries += kEntriesPerParticle + double(list.count(in_order ? k : sorted[k]));
            cost_[static_cast<std::size_t>(r)] = kSecondsPerEntry * entries;
        }
        geometry_ = grid.geometry();
    }
    for (auto& w : prefix_)
        w.assign(urows + 1, 0.0);
    double sum[2] = {0, 0};
    for (std::size_t r = 0; r < urows; ++r) {
        sum[r & 1] += cost_[r];
        prefix_[0][r + 1] = sum[0];
        prefix_[1][r + 1] = sum[1];
    }
}

int PairRowShares::nearest(int phase, double target) const {
    const std::vector<double>& w = prefix_[phase];
    const int rows = static_cast<int>(w.size()) - 1;
    // The phase's rows are those of its parity, and w[r] the cost of those before r: the
    // boundary is the row of that parity whose cost before it is nearest the target.
    int r = static_cast<int>(std::lower_bound(w.begin(), w.end(), target) - w.begin());
    r += (r ^ phase) & 1; // the first row of the parity with w[r] >= target
    if (r >= 2 && (r > rows || target - w[static_cast<std::size_t>(r - 2)] <
                                   w[static_cast<std::size_t>(std::min(r, rows))] - target))
        r -= 2;
    return std::min(r, rows);
}

int PairRowShares::start(int phase, std::size_t t, std::size_t nt) const {
    const int rows = this->rows();
    if (rows <= 0)
        return 0;
    if (t == 0)
        return phase < rows ? phase : rows;
    if (t >= nt)
        return rows;
    if (phase == 0)
        return nearest(0, prefix_[0].back() * double(t) / double(nt));
    // No barrier between the phases (ownRows): the second phase's boundaries make each
    // thread's cost over both phases nearest its part of the whole, each at or after the one
    // before.
    const double all = prefix_[0].back() + prefix_[1].back();
    int r = start(1, 0, nt);
    for (std::size_t u = 1; u <= t; ++u) {
        const double before = prefix_[0][static_cast<std::size_t>(start(0, u, nt))];
        const double target =
            std::clamp(all * double(u) / double(nt) - before, 0.0, prefix_[1].back());
        r = std::max(r, nearest(1, target));
    }
    return r;
}

const NeighbourList::Full& NeighbourList::full() const {
    if (full_valid_)
        return full_;
    // Particle j's entries: the particles i whose forward lists hold j, walked in the grid's
    // order (so in that order, and all placed before j is reached), then j's forward list.
    const std::size_t n = valid_ ? n_ : 0;
    std::vector<std::size_t>& begin = full_.begin_;
    begin.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        begin[i + 1] += count_[i];
        for (std::size_t k = 0; k < count_[i]; ++k)
            ++begin[first_[i][k] + 1];
    }
    for (std::size_t i = 0; i < n; ++i)
        begin[i + 1] += begin[i];
    full_.entries_.resize(begin[n]);
    std::vector<std::size_t> fill(begin.begin(), begin.end() - 1);
    for (const std::uint32_t i : grid_.sorted()) {
        for (std::size_t k = 0; k < count_[i]; ++k)
            full_.entries_[fill[first_[i][k]]++] = i;
        std::copy_n(first_[i], count_[i], full_.entries_.begin() + fill[i]);
    }
    full_valid_ = true;
    return full_;
}

} // namespace sph
