// Cell-list neighbour search against brute force (reference: the O(N^2) definition).
#include "sph/error.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_list.hpp"
#include "sph/wall_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <gtest/gtest.h>
#include <limits>
#include <omp.h>
#include <random>
#include <set>
#include <string>
#include <utility>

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

/// The grid's candidates of particle i within reach (squared: reach2), in the grid's order: what
/// its neighbour list must be.
std::vector<std::size_t> gridWithin(const sph::NeighbourGrid& g, const std::vector<double>& x,
                                    const std::vector<double>& y, std::size_t i, double reach2) {
    std::vector<std::size_t> out;
    g.forEachCandidate(x[i], y[i], [&](std::size_t j) {
        const double dx = x[i] - x[j], dy = y[i] - y[j];
        if (j != i && dx * dx + dy * dy < reach2)
            out.push_back(j);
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

TEST(NeighbourGrid, OccupiedCellsOfAScatteredSkippedAndClampedCloud) {
    // Reference: forEachCandidate itself. Clusters of particles in a grid of 50 x 20 cells,
    // some skipped, some outside the box (clamped into its edge cells), some in the corner
    // cells: at every cell's centre and at probes outside the box, hasCandidates after
    // markOccupied must say exactly whether the search visits anyone.
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::vector<double> x, y;
    std::vector<std::uint8_t> skip;
    for (int cluster = 0; cluster < 12; ++cluster) {
        const double cx = -0.05 + 0.6 * u01(rng), cy = -0.03 + 0.26 * u01(rng);
        for (int i = 0; i < 6; ++i) {
            x.push_back(cx + 0.01 * u01(rng));
            y.push_back(cy + 0.01 * u01(rng));
            skip.push_back(u01(rng) < 0.2);
        }
    }
    for (const auto& [px, py] : {std::pair{0.0, 0.0}, {0.4999, 0.1999}, {0.0, 0.1999}}) {
        x.push_back(px);
        y.push_back(py);
        skip.push_back(0);
    }
    sph::NeighbourGrid g;
    const double cell = 0.01;
    g.build(x.data(), y.data(), x.size(), skip.data(), cell, {0, 0, 0.5, 0.2});
    g.markOccupied();
    int with = 0, without = 0;
    const auto probe = [&](double px, double py) {
        bool any = false;
        g.forEachCandidate(px, py, [&](std::size_t) { any = true; });
        ASSERT_EQ(g.hasCandidates(px, py), any) << px << ", " << py;
        (any ? with : without) += 1;
    };
    for (int cy = 0; cy < 20; ++cy)
        for (int cx = 0; cx < 50; ++cx)
            probe((cx + 0.5) * cell, (cy + 0.5) * cell);
    for (const double px : {-0.3, -0.001, 0.25, 0.501, 0.9})
        for (const double py : {-0.2, -0.001, 0.1, 0.201, 0.5})
            probe(px, py);
    EXPECT_GT(with, 50);
    EXPECT_GT(without, 50);
}

TEST(NeighbourGrid, SameCellsSaysWhetherABuildWouldGiveTheSameGrid) {
    // Reference: a build at the new positions. Particles moved within their cells must give
    // true and a build the same order; one particle moved into the next cell, a particle more,
    // or one crossing out of the box on the clamped side into the same edge cell (true: the
    // clamped cell is the same) are each checked against what a build gives.
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const double cell = 0.01;
    const sph::Bounds box{0, 0, 0.5, 0.2};
    std::vector<double> x, y;
    std::vector<std::uint8_t> skip;
    for (int i = 0; i < 300; ++i) {
        // Each particle in the middle half of a cell, so that a move of a quarter cell keeps it.
        x.push_back((std::floor(50 * u01(rng)) + 0.25 + 0.5 * u01(rng)) * cell);
        y.push_back((std::floor(20 * u01(rng)) + 0.25 + 0.5 * u01(rng)) * cell);
        skip.push_back(u01(rng) < 0.1);
    }
    x[7] = 0.0025; // in the first column, to leave the box on its left
    sph::NeighbourGrid g;
    g.build(x.data(), y.data(), x.size(), skip.data(), cell, box);
    g.markOccupied();
    const auto built = [&](const std::vector<double>& bx, const std::vector<double>& by) {
        sph::NeighbourGrid b;
        b.build(bx.data(), by.data(), bx.size(), skip.data(), cell, box);
        return b.sorted();
    };
    std::vector<double> xm = x, ym = y;
    for (std::size_t i = 0; i < x.size(); ++i) {
        xm[i] += 0.24 * cell * (2 * u01(rng) - 1);
        ym[i] += 0.24 * cell * (2 * u01(rng) - 1);
    }
    EXPECT_TRUE(g.sameCells(xm.data(), ym.data(), xm.size(), skip.data()));
    EXPECT_EQ(built(xm, ym), g.sorted());
    std::vector<double> xo = xm;
    xo[7] = -0.003; // out of the box: clamped into the same first column
    EXPECT_TRUE(g.sameCells(xo.data(), ym.data(), xo.size(), skip.data()));
    EXPECT_EQ(built(xo, ym), g.sorted());
    std::size_t moved = 0;
    while (skip[moved])
        ++moved;
    std::vector<double> xc = xm;
    const double step = xc[moved] + cell < box.xmax ? cell : -cell; // into the next cell
    xc[moved] += step;
    EXPECT_FALSE(g.sameCells(xc.data(), ym.data(), xc.size(), skip.data()));
    // The build at the new positions finds it from the cell beyond its new one; g does not.
    const auto finds = [&](const sph::NeighbourGrid& grid) {
        bool found = false;
        grid.forEachCandidate(xc[moved] + step, ym[moved],
                              [&](std::size_t j) { found = found || j == moved; });
        return found;
    };
    sph::NeighbourGrid rebuilt;
    rebuilt.build(xc.data(), ym.data(), xc.size(), skip.data(), cell, box);
    EXPECT_TRUE(finds(rebuilt));
    EXPECT_FALSE(finds(g));
    // A skipped particle's position is not looked at.
    std::size_t skipped = 0;
    while (!skip[skipped])
        ++skipped;
    std::vector<double> xs = xm;
    xs[skipped] += 3 * cell;
    EXPECT_TRUE(g.sameCells(xs.data(), ym.data(), xs.size(), skip.data()));
    // The particles before `first` skipped (as the fluid is in the boundary grids): not
    // looked at, those after it are.
    {
        std::vector<std::uint8_t> skip_first = skip;
        std::fill_n(skip_first.begin(), 50, std::uint8_t(1));
        sph::NeighbourGrid f;
        f.build(x.data(), y.data(), x.size(), skip_first.data(), cell, box);
        std::vector<double> xf = xm;
        xf[10] += 3 * cell;
        EXPECT_TRUE(f.sameCells(xf.data(), ym.data(), xf.size(), skip_first.data(), 50));
        std::size_t after = 50;
        while (skip_first[after])
            ++after;
        xf[after] += xf[after] + cell < box.xmax ? cell : -cell;
        EXPECT_FALSE(f.sameCells(xf.data(), ym.data(), xf.size(), skip_first.data(), 50));
    }
    // Another particle count.
    xm.push_back(0.1);
    ym.push_back(0.1);
    skip.push_back(0);
    EXPECT_FALSE(g.sameCells(xm.data(), ym.data(), xm.size(), skip.data()));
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

/// The order a grid gives, the row starts included.
std::vector<std::uint32_t> orderOf(const sph::NeighbourGrid& g) {
    std::vector<std::uint32_t> out = g.sorted();
    for (int r = 0; r <= g.rows(); ++r)
        out.push_back(g.rowBegin(r));
    return out;
}

/// n particles at uniform random positions within `spread`, each skipped with probability
/// p_skip, and distinct keys 0 .. n-1 in random order.
struct Cloud {
    std::vector<double> x, y;
    std::vector<std::uint32_t> key;
    std::vector<std::uint8_t> skip;
};
Cloud randomCloud(std::mt19937& rng, std::size_t n, const sph::Bounds& spread, double p_skip) {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    Cloud c{std::vector<double>(n), std::vector<double>(n), std::vector<std::uint32_t>(n),
            std::vector<std::uint8_t>(n)};
    for (std::size_t i = 0; i < n; ++i) {
        c.x[i] = spread.xmin + spread.width() * u01(rng);
        c.y[i] = spread.ymin + spread.height() * u01(rng);
        c.key[i] = static_cast<std::uint32_t>(i);
        c.skip[i] = u01(rng) < p_skip;
    }
    std::shuffle(c.key.begin(), c.key.end(), rng);
    return c;
}

/// The cells' offsets as the runs of the 3x3 blocks around each cell's centre give them (each
/// cell's start is the start or end of some block's row), or, in a grid of more than 10^5
/// cells, around the particles at (x, y) (the offsets of the cells that hold them or border
/// them).
std::vector<std::uint32_t> cellRunsOf(const sph::NeighbourGrid& g, double cell,
                                      const sph::Bounds& box, const std::vector<double>& x,
                                      const std::vector<double>& y) {
    std::vector<std::uint32_t> out;
    const auto runs = [&](double px, double py) {
        g.forEachCandidateRun(px, py, [&](std::uint32_t b, std::uint32_t e) {
            out.push_back(b);
            out.push_back(e);
        });
    };
    if (sph::NeighbourGrid::cellCount(box, cell) > 1e5) {
        for (std::size_t i = 0; i < x.size(); ++i)
            runs(x[i], y[i]);
        return out;
    }
    for (double py = box.ymin + 0.5 * cell; py < box.ymax + cell; py += cell)
        for (double px = box.xmin + 0.5 * cell; px < box.xmax + cell; px += cell)
            runs(px, py);
    return out;
}

TEST(NeighbourGrid, TheOrderIsTheSameOnEveryTeamSize) {
    // Reference: the build on one thread. The grid's order and every cell's offsets may not
    // depend on the team the build is given (a sort shared among it must give the one thread's
    // order): particles numbered in grid order, and in random order over few cells and over many,
    // with and without a key and skipped particles, with empty cells, particles outside the box
    // (in its edge cells) and at NaN and infinite positions (cell 0), on teams of 1 to 4 (more
    // threads than cores: the order may not depend on which thread runs when).
    std::mt19937 rng(7);
    const std::size_t n = 5000;
    auto [x, y, key, skip] = randomCloud(rng, n, {0.0, 0.0, 1.0, 0.6}, 0.1);
    for (std::size_t i = 0; i < n; i += 97) // outside the box, on every side
        (i % 2 ? x : y)[i] = i % 3 ? -0.2 - 1e-4 * double(i) : 1.5 + 1e-4 * double(i);
    x[10] = std::numeric_limits<double>::quiet_NaN();
    y[20] = std::numeric_limits<double>::quiet_NaN();
    x[30] = std::numeric_limits<double>::infinity();
    y[40] = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) // a band of empty cells across the box
        if (x[i] > 0.4 && x[i] < 0.5)
            x[i] += 0.2;
    sph::NeighbourGrid by_cell;
    by_cell.build(x.data(), y.data(), n, nullptr, 0.03, {0, 0, 1, 0.6}, key.data());
    std::vector<double> gx(n), gy(n); // the same particles numbered in grid order
    std::vector<std::uint32_t> gkey(n);
    for (std::size_t k = 0; k < n; ++k) {
        gx[k] = x[by_cell.sorted()[k]];
        gy[k] = y[by_cell.sorted()[k]];
        gkey[k] = key[by_cell.sorted()[k]];
    }
    struct Case {
        const std::vector<double>*px, *py;
        const std::vector<std::uint32_t>* key;
        double cell;
        sph::Bounds box;
    };
    const Case cases[] = {{&gx, &gy, &gkey, 0.03, {0, 0, 1, 0.6}}, // grid order
                          {&x, &y, &key, 0.03, {0, 0, 1, 0.6}},    // random order, few cells
                          {&x, &y, &key, 0.001, {-1, -1, 3, 2}}};  // random order, many cells
    const int threads = omp_get_max_threads();
    for (const Case& c : cases)
        for (const std::uint8_t* sk :
             {static_cast<const std::uint8_t*>(nullptr), std::as_const(skip).data()})
            for (const std::uint32_t* k :
                 {static_cast<const std::uint32_t*>(nullptr), c.key->data()}) {
                omp_set_num_threads(1);
                sph::NeighbourGrid ref;
                ref.build(c.px->data(), c.py->data(), n, sk, c.cell, c.box, k);
                const std::vector<std::uint32_t> runs =
                    cellRunsOf(ref, c.cell, c.box, *c.px, *c.py);
                for (int nt = 1; nt <= 4; ++nt) {
                    omp_set_num_threads(nt);
                    sph::NeighbourGrid g;
                    for (int again = 0; again < 2; ++again) { // fresh, then reusing its buffers
                        g.build(c.px->data(), c.py->data(), n, sk, c.cell, c.box, k);
                        ASSERT_EQ(orderOf(g), orderOf(ref))
                            << "cell " << c.cell << ", " << nt << " threads, skip "
                            << (sk != nullptr) << ", key " << (k != nullptr);
                        ASSERT_EQ(cellRunsOf(g, c.cell, c.box, *c.px, *c.py), runs)
                            << "cell " << c.cell << ", " << nt << " threads, skip "
                            << (sk != nullptr) << ", key " << (k != nullptr);
                    }
                }
            }
    omp_set_num_threads(threads);
}

/// The grid by its definition: each particle's cell floor((p - origin) / cell), computed as
/// the grid does as (p - origin) * (1 / cell), clamped into [0, cells - 1] (NaN and -inf in the
/// first cell, +inf in the last), the particles in the grid sorted by cell, then by key (or
/// index), and each cell's offset.
struct ReferenceGrid {
    std::vector<std::uint32_t> sorted, start, cell; // cell: by particle
    int nx = 1, ny = 1;
};
ReferenceGrid referenceGrid(const std::vector<double>& x, const std::vector<double>& y,
                            const std::uint8_t* skip, double cell, const sph::Bounds& box,
                            const std::uint32_t* key) {
    ReferenceGrid g;
    const double inv = 1.0 / cell;
    g.nx = static_cast<int>(std::max(1.0, std::ceil(box.width() * inv)));
    g.ny = static_cast<int>(std::max(1.0, std::ceil(box.height() * inv)));
    const auto of = [inv](double p, double origin, int cells) {
        const double f = std::floor((p - origin) * inv);
        if (!(f >= 0))
            return 0u;
        return f >= cells - 1 ? static_cast<std::uint32_t>(cells - 1)
                              : static_cast<std::uint32_t>(f);
    };
    const std::size_t n = x.size();
    g.cell.resize(n);
    g.start.assign(std::size_t(g.nx) * std::size_t(g.ny) + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        g.cell[i] = of(y[i], box.ymin, g.ny) * std::uint32_t(g.nx) + of(x[i], box.xmin, g.nx);
        if (!(skip && skip[i])) {
            g.sorted.push_back(static_cast<std::uint32_t>(i));
            ++g.start[g.cell[i] + 1];
        }
    }
    for (std::size_t c = 1; c < g.start.size(); ++c)
        g.start[c] += g.start[c - 1];
    std::sort(g.sorted.begin(), g.sorted.end(), [&](std::uint32_t a, std::uint32_t b) {
        return std::pair(g.cell[a], key ? key[a] : a) < std::pair(g.cell[b], key ? key[b] : b);
    });
    return g;
}

TEST(NeighbourGrid, VectorAndPortablePassesGiveTheGridOfTheDefinition) {
    // Reference: referenceGrid. Both forms of the build (the AVX-512 passes where the CPU has
    // them, and the portable ones) must give its order, its row and cell offsets (the runs of
    // every grid particle's 3x3 block) and cells (sameCells at the same positions), on clouds of
    // sizes around and between the vector widths (8 cells, 16 runs at a time), with and without
    // keys, skip flags (none, all zero, some, most, all; any nonzero value skips), in random
    // order and in the order of an earlier grid moved a little (runs of one cell), and with
    // positions at NaN, +-inf, +-1e300, a denormal, on cell edges, just below them, outside the
    // box on every side and at its far edges; also one-cell, one-row and one-column grids, and
    // one grid object built again and again (larger, then smaller).
    if (!sph::NeighbourGrid::hasVectorPasses())
        std::printf("this CPU has no AVX-512: the portable passes only\n");
    std::mt19937 rng(11);
    const double inf = std::numeric_limits<double>::infinity();
    const double specials[] = {std::numeric_limits<double>::quiet_NaN(),
                               inf,
                               -inf,
                               1e300,
                               -1e300,
                               4.9e-324,
                               0.0,
                               0.03,
                               0.03 * (1 - 1e-16),
                               0.06,
                               1.0,
                               0.6,
                               0.97,
                               -0.001,
                               1.001};
    struct Geometry {
        double cell;
        sph::Bounds box, spread;
    };
    const Geometry geometries[] = {{0.03, {0, 0, 1, 0.6}, {-0.1, -0.1, 1.1, 0.7}},
                                   {0.05, {0, 0, 0.04, 0.03}, {-0.02, -0.02, 0.06, 0.05}},
                                   {0.05, {0, 0, 1, 0.04}, {-0.1, -0.02, 1.1, 0.06}},
                                   {0.05, {0, 0, 0.04, 1}, {-0.02, -0.1, 0.06, 1.1}}};
    sph::NeighbourGrid reused[2];
    int checked = 0;
    for (const Geometry& geo : geometries)
        for (const std::size_t n :
             {std::size_t(6000), std::size_t(1003), std::size_t(100), std::size_t(31),
              std::size_t(17), std::size_t(16), std::size_t(9), std::size_t(8), std::size_t(5),
              std::size_t(1), std::size_t(0)})
            for (const double p_skip : {-1.0, 0.0, 0.1, 0.97, 1.0}) // -1: no skip array
                for (const bool ordered : {false, true}) {
                    auto [x, y, key, skip] = randomCloud(rng, n, geo.spread, std::max(p_skip, 0.0));
                    for (std::size_t i = 0; i < n; ++i) {
                        if (skip[i])
                            skip[i] = static_cast<std::uint8_t>(1 + rng() % 255);
                        if (rng() % 7 == 0)
                            (rng() % 2 ? x : y)[i] = specials[rng() % std::size(specials)];
                    }
                    if (ordered) { // renumbered into the grid's order, then moved a little
                        const ReferenceGrid first =
                            referenceGrid(x, y, nullptr, geo.cell, geo.box, key.data());
                        auto [x0, y0, key0, skip0] = Cloud{x, y, key, skip};
                        std::uniform_real_distribution<double> jitter(-0.1 * geo.cell,
                                                                      0.1 * geo.cell);
                        for (std::size_t k = 0; k < n; ++k) {
                            x[k] = x0[first.sorted[k]] + jitter(rng);
                            y[k] = y0[first.sorted[k]] + jitter(rng);
                            key[k] = key0[first.sorted[k]];
                            skip[k] = skip0[first.sorted[k]];
                        }
                    }
                    const std::uint8_t* sk = p_skip < 0 ? nullptr : std::as_const(skip).data();
                    for (const std::uint32_t* k :
                         {static_cast<const std::uint32_t*>(nullptr), std::as_const(key).data()}) {
                        const ReferenceGrid ref = referenceGrid(x, y, sk, geo.cell, geo.box, k);
                        for (const auto passes : {sph::NeighbourGrid::Passes::Widest,
                                                  sph::NeighbourGrid::Passes::Portable}) {
                            sph::NeighbourGrid fresh;
                            for (sph::NeighbourGrid* g :
                                 {&fresh, &reused[passes == sph::NeighbourGrid::Passes::Widest]}) {
                                g->build(x.data(), y.data(), n, sk, geo.cell, geo.box, k, passes);
                                const std::string what =
                                    "n " + std::to_string(n) + ", skip " + std::to_string(p_skip) +
                                    ", ordered " + std::to_string(ordered) + ", key " +
                                    std::to_string(k != nullptr) + ", cell " +
                                    std::to_string(geo.cell) + ", portable " +
                                    std::to_string(passes == sph::NeighbourGrid::Passes::Portable);
                                ASSERT_EQ(g->sorted(), ref.sorted) << what;
                                ASSERT_EQ(g->rows(), ref.ny) << what;
                                for (int r = 0; r <= ref.ny; ++r)
                                    ASSERT_EQ(g->rowBegin(r), ref.start[std::size_t(r) * ref.nx])
                                        << what << ", row " << r;
                                for (const std::uint32_t i : ref.sorted) {
                                    const int cx = int(ref.cell[i] % std::uint32_t(ref.nx));
                                    const int cy = int(ref.cell[i] / std::uint32_t(ref.nx));
                                    std::vector<std::uint32_t> want, got;
                                    for (int yy = std::max(cy - 1, 0);
                                         yy <= std::min(cy + 1, ref.ny - 1); ++yy) {
                                        const std::size_t row = std::size_t(yy) * ref.nx;
                                        want.push_back(ref.start[row + std::max(cx - 1, 0)]);
                                        want.push_back(
                                            ref.start[row + std::min(cx + 1, ref.nx - 1) + 1]);
                                    }
                                    g->forEachCandidateRun(x[i], y[i],
                                                           [&](std::uint32_t b, std::uint32_t e) {
                                                               got.push_back(b);
                                                               got.push_back(e);
                                                           });
                                    ASSERT_EQ(got, want) << what << ", particle " << i;
                                }
                                ASSERT_TRUE(g->sameCells(x.data(), y.data(), n, sk)) << what;
                                ++checked;
                            }
                        }
                    }
                }
    EXPECT_EQ(checked, 4 * 11 * 5 * 2 * 2 * 2 * 2);
}

TEST(NeighbourList, GridOrderIsTheSameOnEveryTeamSize) {
    // Reference: gridOrder on one thread. On teams of 2 and 3 the same order (the skipped
    // particles last, by key), from particles in random order and in the order of an earlier
    // gridOrder moved a little (a Simulation's), with particles outside the box and at NaN
    // positions (skipped, as the guards leave a lost particle).
    std::mt19937 rng(5);
    const std::size_t n = 6000;
    auto [x, y, key, skip] = randomCloud(rng, n, {-0.05, -0.05, 1.05, 0.65}, 0.02);
    x[7] = std::numeric_limits<double>::quiet_NaN();
    y[9] = std::numeric_limits<double>::quiet_NaN();
    skip[7] = skip[9] = 1;
    const sph::Bounds box{0.0, 0.0, 1.0, 0.6};
    const double radius = 0.02, skin = 0.004;
    const int threads_before = omp_get_max_threads();
    omp_set_num_threads(1);
    std::vector<std::uint32_t> ref;
    sph::NeighbourList one;
    one.gridOrder(x.data(), y.data(), n, skip.data(), radius, skin, box, key.data(), ref);
    ASSERT_EQ(ref.size(), n);
    // The particles renumbered by that order, then moved a little.
    std::vector<double> xo(n), yo(n);
    std::vector<std::uint32_t> ko(n);
    std::vector<std::uint8_t> so(n);
    std::uniform_real_distribution<double> jitter(-0.004, 0.004);
    for (std::size_t k = 0; k < n; ++k) {
        xo[k] = x[ref[k]] + jitter(rng);
        yo[k] = y[ref[k]] + jitter(rng);
        ko[k] = key[ref[k]];
        so[k] = skip[ref[k]];
    }
    std::vector<std::uint32_t> ref_moved;
    one.gridOrder(xo.data(), yo.data(), n, so.data(), radius, skin, box, ko.data(), ref_moved);
    for (const int team : {2, 3}) {
        omp_set_num_threads(team);
        sph::NeighbourList list;
        std::vector<std::uint32_t> order;
        list.gridOrder(x.data(), y.data(), n, skip.data(), radius, skin, box, key.data(), order);
        EXPECT_EQ(order, ref) << "team " << team;
        list.gridOrder(xo.data(), yo.data(), n, so.data(), radius, skin, box, ko.data(), order);
        EXPECT_EQ(order, ref_moved) << "team " << team << ", moved";
    }
    omp_set_num_threads(threads_before);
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
            list.full().forEach(i, [&](std::size_t j) {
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

// The sums over a list are taken in its order, so the order is part of the results' bits: a
// particle's list must be its grid candidates within reach, in the grid's order (reference: the
// grid walked one candidate at a time with the same test, dx^2 + dy^2 < (radius + skin)^2),
// whatever the thread count and with skipped particles (the full lists, full()); the forward
// lists (list(i)) must hold exactly the neighbours after the particle in the grid's order; and a
// list restored from state() must be the same list.
TEST(NeighbourList, ListIsTheGridOrderWithinReach) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> ux(0.0, 1.0), uy(0.0, 0.5);
    const std::size_t n = 3000;
    std::vector<double> x(n), y(n);
    std::vector<std::uint8_t> skip(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = ux(rng);
        y[i] = uy(rng);
        skip[i] = i % 17 == 3;
    }
    const std::size_t skipped = std::count(skip.begin(), skip.end(), 1);
    const double radius = 0.026, skin = 0.005, reach2 = (radius + skin) * (radius + skin);
    const sph::Bounds box{0, 0, 1, 0.5};
    sph::NeighbourList list;
    list.build(x.data(), y.data(), n, skip.data(), skipped, radius, skin, box);
    std::size_t entries = 0;
    for (std::size_t i = 0; i < n; ++i) {
        std::vector<std::size_t> got;
        list.full().forEach(i, [&](std::size_t j) { got.push_back(j); });
        ASSERT_EQ(got,
                  skip[i] ? std::vector<std::size_t>{} : gridWithin(list.grid(), x, y, i, reach2))
            << "particle " << i;
        entries += got.size();
    }
    EXPECT_GT(entries, 10 * n); // about 18 within reach per particle: the test is not empty

    // The forward lists: each entry after i in the grid's order (the grid's order, sorted(),
    // walked to find each particle's place), and (with the full lists above) each pair once.
    std::vector<std::size_t> place(n, n);
    for (std::size_t k = 0; k < list.grid().sorted().size(); ++k)
        place[list.grid().sorted()[k]] = k;
    std::size_t forward = 0;
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t k = 0; k < list.count(i); ++k)
            ASSERT_GT(place[list.list(i)[k]], place[i]) << "particle " << i << ", entry " << k;
        forward += list.count(i);
    }
    EXPECT_EQ(2 * forward, entries);

    sph::NeighbourList restored;
    restored.restore(list.state(), radius, skin, box);
    for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(restored.count(i), list.count(i)) << "particle " << i;
        for (std::size_t k = 0; k < list.count(i); ++k)
            ASSERT_EQ(restored.list(i)[k], list.list(i)[k]) << "particle " << i << ", entry " << k;
    }
}

// The wall pairs (reference: the definition, each wall particle's fluid candidates in the grid
// within reach, and the same pairs by fluid particle in ascending wall order), the same on
// teams of 1 to 4 threads.
TEST(WallPairs, ArePairsWithinReachInGridOrderOnEveryTeamSize) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ux(0.0, 1.0), uy(0.0, 0.5);
    const std::size_t n = 3000;
    std::vector<double> x(n), y(n);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = ux(rng);
        y[i] = uy(rng);
    }
    std::vector<double> wx, wy; // a floor and a side wall, 400 wall particles
    for (int k = 0; k < 250; ++k) {
        wx.push_back(-0.01 + 0.0042 * k);
        wy.push_back(-0.004);
    }
    for (int k = 0; k < 150; ++k) {
        wx.push_back(-0.004);
        wy.push_back(0.0035 * k);
    }
    const double radius = 0.026, skin = 0.005, reach2 = (radius + skin) * (radius + skin);
    sph::NeighbourList list;
    list.build(x.data(), y.data(), n, nullptr, 0, radius, skin, {-0.02, -0.02, 1.02, 0.52});
    const std::size_t nq = wx.size();
    const int threads = omp_get_max_threads();
    std::vector<std::vector<std::uint32_t>> first;
    for (int nt = 1; nt <= 4; ++nt) {
        omp_set_num_threads(nt);
        sph::WallPairs pairs;
        for (int again = 0; again < 2; ++again) { // fresh, then reusing its buffers
            pairs.build(list, wx, wy, n);
            std::vector<std::vector<std::uint32_t>> got{pairs.wall_start, pairs.fluid_of,
                                                        pairs.fluid_start, pairs.wall_of,
                                                        pairs.near_fluid};
            if (first.empty())
                first = got;
            ASSERT_EQ(got, first) << nt << " threads";
        }
    }
    omp_set_num_threads(threads);
    const std::vector<std::uint32_t>&wall_start = first[0], &fluid_of = first[1],
          &fluid_start = first[2], &wall_of = first[3], &near_fluid = first[4];
    ASSERT_EQ(wall_start.size(), nq + 1);
    std::vector<std::vector<std::uint32_t>> by_fluid(n);
    for (std::size_t q = 0; q < nq; ++q) {
        std::vector<std::size_t> want;
        list.grid().forEachCandidate(wx[q], wy[q], [&](std::size_t j) {
            const double dx = wx[q] - x[j], dy = wy[q] - y[j];
            if (dx * dx + dy * dy < reach2)
                want.push_back(j);
        });
        const std::vector<std::size_t> have(fluid_of.begin() + wall_start[q],
                                            fluid_of.begin() + wall_start[q + 1]);
        ASSERT_EQ(have, want) << "wall particle " << q;
        for (const std::size_t f : want)
            by_fluid[f].push_back(static_cast<std::uint32_t>(q));
    }
    EXPECT_GT(fluid_of.size(), 4 * nq); // the test is not empty
    ASSERT_EQ(fluid_start.size(), n + 1);
    std::vector<std::uint32_t> near;
    for (std::size_t f = 0; f < n; ++f) {
        ASSERT_EQ(std::vector<std::uint32_t>(wall_of.begin() + fluid_start[f],
                                             wall_of.begin() + fluid_start[f + 1]),
                  by_fluid[f])
            << "fluid particle " << f;
        if (!by_fluid[f].empty())
            near.push_back(static_cast<std::uint32_t>(f));
    }
    EXPECT_EQ(near_fluid, near);
}

