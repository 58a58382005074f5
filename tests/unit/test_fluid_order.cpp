// The fluid particles' storage order (Simulation::storedParticles): after each neighbour-list
// build the fluid particles are stored in its grid order, by id within a cell, while everything
// a reader sees in id order (particles(), snapshots, checkpoints) is the state of a simulation
// that never reorders (reference: the same steps of the integrator and rate evaluator over the
// case's particles in their own order, which must give the same bits: every sum takes its terms
// in the grid's order either way).
#include "sph/integrator.hpp"
#include "sph/neighbour_grid.hpp"
#include "sph/particles.hpp"
#include "sph/rates.hpp"
#include "sph/scene.hpp"
#include "sph/simulation.hpp"

#include <algorithm>
#include <cstring>
#include <gtest/gtest.h>
#include <numeric>
#include <omp.h>
#include <random>
#include <string>
#include <utility>

namespace {

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The shipped dam break, coarse, at a fixed step (the reference loop takes the same steps).
sph::Scene smallDam() {
    sph::Scene sc =
        sph::loadScene(std::string(SPH_SOURCE_DIR) + "/cases/dam_break.toml",
                       {sph::parseOverride("particles.dx=0.02"), sph::parseOverride("time.relax=0"),
                        sph::parseOverride("output.times=[]")});
    sc.solver.time.adaptive = false;
    sc.solver.time.dt = 2e-4;
    // The gate removed from the start (as a relaxation's end removes it).
    for (std::size_t i = sc.particles.n_fluid; i < sc.particles.size(); ++i)
        sc.particles.lost[i] = sc.particles.gate[i];
    return sc;
}

constexpr int kSteps = 400; // 0.08 s: the column has slumped, many builds

TEST(FluidOrder, StoredInTheGridOrderOfTheLastBuild) {
    const sph::Scene sc = smallDam();
    sph::Simulation sim(sc.solver, sc.particles, sc.domain);
    for (int k = 0; k < kSteps; ++k)
        sim.step();
    ASSERT_GT(sim.neighbourBuilds(), 5u);
    const std::size_t nf = sim.storedParticles().n_fluid;
    const std::vector<std::uint32_t>& ids = sim.fluidIds();
    ASSERT_EQ(ids.size(), nf);
    std::vector<std::uint32_t> sorted_ids(ids);
    std::sort(sorted_ids.begin(), sorted_ids.end());
    std::vector<std::uint32_t> iota(nf);
    std::iota(iota.begin(), iota.end(), 0u);
    EXPECT_EQ(sorted_ids, iota); // a permutation
    EXPECT_NE(ids, iota);        // and not the case's order
    // The list's grid visits the stored particles in index order.
    const std::vector<std::uint32_t>& visit = sim.fluidGrid().sorted();
    std::size_t in_order = 0;
    while (in_order < visit.size() && visit[in_order] == in_order)
        ++in_order;
    EXPECT_EQ(in_order, visit.size());
    // That order is the grid order, by id within a cell, of the case's particles at the
    // positions of the last build (the checkpoint's, in id order), the lost ones last.
    const sph::SimulationState st = sim.state();
    const sph::NeighbourList::State& nb = st.evaluator.neighbours;
    ASSERT_TRUE(nb.valid);
    sph::NeighbourGrid by_id;
    by_id.build(nb.x0.data(), nb.y0.data(), nf, nb.skip.empty() ? nullptr : nb.skip.data(),
                (2.0 + sph::kNeighbourSkin) * sc.solver.h(), sc.domain);
    ASSERT_EQ(by_id.sorted().size(), visit.size());
    EXPECT_TRUE(std::equal(by_id.sorted().begin(), by_id.sorted().end(), ids.begin()));
    // The stored particles and the id-ordered view agree particle by particle.
    const sph::ParticleSet view = sim.particles();
    const sph::ParticleSet& stored = sim.storedParticles();
    for (std::size_t i = 0; i < nf; ++i)
        ASSERT_EQ(view.x[ids[i]], stored.x[i]) << i;
}

TEST(FluidOrder, OutputsAreInIdOrderAndTheSameBits) {
    const sph::Scene sc = smallDam();
    sph::Simulation sim(sc.solver, sc.particles, sc.domain);
    // The reference: the same leapfrog steps over particles that stay in the case's order.
    sph::ParticleSet ref = sc.particles;
    ref.e.clear();
    sph::RateEvaluator ev(sc.solver, ref, sc.domain);
    sph::Rates rates;
    sph::IntegratorScratch scratch;
    const sph::ActiveTerms terms = sph::activeTerms(sc.solver.physics);
    ASSERT_FALSE(terms.shepard || terms.shifting || terms.energy);
    ev.evaluate(ref, rates);
    for (int k = 0; k < kSteps; ++k) {
        sim.step();
        sph::integratorStep(
            sc.solver.time.integrator, ref, rates, sc.solver.time.dt,
            [&](const sph::ParticleSet& s, sph::Rates& r) { ev.evaluate(s, r); }, terms, scratch);
    }
    ASSERT_EQ(sim.lostCount(), 0u);
    const sph::ParticleSet view = sim.particles();
    EXPECT_TRUE(sameBits(view.x, ref.x));
    EXPECT_TRUE(sameBits(view.y, ref.y));
    EXPECT_TRUE(sameBits(view.u, ref.u));
    EXPECT_TRUE(sameBits(view.v, ref.v));
    EXPECT_TRUE(sameBits(view.rho, ref.rho));
    // The checkpoint's state: particles and rates by id.
    const sph::SimulationState st = sim.state();
    EXPECT_TRUE(sameBits(st.particles.x, ref.x));
    EXPECT_TRUE(sameBits(st.particles.rho, ref.rho));
    EXPECT_TRUE(sameBits(st.rates.ax, rates.ax));
    EXPECT_TRUE(sameBits(st.rates.drho, rates.drho));
    EXPECT_TRUE(sameBits(st.evaluator.pressure, ev.pressure()));
    // The snapshot: the fluid particles by id, then the boundary ones.
    const sph::Snapshot snap = sim.snapshot();
    ASSERT_GE(snap.size(), ref.n_fluid);
    for (std::size_t k = 0; k < ref.n_fluid; ++k) {
        ASSERT_EQ(snap.id[k], static_cast<std::int64_t>(k));
        ASSERT_EQ(snap.x[k], ref.x[k]) << k;
        ASSERT_EQ(snap.u[k], ref.u[k]) << k;
        ASSERT_EQ(snap.rho[k], ref.rho[k]) << k;
    }
    // Restored into a fresh simulation, the particles are stored as the run had them.
    sph::Simulation back(sc.solver, sc.particles, sc.domain);
    back.restore(st);
    EXPECT_EQ(back.fluidIds(), sim.fluidIds());
    EXPECT_TRUE(sameBits(back.storedParticles().x, sim.storedParticles().x));
    EXPECT_TRUE(sameBits(back.rates().ax, sim.rates().ax));
    back.step();
    sim.step();
    EXPECT_TRUE(sameBits(back.storedParticles().rho, sim.storedParticles().rho));
}

} // namespace

