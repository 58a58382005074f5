#include "sph/neighbour_list.hpp"

#include "sph/error.hpp"
#include "sph/parallel.hpp"

#include <algorithm>
#include <bit>
#include <fmt/format.h>
#include <omp.h>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(SPH_NO_ISA_CLONES)
#define SPH_SEARCH_AVX2 1
#include <immintrin.h>
#endif

namespace sph {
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
    const double limit2 = 0.25 * skin * skin;
    const std::uint32_t* sorted = grid_.sorted().data();
    const double* xs = xs_.data();
    const double* ys = ys_.data();
    const auto m = static_cast<std::ptrdiff_t>(xs_.size());
    double moved2 = 0; // a maximum: the same whatever the threads' shares
#pragma omp parallel for schedule(static) reduction(max : moved2) if (m >= kParallelMinParticles)
    for (std::ptrdiff_t kk = 0; kk < m; ++kk) {
        const auto k = static_cast<std::size_t>(kk);
        const std::size_t i = sorted[k];
        if (skip && skip[i])
            continue;
        const double dx = x[i] - xs[k], dy = y[i] - ys[k];
        moved2 = std::max(moved2, dx * dx + dy * dy);
    }
    return moved2 > limit2;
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
        std::vector<std::uint32_t>& part = parts_[t];
        // The buffer is written through a pointer, with room made for a particle's candidates
        // before its search. From the second build on it starts at the last list plus 10 %
        // (lists change little between builds); the first build counts its entries first. A
        // buffer that is too small, or more than 1.25 times that, is given back before a new
        // one is taken: the buffer is never copied nor held twice (at a million particles the
        // list is 100 MB).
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
            std::vector<std::uint32_t>().swap(part);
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
        part.insert(part.end(), kListPadding, pad_); // see list(); within the capacity
        const std::uint32_t* list = part.data();     // the buffer no longer moves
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