// The list's memory (the bulk of a large run's): after the first build the buffers hold the
// entries and no more, a later build keeps at most a quarter more than it uses, and a rebuild
// with many more neighbours than the last (the buffer grows mid-search) still gives the exact
// list. (What a build holds at its peak, which this cannot see, is bench_solver's
// peak_B/particle.)
TEST(NeighbourList, HoldsItsEntriesWithLittleSlack) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const std::size_t n = 4000;
    std::vector<double> x(n), y(n);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = u(rng);
        y[i] = u(rng);
    }
    const double radius = 0.03, skin = 0.006, reach2 = (radius + skin) * (radius + skin);
    const sph::Bounds box{0, 0, 1, 1};
    auto entriesOf = [&](const sph::NeighbourList& list) {
        std::size_t entries = 0;
        for (std::size_t i = 0; i < n; ++i)
            entries += list.count(i);
        return entries;
    };
    auto expectExact = [&](const sph::NeighbourList& list) {
        for (std::size_t i = 0; i < n; ++i) {
            std::vector<std::size_t> got;
            list.full().forEach(i, [&](std::size_t j) { got.push_back(j); });
            ASSERT_EQ(got, gridWithin(list.grid(), x, y, i, reach2)) << "particle " << i;
        }
    };
    sph::NeighbourList list;
    list.build(x.data(), y.data(), n, nullptr, 0, radius, skin, box);
    const std::size_t first = entriesOf(list);
    ASSERT_GT(first, 5 * n); // about 8 forward neighbours a particle
    // Each building thread's buffer: its lists, one entry a search may write past them, the
    // padding.
    const std::size_t per_buffer = 1 + sph::NeighbourList::kListPadding;
    EXPECT_LE(list.heldEntries(), first + 8 * per_buffer);
    // Squeezed towards the centre: about twice the neighbours, beyond the 10 % the buffer
    // starts the next build with.
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = 0.5 + 0.7 * (x[i] - 0.5);
        y[i] = 0.5 + 0.7 * (y[i] - 0.5);
    }
    list.build(x.data(), y.data(), n, nullptr, 0, radius, skin, box);
    const std::size_t squeezed = entriesOf(list);
    ASSERT_GT(squeezed, first + first / 2);
    expectExact(list);
    // The same positions again: the buffer now fits, with at most a quarter to spare.
    list.build(x.data(), y.data(), n, nullptr, 0, radius, skin, box);
    expectExact(list);
    EXPECT_LE(list.heldEntries(), squeezed + squeezed / 4 + 8 * per_buffer);
}

