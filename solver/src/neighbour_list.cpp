#include "sph/neighbour_list.hpp"

namespace sph {

bool NeighbourList::update(const double* x, const double* y, std::size_t n,
                           const std::uint8_t* skip, std::size_t skipped, double radius,
                           double skin, const Bounds& box) {
    if (valid_ && n == n_ && skipped == skipped_ && radius == radius_ && skin == skin_) {
        const double limit2 = 0.25 * skin * skin;
        double moved2 = 0;
        for (std::size_t i = 0; i < n; ++i) {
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
    const auto ni = static_cast<std::ptrdiff_t>(n);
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
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t ii = 0; ii < ni; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        std::uint32_t c = 0;
        visit(i, [&](std::size_t) { ++c; });
        count_[i] = c;
    }
    start_.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i)
        start_[i + 1] = start_[i] + count_[i];
    list_.resize(start_[n]);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t ii = 0; ii < ni; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        std::uint32_t k = start_[i];
        visit(i, [&](std::size_t j) { list_[k++] = static_cast<std::uint32_t>(j); });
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
