#include "sph/neighbour_grid.hpp"

#include "sph/error.hpp"

namespace sph {

void NeighbourGrid::build(const double* x, const double* y, std::size_t n, const std::uint8_t* skip,
                          double cell, const Bounds& box) {
    if (!(cell > 0.0))
        throw Error("neighbour grid: cell size must be positive");
    x0_ = box.xmin;
    y0_ = box.ymin;
    inv_cell_ = 1.0 / cell;
    nx_ = std::max(1, static_cast<int>(std::ceil(box.width() * inv_cell_)));
    ny_ = std::max(1, static_cast<int>(std::ceil(box.height() * inv_cell_)));
    const std::size_t ncells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
    if (ncells > 50'000'000)
        throw Error("neighbour grid: domain too large for the kernel support (" +
                    std::to_string(ncells) + " cells); check the geometry and dx");

    start_.assign(ncells + 1, 0);
    cell_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (skip && skip[i]) {
            cell_of_[i] = UINT32_MAX;
            continue;
        }
        const auto c =
            static_cast<std::uint32_t>(static_cast<std::size_t>(cellY(y[i])) * nx_ + cellX(x[i]));
        cell_of_[i] = c;
        ++start_[c + 1];
    }
    for (std::size_t c = 0; c < ncells; ++c)
        start_[c + 1] += start_[c];
    sorted_.resize(start_[ncells]);
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
        if (cell_of_[i] == UINT32_MAX)
            continue;
        sorted_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
    }
}

} // namespace sph