// The relative rule (reference: the O(N^2) definition at the current positions and at the
// build's): whenever stale() says the list still holds, every pair of particles within the
// radius now is in it, and every fixed point within the radius of a particle now was within
// radius + skin of it at the build (the wall pairs a caller searched then hold it). Two kinds of
// trial, each scaled so that many keep the list and many do not: random affine flows (a
// translation of up to five skins, stretching and shear, noise on every particle) of a list
// without fixed points, and flows that move all alike by up to one and a half skins (plus a
// little noise) beside a floor and a wall of fixed points. The trials that keep a list the
// absolute rule would rebuild must be many in both, so that the rule's tests are exercised. Both
// forms of the test (particles in the build's grid order, and not) and every team size must
// agree trial by trial.
TEST(NeighbourList, TheRelativeRuleCoversEveryPairWhileItHolds) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ux(0.02, 0.98), uy(0.02, 0.48), unit(-1.0, 1.0),
        u01(0.0, 1.0);
    const std::size_t n = 700;
    std::vector<double> x0(n), y0(n);
    for (std::size_t i = 0; i < n; ++i) {
        x0[i] = ux(rng);
        y0[i] = uy(rng);
    }
    // A floor and a left wall of fixed points.
    std::vector<double> fx, fy;
    for (double w = 0.0; w <= 1.0; w += 0.004) {
        fx.push_back(w);
        fy.push_back(0.0);
    }
    for (double w = 0.004; w <= 0.5; w += 0.004) {
        fx.push_back(0.0);
        fy.push_back(w);
    }
    const double radius = 0.05, skin = 0.01, reach = radius + skin;
    const sph::Bounds box{0, 0, 1, 0.5};
    // The list built from x0, y0 as they are and from them renumbered into the grid's order,
    // with the fixed points or without.
    struct Lists {
        sph::NeighbourList plain, ordered;
        std::vector<std::uint32_t> order;
    };
    const double* px0 = x0.data();
    const double* py0 = y0.data();
    const auto make = [&](Lists& l, bool fixed) {
        for (sph::NeighbourList* list : {&l.plain, &l.ordered}) {
            list->setRule(sph::NeighbourList::Rule::Relative);
            if (fixed)
                list->setFixedPoints(fx, fy);
        }
        l.plain.build(px0, py0, n, nullptr, 0, radius, skin, box);
        l.ordered.gridOrder(px0, py0, n, nullptr, radius, skin, box, nullptr, l.order);
        std::vector<double> xo(n), yo(n);
        for (std::size_t k = 0; k < n; ++k) {
            xo[k] = x0[l.order[k]];
            yo[k] = y0[l.order[k]];
        }
        l.ordered.build(xo.data(), yo.data(), n, nullptr, 0, radius, skin, box);
        ASSERT_TRUE(l.ordered.ranks().empty());
    };
    Lists fluid, walls;
    make(fluid, false);
    make(walls, true);

    std::vector<double> x(n), y(n), xo(n), yo(n);
    for (const bool with_walls : {false, true}) {
        Lists& l = with_walls ? walls : fluid;
        int kept = 0, kept_beyond_absolute = 0, rebuilt = 0;
        for (int trial = 0; trial < 300; ++trial) {
            double moved = 0;
            if (with_walls) {
                const double angle = 3.14159265358979 * unit(rng);
                const double t = 1.5 * skin * u01(rng), noise = 0.05 * skin * u01(rng);
                for (std::size_t i = 0; i < n; ++i) {
                    x[i] = x0[i] + t * std::cos(angle) + noise * unit(rng);
                    y[i] = y0[i] + t * std::sin(angle) + noise * unit(rng);
                }
            } else {
                const double scale = skin * (0.1 + 0.6 * u01(rng));
                const double tx = 5.0 * skin * unit(rng), ty = 5.0 * skin * unit(rng);
                // The gradient: up to `scale` over 0.1 m (about two cells); the noise up to a
                // quarter of it.
                const double g = scale / 0.3;
                const double axx = g * unit(rng), axy = g * unit(rng), ayx = g * unit(rng),
                             ayy = g * unit(rng), noise = 0.1 * scale * u01(rng);
                for (std::size_t i = 0; i < n; ++i) {
                    x[i] =
                        x0[i] + tx + axx * (x0[i] - 0.5) + axy * (y0[i] - 0.25) + noise * unit(rng);
                    y[i] =
                        y0[i] + ty + ayx * (x0[i] - 0.5) + ayy * (y0[i] - 0.25) + noise * unit(rng);
                }
            }
            for (std::size_t i = 0; i < n; ++i)
                moved = std::max(moved, std::hypot(x[i] - x0[i], y[i] - y0[i]));
            const bool stale = l.plain.stale(x.data(), y.data(), n, nullptr, 0, radius, skin);
            for (std::size_t k = 0; k < n; ++k) {
                xo[k] = x[l.order[k]];
                yo[k] = y[l.order[k]];
            }
            ASSERT_EQ(l.ordered.stale(xo.data(), yo.data(), n, nullptr, 0, radius, skin), stale)
                << "trial " << trial << (with_walls ? " with walls" : "");
            // The displacements a caller's own sweep takes over its ranges (the integrator's
            // tiles; here three uneven ones, the middle one with skip flags of none skipped)
            // give the same answer, and the same largest displacement as the whole sweep.
            ASSERT_TRUE(l.ordered.movedInPlace());
            EXPECT_FALSE(l.plain.movedInPlace());
            const std::vector<std::uint8_t> none(n, 0);
            sph::NeighbourList::Displacements d =
                l.ordered.moved(0, n / 3, xo.data(), yo.data(), nullptr);
            d.add(l.ordered.moved(n / 3, n / 3 + 7, xo.data(), yo.data(), none.data()));
            d.add(l.ordered.moved(n / 3 + 7, n, xo.data(), yo.data(), nullptr));
            // (to rounding: the reference takes hypot, the sweep the sum of squares)
            EXPECT_NEAR(d.moved2, moved * moved, 1e-12 * moved * moved) << "trial " << trial;
            ASSERT_EQ(l.ordered.stale(xo.data(), yo.data(), n, nullptr, 0, radius, skin, d), stale)
                << "trial " << trial << (with_walls ? " with walls" : "");
            // The same answer on every team size (the rows shared among the threads).
            const int threads_before = omp_get_max_threads();
            for (const int team : {1, 3}) {
                omp_set_num_threads(team);
                EXPECT_EQ(l.plain.stale(x.data(), y.data(), n, nullptr, 0, radius, skin), stale)
                    << "trial " << trial << ", " << team << " threads";
            }
            omp_set_num_threads(threads_before);
            if (stale) {
                ++rebuilt;
                continue;
            }
            ++kept;
            kept_beyond_absolute += moved > 0.5 * skin;
            for (std::size_t i = 0; i < n; ++i) {
                std::set<std::size_t> in_list;
                l.plain.full().forEach(i, [&](std::size_t j) {
                    if (std::hypot(x[i] - x[j], y[i] - y[j]) < radius)
                        in_list.insert(j);
                });
                ASSERT_EQ(in_list, brute(x, y, i, radius))
                    << "particle " << i << ", trial " << trial << (with_walls ? " with walls" : "");
                if (with_walls) {
                    for (std::size_t p = 0; p < fx.size(); ++p) {
                        if (std::hypot(x[i] - fx[p], y[i] - fy[p]) < radius) {
                            ASSERT_LT(std::hypot(x0[i] - fx[p], y0[i] - fy[p]), reach)
                                << "particle " << i << " and fixed point " << p << ", trial "
                                << trial;
                        }
                    }
                }
            }
        }
        const std::string counts = std::to_string(kept) + " kept, " + std::to_string(rebuilt) +
                                   " rebuilt" + (with_walls ? " with walls" : "");
        EXPECT_GE(kept, 60) << counts;
        EXPECT_GE(rebuilt, 60) << counts;
        EXPECT_GE(kept_beyond_absolute, 40) << counts;
    }
    // A translation of the whole flow by three skins keeps the list without fixed points; with
    // them, or under the absolute rule, it is stale.
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = x0[i] + 3.0 * skin;
        y[i] = y0[i] + 0.3 * skin;
    }
    EXPECT_FALSE(fluid.plain.stale(x.data(), y.data(), n, nullptr, 0, radius, skin));
    EXPECT_TRUE(walls.plain.stale(x.data(), y.data(), n, nullptr, 0, radius, skin));
    fluid.plain.setRule(sph::NeighbourList::Rule::Absolute);
    EXPECT_TRUE(fluid.plain.stale(x.data(), y.data(), n, nullptr, 0, radius, skin));
}