namespace {

// Renumbering (reference: renumber() of each array, one at a time): the same arrays on teams of
// 1 to 4 threads, for a renumbering that moves a few entries a short way (a list rebuild's, whose
// entries mostly stay in their thread's range) and for a shuffle (most entries come from another
// thread's range); the entries after the renumbered ones, and the flags all equal, unchanged.
TEST(FluidOrder, RenumberingIsRenumberOfEachArrayOnEveryTeamSize) {
    const std::size_t n = 6000, m = 5000;
    std::mt19937 rng(9);
    std::vector<std::uint32_t> local(m), shuffled(m);
    std::iota(local.begin(), local.end(), 0u);
    for (std::size_t k = 0; k + 40 < m; k += 37) // swaps of entries up to 40 apart
        std::swap(local[k], local[k + rng() % 40]);
    std::iota(shuffled.begin(), shuffled.end(), 0u);
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    sph::ParticleSet p;
    p.resize(n);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
        p.x[i] = u(rng);
        p.y[i] = u(rng);
        p.u[i] = u(rng);
        p.v[i] = u(rng);
        p.rho[i] = 1000 + u(rng);
        p.e[i] = u(rng);
        p.lost[i] = rng() % 5 == 0;
        p.kind[i] = i < m ? sph::ParticleKind::Fluid : sph::ParticleKind::Boundary;
    }
    std::vector<double> fluid_only(m); // an array of the fluid particles only
    for (double& v : fluid_only)
        v = u(rng);
    const int threads = omp_get_max_threads();
    for (const std::vector<std::uint32_t>* from : {&local, &shuffled}) {
        sph::ParticleSet want = p;
        std::vector<double> want_fluid = fluid_only, spare;
        for (std::vector<double>* a : {&want.x, &want.y, &want.u, &want.v, &want.rho, &want.e})
            sph::renumber(*a, *from, spare);
        std::vector<std::uint8_t> spare8;
        sph::renumber(want.lost, *from, spare8);
        sph::renumber(want_fluid, *from, spare);
        for (int nt = 1; nt <= 4; ++nt) {
            omp_set_num_threads(nt);
            sph::ParticleSet got = p;
            std::vector<double> got_fluid = fluid_only, ax(3, 7.0);
            sph::Renumbering r(*from);
            sph::addParticleArrays(got, r);
            r.add(got_fluid);
            r.run(ax);
            EXPECT_EQ(ax.size(), 3u);
            const std::string where =
                std::to_string(nt) + " threads, " + (from == &local ? "local" : "shuffled");
            for (auto [g, w] : {std::pair{&got.x, &want.x},
                                {&got.y, &want.y},
                                {&got.u, &want.u},
                                {&got.v, &want.v},
                                {&got.rho, &want.rho},
                                {&got.e, &want.e},
                                {&got_fluid, &want_fluid}})
                ASSERT_TRUE(sameBits(*g, *w)) << where;
            ASSERT_EQ(got.lost, want.lost) << where;
            ASSERT_EQ(got.kind, p.kind) << where;
            ASSERT_EQ(got.gate, p.gate) << where;
        }
    }
    omp_set_num_threads(threads);
}

} // namespace
