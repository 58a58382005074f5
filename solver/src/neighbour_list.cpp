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
        double moved2 = 0; // a maximum: the same whatever the threads' shares
#pragma omp parallel for schedule(static)                                                          \
    reduction(max                                                                                  \
              : moved2) if (static_cast <std::ptrdiff_t>(n) >= kParallelMinParticles)
        for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(n); ++ii) {
            const auto i = static_cast<std::size_t>(ii);
            if (skip && skip[i])
                continue;
            const double dx = x[i] - x0_[i], dy = y[i] - y0_[i];
            moved2 = std::max(moved2, dx * dx + dy * dy);
        }
        if (moved2 <= limit2)
            return false;
    }
    build(x, y, n, skip, skipped, radius, skin, box);
    return true;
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
    count_.assign(n, 0);
    auto visit = [&](std::size_t i, auto&& emit) {
        if (skip && skip[i])
            return;
        const double xi = x[i], yi = y[i];
        grid_.forEachCandidate(xi, yi, [&](std::size_t j) {
            const double dx = xi - x[j], dy = yi - y[j];
            if (j != i && dx * dx + dy * dy < reach2)
                emit(j);
        });
    };
    // One search per particle: each thread appends the lists of its own contiguous range of
    // particles to its own buffer, which then stays the storage of those lists. A particle's
    // list is in grid order whatever the thread count, so the sums over it are too.
    offset_.resize(n);
    first_.resize(n);
#pragma omp parallel
    {
        const auto nt = static_cast<std::size_t>(omp_get_num_threads());
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp single
        parts_.resize(nt);
        std::vector<std::uint32_t>& part = parts_[t];
        // Grown by push_back, a buffer can hold up to twice its list: from the second build
        // on it is sized to the last list plus 10 % instead (lists change little between
        // builds), which keeps the list's memory near 4 bytes per entry.
        const std::size_t last = part.size();
        if (last > 0 && part.capacity() > last + last / 4) {
            part.clear();
            part.shrink_to_fit();
            part.reserve(last + last / 10);
        }
        part.clear();
        const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
        for (std::size_t i = begin; i < end; ++i) {
            offset_[i] = static_cast<std::uint32_t>(part.size());
            visit(i, [&](std::size_t j) { part.push_back(static_cast<std::uint32_t>(j)); });
            count_[i] = static_cast<std::uint32_t>(part.size()) - offset_[i];
        }
        part.insert(part.end(), kListPadding, 0); // see list()
        for (std::size_t i = begin; i < end; ++i) // the buffer no longer moves
            first_[i] = part.data() + offset_[i];
    }
    x0_.assign(x, x + n);
    y0_.assign(y, y + n);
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