// Each of the relative rule's tests on a pair it alone catches (reference: the pair's distance
// now, against the radius, and the list's entries): two particles, more than radius + skin apart
// at the build, whose displacements bring them within the radius; the other particles of the
// cloud, far away, do not move. The list must be stale: kept, it would miss the pair. The cases:
// cells next to each other (the displacements' difference a vector of 1.5 skins); cells two
// apart along x, with the cell between empty (1.5 skins along x); cells two apart along both
// axes (2.8 skins along each); a particle next to a fixed point (1.5 skins). 0.3 of each case's
// displacements keeps the list. Each of six deliberate errors in the rule (the cells two apart
// not compared; two apart along x, or along both, never stale; the skin doubled for cells next
// to each other, or for a fixed point's; the fixed points left out) makes this test fail.
TEST(NeighbourList, TheRelativeRuleCatchesEachWayAPairCloses) {
    const double radius = 0.05, skin = 0.01, c = radius + skin; // c: the grid's cell
    const sph::Bounds box{0, 0, 1, 0.5};
    struct Case {
        const char* name;
        double ax, ay, bx, by;     // the two particles at the build
        double dax, day, dbx, dby; // their displacements
        bool fixed;                // b is a fixed point (it does not move)
    };
    const Case cases[] = {
        {"cells next to each other", 2.5 * c, 2.5 * c, 3.5 * c + 0.3 * skin, 2.5 * c, 0.75 * skin,
         0.0, -0.75 * skin, 0.0, false},
        {"cells two apart along x", 3 * c - 0.1 * skin, 2.5 * c, 4 * c + 0.2 * skin, 2.5 * c,
         0.75 * skin, 0.1 * skin, -0.75 * skin, 0.0, false},
        {"cells two apart along both", 3 * c - 0.1 * skin, 3 * c - 0.1 * skin, 4 * c + 0.1 * skin,
         4 * c + 0.1 * skin, 1.4 * skin, 1.4 * skin, -1.4 * skin, -1.4 * skin, false},
        {"a fixed point", 2.5 * c, 2.5 * c, 3.5 * c + 0.3 * skin, 2.5 * c, 1.5 * skin, 0.0, 0.0,
         0.0, true},
    };
    for (const Case& k : cases) {
        // A still cloud far from the pair, so that the grid has other particles.
        std::vector<double> x{k.ax}, y{k.ay}, fx, fy;
        if (k.fixed) {
            fx.push_back(k.bx);
            fy.push_back(k.by);
        } else {
            x.push_back(k.bx);
            y.push_back(k.by);
        }
        for (int i = 0; i < 10; ++i) {
            x.push_back(0.8 + 0.01 * i);
            y.push_back(0.1 + 0.013 * i);
        }
        const std::size_t n = x.size();
        ASSERT_GT(std::hypot(k.ax - k.bx, k.ay - k.by), c) << k.name;
        sph::NeighbourList list;
        list.setRule(sph::NeighbourList::Rule::Relative);
        list.setFixedPoints(fx, fy);
        list.build(x.data(), y.data(), n, nullptr, 0, radius, skin, box);
        std::vector<double> xn = x, yn = y;
        xn[0] += k.dax;
        yn[0] += k.day;
        const double bx = k.bx + k.dbx, by = k.by + k.dby;
        if (!k.fixed) {
            xn[1] = bx;
            yn[1] = by;
        }
        ASSERT_LT(std::hypot(xn[0] - bx, yn[0] - by), radius) << k.name;
        ASSERT_LT(std::hypot(k.dax, k.day), 0.5 * (radius + 2 * skin)) << k.name;
        if (!k.fixed) {
            bool in_list = false;
            list.full().forEach(0, [&](std::size_t j) { in_list = in_list || j == 1; });
            ASSERT_FALSE(in_list) << k.name;
        }
        EXPECT_TRUE(list.stale(xn.data(), yn.data(), n, nullptr, 0, radius, skin)) << k.name;
        // 0.3 of the displacements keeps the list.
        for (std::size_t i = 0; i < 2; ++i) {
            xn[i] = x[i] + 0.3 * (xn[i] - x[i]);
            yn[i] = y[i] + 0.3 * (yn[i] - y[i]);
        }
        EXPECT_FALSE(list.stale(xn.data(), yn.data(), n, nullptr, 0, radius, skin)) << k.name;
    }
}

