// Cell-list neighbour search against brute force (reference: the O(N^2) definition).
#include "sph/neighbour_grid.hpp"

#include <algorithm>
#include <gtest/gtest.h>
#include <random>
#include <set>

namespace {

std::set<std::size_t> brute(const std::vector<double>& x, const std::vector<double>& y,
                            std::size_t i, double radius) {
    std::set<std::size_t> out;
    for (std::size_t j = 0; j < x.size(); ++j)
        if (j != i && std::hypot(x[i] - x[j], y[i] - y[j]) < radius)
            out.insert(j);
    return out;
}

std::set<std::size_t> grid(const sph::NeighbourGrid& g, const std::vector<double>& x,
                           const std::vector<double>& y, std::size_t i, double radius) {
    std::set<std::size_t> out;
    g.forEachCandidate(x[i], y[i], [&](std::size_t j) {
        if (j != i && std::hypot(x[i] - x[j], y[i] - y[j]) < radius)
            out.insert(j);
    });
    return out;
}

TEST(NeighbourGrid, MatchesBruteForceRandom) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> ux(0.0, 1.0), uy(0.0, 0.6);
    std::vector<double> x(2000), y(2000);
    for (std::size_t i = 0; i < x.size(); ++i) {
        x[i] = ux(rng);
        y[i] = uy(rng);
    }
    const double radius = 0.026;
    sph::NeighbourGrid g;
    g.build(x.data(), y.data(), x.size(), nullptr, radius, {0, 0, 1, 0.6});
    for (std::size_t i = 0; i < x.size(); ++i)
        ASSERT_EQ(grid(g, x, y, i, radius), brute(x, y, i, radius)) << "particle " << i;
}

TEST(NeighbourGrid, ParticlesOnCellEdgesAndOutsideTheBox) {
    // A lattice whose spacing divides the cell size: many particles sit exactly on cell edges.
    // Some lie outside the box (clamped into edge cells): the search must stay exact.
    const double cell = 0.02;
    std::vector<double> x, y;
    for (int i = -3; i <= 53; ++i)
        for (int j = -3; j <= 23; ++j) {
            x.push_back(i * 0.01);
            y.push_back(j * 0.01);
        }
    sph::NeighbourGrid g;
    g.build(x.data(), y.data(), x.size(), nullptr, cell, {0, 0, 0.5, 0.2});
    for (std::size_t i = 0; i < x.size(); ++i)
        ASSERT_EQ(grid(g, x, y, i, cell), brute(x, y, i, cell)) << "particle " << i;
}

TEST(NeighbourGrid, SkippedParticlesAreNotFound) {
    std::vector<double> x{0.1, 0.105, 0.11}, y{0.1, 0.1, 0.1};
    std::vector<std::uint8_t> skip{0, 1, 0};
    sph::NeighbourGrid g;
    g.build(x.data(), y.data(), x.size(), skip.data(), 0.05, {0, 0, 1, 1});
    std::vector<std::size_t> seen;
    g.forEachCandidate(0.1, 0.1, [&](std::size_t j) { seen.push_back(j); });
    EXPECT_EQ(seen, (std::vector<std::size_t>{0, 2}));
}

} // namespace
