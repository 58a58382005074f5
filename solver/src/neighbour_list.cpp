#include "sph/neighbour_list.hpp"

#include "sph/parallel.hpp"

#include <algorithm>
#include <omp.h>

namespace sph {

bool NeighbourList::update(const double* x, const double* y, std::size_t n,
                           const std::uint8_t* skip, std::size_t skipped, double radius,
                           double skin, const Bounds& box) {
    if (valid_ && n == n_ && skipped == skipped_ && radius == radius_ && skin == skin_) {
        const double limit2 = 0.25 * skin * skin;
        const std::uint32_t* sorted = grid_.sorted().data();
        const auto m = static_cast<std::ptrdiff_t>(xs_.size());
        double moved2 = 0; // a maximum: the same whatever the threads' shares
#pragma omp parallel for schedule(static) reduction(max : moved2) if (m >= kParallelMinParticles)
        for (std::ptrdiff_t kk = 0; kk < m; ++kk) {
            const auto k = static_cast<std::size_t>(kk);
            const std::size_t i = sorted[k];
            if (skip && skip[i])
                continue;
            const double dx = x[i] - xs_[k], dy = y[i] - ys_[k];
            moved2 = std::max(moved2, dx * dx + dy * dy);
        }
        if (moved2 <= limit2)
            return false;
    }
    build(x, y, n, skip, skipped, radius, skin, box);
    return true;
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
                          std::size_t skipped, double radius, double skin, const Bounds& box) {
    const double reach = radius + skin, reach2 = reach * reach;
    grid_.build(x, y, n, skip, reach, box);
    const std::uint32_t* sorted = grid_.sorted().data();
    const auto m = static_cast<std::ptrdiff_t>(grid_.sorted().size());
    xs_.resize(grid_.sorted().size());
    ys_.resize(grid_.sorted().size());
    count_.assign(n, 0);
    first_.resize(n);
    double* __restrict xs = xs_.data();
    double* __restrict ys = ys_.data();
    // One search per particle: each thread appends the lists of its own contiguous range of
    // particles to its own buffer, which then stays the storage of those lists. A particle's
    // list is in grid order whatever the thread count, so the sums over it are too.
#pragma omp parallel
    {
#pragma omp for schedule(static)
        for (std::ptrdiff_t kk = 0; kk < m; ++kk) {
            const auto k = static_cast<std::size_t>(kk);
            xs[k] = x[sorted[k]];
            ys[k] = y[sorted[k]];
        }
        const auto nt = static_cast<std::size_t>(omp_get_num_threads());
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp single
        parts_.resize(nt);
        std::vector<std::uint32_t>& part = parts_[t];
        // The buffer is written through a pointer, with room made for a particle's candidates
        // before its search. From the second build on it starts at the last list plus 10 %
        // (lists change little between builds); the first build counts its entries first. A
        // buffer that is too small, or more than 1.25 times that, is given back before a new
        // one is taken: the buffer is never copied nor held twice (at a million particles the
        // list is 100 MB).
        const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
        const std::size_t last = part.size();
        std::size_t want = last + last / 10;
        if (last == 0) {
            for (std::size_t i = begin; i < end; ++i) {
                if (skip && skip[i])
                    continue;
                const double xi = x[i], yi = y[i];
                grid_.forEachCandidateRun(xi, yi, [&](std::uint32_t b, std::uint32_t e) {
                    for (std::uint32_t k = b; k < e; ++k) {
                        const double dx = xi - xs[k], dy = yi - ys[k];
                        want += static_cast<std::size_t>((dx * dx + dy * dy < reach2) &
                                                         (sorted[k] != i));
                    }
                });
            }
            // A search writes one entry past its list (the candidate after the last one within
            // reach), and the lists are followed by their padding.
            want += 1 + kListPadding;
        }
        if (part.capacity() < want || part.capacity() > want + want / 4)
            std::vector<std::uint32_t>().swap(part);
        part.resize(want);
        std::size_t used = 0;
        for (std::size_t i = begin; i < end; ++i) {
            if (skip && skip[i])
                continue;
            const double xi = x[i], yi = y[i];
            // Room for every candidate (the first build's count is exact: it needs no check).
            if (last > 0) {
                std::size_t candidates = 0;
                grid_.forEachCandidateRun(
                    xi, yi, [&](std::uint32_t b, std::uint32_t e) { candidates += e - b; });
                if (used + candidates + kListPadding > part.size())
                    part.resize(
                        std::max(part.size() + part.size() / 2, used + candidates + kListPadding));
            }
            std::uint32_t* out = part.data() + used;
            std::size_t c = 0;
            // Branch-free: every candidate is written, and the next one overwrites it unless
            // it is within reach (the same test, on the same values, as a search through x, y).
            // In a moving flow which candidates are within reach follows no pattern, and a
            // branch on it was mispredicted often enough to make a build 3 times slower than on
            // the lattice (BM_NeighbourBuild).
            grid_.forEachCandidateRun(xi, yi, [&](std::uint32_t b, std::uint32_t e) {
                for (std::uint32_t k = b; k < e; ++k) {
                    const double dx = xi - xs[k], dy = yi - ys[k];
                    const std::uint32_t j = sorted[k];
                    out[c] = j;
                    c += static_cast<std::size_t>((dx * dx + dy * dy < reach2) & (j != i));
                }
            });
            count_[i] = static_cast<std::uint32_t>(c);
            used += c;
        }
        part.resize(used);
        part.insert(part.end(), kListPadding, 0); // see list(); within the capacity
        const std::uint32_t* list = part.data();  // the buffer no longer moves
        for (std::size_t i = begin; i < end; ++i) {
            first_[i] = list;
            list += count_[i];
        }
    }
    if (skip)
        skip0_.assign(skip, skip + n);
    else
        skip0_.clear();
    n_ = n;
    skipped_ = skipped;
    radius_ = radius;
    skin_ = skin;
    valid_ = true;
    ++builds_;
}

} // namespace sph