TEST(NeighbourList, DroppingAParticleRebuilds) {
    std::vector<double> x{0.1, 0.11, 0.12}, y{0.1, 0.1, 0.1};
    std::vector<std::uint8_t> skip{0, 0, 0};
    sph::NeighbourList list;
    list.update(x.data(), y.data(), 3, skip.data(), 0, 0.05, 0.01, {0, 0, 1, 1});
    skip[1] = 1;
    EXPECT_TRUE(list.update(x.data(), y.data(), 3, skip.data(), 1, 0.05, 0.01, {0, 0, 1, 1}));
    std::vector<std::size_t> seen;
    list.full().forEach(0, [&](std::size_t j) { seen.push_back(j); });
    EXPECT_EQ(seen, (std::vector<std::size_t>{2}));
}

} // namespace

// One run of a search, in its vector forms (AVX2 and AVX-512, those the CPU has) and its
// one-at-a-time form: the same entries in the same order, each the candidate of the run within
// reach and not the particle itself (reference: the test written out here), for runs of every
// length from 0 to 21 (whole vectors of four and of eight and every remainder), with candidates
// exactly at the reach (a squared distance equal to reach2 is outside, in all), and nothing
// written beyond kSearchOverwrite entries past the count.
TEST(NeighbourList, SearchRunVectorFormMatchesOneAtATime) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double xi = 0.25, yi = -0.5, reach2 = 0.5;
    const std::uint32_t self = 7;
    constexpr std::uint32_t kSentinel = 0xdeadbeef;
    for (std::uint32_t len = 0; len <= 21; ++len)
        for (int trial = 0; trial < 20; ++trial) {
            std::vector<double> xs(len + 3), ys(len + 3);
            std::vector<std::uint32_t> sorted(len + 3);
            const std::uint32_t begin = static_cast<std::uint32_t>(trial % 3);
            std::vector<std::uint32_t> want;
            for (std::uint32_t k = begin; k < begin + len; ++k) {
                xs[k] = xi + u(rng);
                ys[k] = yi + u(rng);
                if (k % 5 == 2) { // exactly at the reach: dx^2 = 0.25 + dy^2 = 0.25
                    xs[k] = xi - 0.5;
                    ys[k] = yi + 0.5;
                }
                sorted[k] = k % 6 == 1 ? self : 100 + k;
                const double dx = xi - xs[k], dy = yi - ys[k];
                if (dx * dx + dy * dy < reach2 && sorted[k] != self)
                    want.push_back(sorted[k]);
            }
            for (const sph::SearchForm form :
                 {sph::SearchForm::Scalar, sph::SearchForm::Avx2, sph::SearchForm::Avx512}) {
                if (!sph::canSearchWith(form))
                    continue;
                const int vector = static_cast<int>(form);
                std::vector<std::uint32_t> out(3 + len + sph::kSearchOverwrite + 4, kSentinel);
                const std::size_t c =
                    sph::searchRun(xi, yi, self, xs.data(), ys.data(), sorted.data(), begin,
                                   begin + len, reach2, out.data(), 3, form);
                ASSERT_EQ(c - 3, want.size()) << "length " << len << ", form " << vector;
                for (std::size_t e = 0; e < want.size(); ++e)
                    ASSERT_EQ(out[3 + e], want[e]) << "length " << len << ", entry " << e;
                for (std::size_t e = 0; e < 3; ++e)
                    ASSERT_EQ(out[e], kSentinel) << "written before the start";
                for (std::size_t e = c + sph::kSearchOverwrite; e < out.size(); ++e)
                    ASSERT_EQ(out[e], kSentinel) << "length " << len << ": written past the bound";
            }
        }
}

