// Physics regression beside the pixels: the metrics series of the same short coarse runs as the
// reference images (test_reference_images.cpp), against tests/reference/<case>_metrics.csv.
// A physics change too small to move a particle by a pixel still changes the energies.
//
// Why these tolerances: on one build the runs are bitwise deterministic (1 vs 2 OpenMP threads
// give identical bytes: ImageControls.SameRenderOnOneAndTwoThreads), so every difference here
// is exactly 0. The tolerances only absorb what another compiler, libm or CPU does to floating
// point (FMA contraction, operation order, last bits of exp/pow), after ~1400 steps of
// amplification. Measured on this dam break: gcc 12 vs clang 14 give identical snapshots; gcc
// with -march=native -ffp-contract=fast (FMA) moves particles by ~1e-13 relative at t = 0.3 s
// and leaves every 9-digit metric unchanged. The tolerances sit ~1e6 above that (room for an
// unusual platform) and >= 10x below the smallest physics or numerics change tried, each of
// which must fail (MetricsControls.ViscosityChangeFails): alpha +10% changes ekin by 0.79 J and
// front_x by 1.3 mm, A +10% epot by 0.85 J, delta +10% column_height by 3.8 mm, even
// cfl 0.2 -> 0.18 changes ekin by 0.16 J and front_x by 0.3 mm.
#include <gtest/gtest.h>

#include <vector>

#include "regression.hpp"

using namespace sph;
using namespace sph::regress;

namespace {

// Energies, J per metre of depth (2D): ekin 0..250 J (dam), 0..450 J (bore); epot ~350..630 J
// (dam), ~1600..2080 J (bore). 0.01 J + 1e-5 relative: 0.012 J at the dam's 247 J.
const Tolerance kEkin{"ekin", 0.01, 1e-5};
const Tolerance kEpot{"epot", 0.01, 1e-5};
// Positions and heights (m): 2e-5 m = 1/1000 of the 0.02 m spacing. front_x and bore_x are the
// foremost particle's position, so a last-bit difference could only move them by swapping which
// particle is foremost -- a tie that the measured 1e-13 noise does not reach.
const Tolerance kFront{"front_x", 2e-5, 0};
const Tolerance kBoreX{"bore_x", 2e-5, 0};
const Tolerance kColumn{"column_height", 2e-5, 0};
const Tolerance kBoreHeight{"bore_height", 2e-5, 0};
// No fluid particle comes near the domain's edges in these short runs, so the count of
// particles inside is exact; a lost particle is a real change.
const Tolerance kInside{"n_fluid_inside", 0, 0};

} // namespace

std::vector<Tolerance> sph::regress::damBreakTolerances() {
    return {kEkin, kEpot, kFront, kColumn, kInside};
}
std::vector<Tolerance> sph::regress::boreTolerances() {
    return {kEkin, kEpot, kBoreX, kBoreHeight, kInside};
}

// Dam break, dx = 0.02 m, metrics at 0, 0.05, ..., 0.3 s: energies, front position, column
// height against tests/reference/dam_break_metrics.csv.
TEST(ReferenceMetrics, DamBreak) {
    EXPECT_TRUE(matchesReferenceMetrics("dam_break_metrics", cachedRun(damBreak()).metrics_csv,
                                        damBreakTolerances()));
}

// Bore, dx = 0.02 m, metrics at 0, 0.05, ..., 0.2 s: energies, bore front and height against
// tests/reference/bore_metrics.csv.
TEST(ReferenceMetrics, Bore) {
    EXPECT_TRUE(
        matchesReferenceMetrics("bore_metrics", cachedRun(bore()).metrics_csv, boreTolerances()));
}
