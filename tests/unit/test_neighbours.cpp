// Cell-list neighbour search against brute force (reference: the O(N^2) definition).
#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_list.hpp"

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

TEST(NeighbourGrid, OccupiedCellsAnswerWhetherTheSearchFindsAnyCandidate) {
    // A few particles along a wall: probes everywhere in (and around) the box, hasCandidates
    // must say exactly whether forEachCandidate visits anyone, before and after markOccupied.
    std::vector<double> x, y;
    for (int i = 0; i < 20; ++i) {
        x.push_back(0.005 * i);
        y.push_back(0.0);
    }
    sph::NeighbourGrid g;
    g.build(x.data(), y.data(), x.size(), nullptr, 0.01, {0, 0, 0.5, 0.2});
    EXPECT_TRUE(g.hasCandidates(0.4, 0.15)); // not marked: always true
    g.markOccupied();
    int with = 0, without = 0;
    for (double py = -0.02; py < 0.23; py += 0.0037)
        for (double px = -0.02; px < 0.53; px += 0.0041) {
            bool any = false;
            g.forEachCandidate(px, py, [&](std::size_t) { any = true; });
            ASSERT_EQ(g.hasCandidates(px, py), any) << px << ", " << py;
            (any ? with : without) += 1;
        }
    EXPECT_GT(with, 0);
    EXPECT_GT(without, with);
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

namespace {

// Verlet list (reference: brute force at the current positions): after a build, and after moves
// below skin/2 that reuse the list, every pair within the radius is in it; a larger move rebuilds.
TEST(NeighbourList, CoversEveryPairWhileValid) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(0.0, 1.0), uy(0.0, 0.5), jitter(-1.0, 1.0);
    const std::size_t n = 1500;
    std::vector<double> x(n), y(n);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = ux(rng);
        y[i] = uy(rng);
    }
    const double radius = 0.026, skin = 0.005;
    sph::NeighbourList list;
    const sph::Bounds box{0, 0, 1, 0.5};
    EXPECT_TRUE(list.update(x.data(), y.data(), n, nullptr, 0, radius, skin, box));
    for (int round = 0; round < 3; ++round) {
        for (std::size_t i = 0; i < n; ++i) { // each particle moves at most 0.45 skin/2 per round
            x[i] += 0.15 * skin * jitter(rng) / 2;
            y[i] += 0.15 * skin * jitter(rng) / 2;
        }
        EXPECT_FALSE(list.update(x.data(), y.data(), n, nullptr, 0, radius, skin, box))
            << "round " << round;
        for (std::size_t i = 0; i < n; ++i) {
            std::set<std::size_t> in_list;
            list.forEach(i, [&](std::size_t j) {
                if (std::hypot(x[i] - x[j], y[i] - y[j]) < radius)
                    in_list.insert(j);
            });
            ASSERT_EQ(in_list, brute(x, y, i, radius)) << "particle " << i << ", round " << round;
        }
    }
    x[0] += skin; // more than skin/2: must rebuild
    EXPECT_TRUE(list.update(x.data(), y.data(), n, nullptr, 0, radius, skin, box));
    EXPECT_EQ(list.builds(), 2u);
}

TEST(NeighbourList, DroppingAParticleRebuilds) {
    std::vector<double> x{0.1, 0.11, 0.12}, y{0.1, 0.1, 0.1};
    std::vector<std::uint8_t> skip{0, 0, 0};
    sph::NeighbourList list;
    list.update(x.data(), y.data(), 3, skip.data(), 0, 0.05, 0.01, {0, 0, 1, 1});
    skip[1] = 1;
    EXPECT_TRUE(list.update(x.data(), y.data(), 3, skip.data(), 1, 0.05, 0.01, {0, 0, 1, 1}));
    std::vector<std::size_t> seen;
    list.forEach(0, [&](std::size_t j) { seen.push_back(j); });
    EXPECT_EQ(seen, (std::vector<std::size_t>{2}));
}

} // namespace