TEST(NeighbourList, BuildOfParticlesInGridOrderIsTheListOfAPlainBuild) {
    // Reference: a plain build (the grid sorted from the positions, the ranks made) of the same
    // renumbered particles. The build after gridOrder takes the grid as it stands, makes no
    // ranks and searches x, y themselves: each particle's list must be the same entries in the
    // same order, on every team size, with skipped particles and with particles outside the box
    // (clamped to its edge cells) and at non-finite positions (skipped, as a lost particle is).
    std::mt19937 rng(11);
    const std::size_t n = 4000;
    auto [x, y, key, skip] = randomCloud(rng, n, {-0.05, -0.05, 1.05, 0.65}, 0.05);
    x[3] = std::numeric_limits<double>::quiet_NaN();
    y[5] = std::numeric_limits<double>::infinity();
    skip[3] = skip[5] = 1;
    const std::size_t skipped = static_cast<std::size_t>(std::count(skip.begin(), skip.end(), 1));
    const sph::Bounds box{0.0, 0.0, 1.0, 0.6};
    const double radius = 0.02, skin = 0.004;
    const int threads_before = omp_get_max_threads();
    for (const int team : {1, 2, 3}) {
        omp_set_num_threads(team);
        sph::NeighbourList ordered;
        std::vector<std::uint32_t> order;
        ordered.gridOrder(x.data(), y.data(), n, skip.data(), radius, skin, box, key.data(), order);
        ASSERT_EQ(order.size(), n);
        std::vector<double> xo(n), yo(n);
        std::vector<std::uint8_t> so(n);
        for (std::size_t k = 0; k < n; ++k) {
            xo[k] = x[order[k]];
            yo[k] = y[order[k]];
            so[k] = skip[order[k]];
        }
        ordered.build(xo.data(), yo.data(), n, so.data(), skipped, radius, skin, box);
        EXPECT_TRUE(ordered.ranks().empty()) << "team " << team;
        sph::NeighbourList plain;
        plain.build(xo.data(), yo.data(), n, so.data(), skipped, radius, skin, box);
        ASSERT_EQ(plain.ranks().size(), n);
        ASSERT_EQ(ordered.grid().sorted(), plain.grid().sorted()) << "team " << team;
        std::size_t entries = 0;
        for (std::size_t i = 0; i < n; ++i) {
            ASSERT_EQ(ordered.count(i), plain.count(i)) << "particle " << i << ", team " << team;
            for (std::size_t e = 0; e < plain.count(i); ++e)
                ASSERT_EQ(ordered.list(i)[e], plain.list(i)[e])
                    << "particle " << i << " entry " << e << ", team " << team;
            entries += plain.count(i);
        }
        // About 9 particles within reach of each at this density, half of them forward.
        EXPECT_GT(entries, 3 * (n - skipped)) << "the lists are not empty";
    }
    omp_set_num_threads(threads_before);
}

TEST(NeighbourList, BuildAfterGridOrderRefusesParticlesNotRenumbered) {
    // The build after gridOrder takes gridOrder's grid as it stands (NeighbourGrid::renumbered),
    // so particles not renumbered into its order would get another particle's cell and a wrong
    // list without a word. Reference: the contract in neighbour_list.hpp; the build must throw
    // for the particles as they were (a cloud in random order, so the order is not the
    // identity), for one pair of particles swapped, and for another reach or box, and must
    // accept the particles renumbered.
    std::mt19937 rng(5);
    const std::size_t n = 2000;
    Cloud cloud = randomCloud(rng, n, {0.0, 0.0, 1.0, 0.6}, 0.0);
    // Plain references (the lambda below cannot capture structured bindings in C++20 as clang
    // 14 implements it).
    std::vector<double>&x = cloud.x, &y = cloud.y;
    std::vector<std::uint32_t>& key = cloud.key;
    std::vector<std::uint8_t>& skip = cloud.skip;
    const sph::Bounds box{0.0, 0.0, 1.0, 0.6};
    const double radius = 0.02, skin = 0.004;
    const std::size_t skipped = 0;
    std::vector<std::uint32_t> order;
    std::vector<double> xo(n), yo(n);
    const auto ordered = [&] {
        sph::NeighbourList list;
        list.gridOrder(x.data(), y.data(), n, skip.data(), radius, skin, box, key.data(), order);
        for (std::size_t k = 0; k < n; ++k) {
            xo[k] = x[order[k]];
            yo[k] = y[order[k]];
        }
        return list;
    };
    {
        sph::NeighbourList list = ordered();
        ASSERT_NE(xo, x) << "the cloud's order must not be the grid's";
        EXPECT_THROW(list.build(x.data(), y.data(), n, skip.data(), skipped, radius, skin, box),
                     sph::Error);
    }
    {
        // The first and last places are among those checked.
        sph::NeighbourList list = ordered();
        std::swap(xo.front(), xo.back());
        std::swap(yo.front(), yo.back());
        EXPECT_THROW(list.build(xo.data(), yo.data(), n, skip.data(), skipped, radius, skin, box),
                     sph::Error);
    }
    {
        sph::NeighbourList list = ordered();
        EXPECT_THROW(
            list.build(xo.data(), yo.data(), n, skip.data(), skipped, radius, 2 * skin, box),
            sph::Error);
    }
    {
        sph::NeighbourList list = ordered();
        const sph::Bounds other{0.0, 0.0, 1.5, 0.6};
        EXPECT_THROW(list.build(xo.data(), yo.data(), n, skip.data(), skipped, radius, skin, other),
                     sph::Error);
    }
    {
        sph::NeighbourList list = ordered();
        EXPECT_NO_THROW(
            list.build(xo.data(), yo.data(), n, skip.data(), skipped, radius, skin, box));
        EXPECT_TRUE(list.ranks().empty()) << "the build took gridOrder's grid";
        std::size_t entries = 0;
        for (std::size_t i = 0; i < n; ++i)
            entries += list.count(i);
        EXPECT_GT(entries, n) << "the lists are not empty";
    }
}

// The pair loop's shares of the rows (PairRowShares): whatever the rows' costs, each phase's
// rows of its parity are shared out once each, in contiguous shares in team order, and each
// boundary is the row of the parity whose cost before it is nearest its target (the
// definition: the boundary one row of the parity earlier or later is never nearer). The first
// phase's target is the even part of its cost; the second phase's, with no barrier between the
// phases, what makes the threads before the boundary take the even part of both phases' cost
// (a boundary that would come before the one before stays at it). The costs are the list's
// counts first (a nanosecond an entry, four a particle), then each row's cost halved towards
// the time given to timed(): the test keeps its own copy of them.
TEST(PairRowShares, SharesEachPhasesRowsOnceAtTheNearestBoundaries) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> ux(0.0, 1.0), uy(0.0, 0.5), cost(0.0, 1e-5);
    const std::size_t n = 3000;
    std::vector<double> x(n), y(n);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = ux(rng);
        y[i] = uy(rng) * uy(rng) * 2; // denser rows below
    }
    sph::NeighbourList list;
    ASSERT_TRUE(list.update(x.data(), y.data(), n, nullptr, 0, 0.026, 0.005, {0, 0, 1, 0.5}));
    const sph::NeighbourGrid& grid = list.grid();
    const int rows = grid.rows();
    ASSERT_GT(rows, 8);
    std::vector<double> costs(static_cast<std::size_t>(rows), 0.0);
    for (int r = 0; r < rows; ++r)
        for (std::uint32_t k = grid.rowBegin(r); k < grid.rowBegin(r + 1); ++k)
            costs[static_cast<std::size_t>(r)] +=
                1e-9 * (4.0 + double(list.count(grid.sorted()[k])));
    sph::PairRowShares shares;
    for (int round = 0; round < 4; ++round) {
        shares.prepare(list);
        for (std::size_t nt : {1, 2, 3, 5}) {
            // The cost of the rows of parity p before row b.
            const auto cost_before = [&](int p, int b) {
                double c = 0;
                for (int r = p; r < std::min(b, rows); r += 2)
                    c += costs[static_cast<std::size_t>(r)];
                return c;
            };
            for (int phase = 0; phase < 2; ++phase) {
                const auto before = [&](int b) { return cost_before(phase, b); };
                std::vector<int> taken(static_cast<std::size_t>(rows), 0);
                int last = 0;
                for (std::size_t t = 0; t < nt; ++t) {
                    const int begin = shares.start(phase, t, nt);
                    const int end = shares.start(phase, t + 1, nt);
                    ASSERT_GE(begin, last) << "phase " << phase << ", thread " << t << " of " << nt;
                    ASSERT_LE(end, rows);
                    ASSERT_TRUE(begin == rows || (begin & 1) == phase);
                    for (int r = begin; r < end; r += 2)
                        ++taken[static_cast<std::size_t>(r)];
                    const int previous = last;
                    last = begin;
                    if (t == 0)
                        continue;
                    const double all = cost_before(0, rows) + cost_before(1, rows);
                    const double target =
                        phase == 0 ? before(rows) * double(t) / double(nt)
                                   : std::clamp(all * double(t) / double(nt) -
                                                    cost_before(0, shares.start(0, t, nt)),
                                                0.0, before(rows));
                    const double off = std::abs(before(begin) - target);
                    const double tol = 1e-12 * all; // the sums' rounding
                    if (phase == 1 && t > 1 && begin == previous && before(begin) >= target - tol)
                        continue; // held at the boundary before
                    if (begin >= 2) {
                        EXPECT_LE(off, std::abs(before(begin - 2) - target) + tol)
                            << "round " << round << ", phase " << phase << ", thread " << t;
                    }
                    EXPECT_LE(off, std::abs(before(begin + 2) - target) + tol)
                        << "round " << round << ", phase " << phase << ", thread " << t;
                }
                EXPECT_EQ(shares.start(phase, 0, nt), std::min(phase, rows));
                EXPECT_EQ(shares.start(phase, nt, nt), rows);
                for (int r = 0; r < rows; ++r)
                    EXPECT_EQ(taken[static_cast<std::size_t>(r)], (r & 1) == phase ? 1 : 0)
                        << "row " << r << ", phase " << phase << ", " << nt << " threads";
            }
        }
        // This round's times: the last round all of it in the three lowest rows.
        for (int r = 0; r < rows; ++r) {
            const double t = round == 2 && r > 2 ? 0.0 : cost(rng);
            shares.timed(r, t);
            costs[static_cast<std::size_t>(r)] = 0.5 * (costs[static_cast<std::size_t>(r)] + t);
        }
    }
}

// The list's buffer keeps its first entries through every kind of reallocation: within the
// small buffers, from a small one to one mapped on its own (64 KB and up) and back, and between
// mapped ones that grow and shrink by pages (reference: the values written, one per entry).
TEST(EntryBuffer, KeepsItsEntriesThroughEveryReallocation) {
    sph::EntryBuffer b;
    EXPECT_EQ(b.size(), 0u);
    std::size_t written = 0;
    const auto fillTo = [&](std::size_t n) {
        b.resize(n);
        for (; written < n; ++written)
            b.data()[written] = static_cast<std::uint32_t>(written * 2654435761u);
    };
    const auto expectKept = [&](std::size_t n) {
        for (std::size_t k = 0; k < n; ++k)
            ASSERT_EQ(b.data()[k], static_cast<std::uint32_t>(k * 2654435761u)) << "entry " << k;
    };
    // Sizes in entries of 4 bytes: 1 000 (malloc's), 100 000 (mapped), 1 000 000 (a mapping
    // grown), 30 000 (shrunk by pages), 20 000 (back to malloc's), 0.
    fillTo(1000);
    b.reallocate(100000);
    EXPECT_EQ(b.capacity(), 100000u);
    EXPECT_EQ(b.size(), 1000u);
    expectKept(1000);
    fillTo(100000);
    b.resize(1000000); // beyond the capacity: room made
    EXPECT_GE(b.capacity(), 1000000u);
    expectKept(100000);
    written = 100000;
    fillTo(1000000);
    b.reallocate(30000);
    EXPECT_EQ(b.size(), 30000u);
    expectKept(30000);
    b.reallocate(20000);
    expectKept(20000);
    b.append(3, 7u);
    EXPECT_EQ(b.size(), 20003u);
    EXPECT_EQ(b.data()[20002], 7u);
    expectKept(20000);
    sph::EntryBuffer moved(std::move(b));
    EXPECT_EQ(moved.size(), 20003u);
    EXPECT_EQ(b.size(), 0u); // NOLINT(bugprone-use-after-move): a moved-from buffer is empty
    moved.reallocate(0);
    EXPECT_EQ(moved.capacity(), 0u);
}
