// The rate evaluation's phases (RateEvaluator::evaluate): neighbours, pressure, fluid pairs
// (fluid_pairs.cpp), boundary force and wall terms (wall_terms.cpp).
#include "sph/rates.hpp"

#include "fluid_pairs.hpp"
#include "sph/parallel.hpp"
#include "sph/physics.hpp"
#include "wall_terms.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <type_traits>

namespace sph {
namespace {

/// How many of v[0 .. n) are not zero, one byte a particle summed by vector instructions in
/// byte-wide counts (255 vectors at most, then added up): about 0.2 us for the 10 k fluid particles
/// of the dam break at dx = 0.005, where std::count_if's 64-bit count took 3 us, and cheaper than a
/// parallel loop's start and join even at a million particles.
SPH_ISA_CLONES std::size_t countNonZero(const std::uint8_t* __restrict v, std::size_t n) {
    constexpr std::size_t kLanes = 64, kChunk = 255 * kLanes;
    std::size_t total = 0;
    for (std::size_t b = 0; b < n; b += kChunk) {
        const std::size_t e = std::min(n, b + kChunk);
        std::uint8_t count[kLanes] = {};
        std::size_t i = b;
        for (; i + kLanes <= e; i += kLanes)
            for (std::size_t l = 0; l < kLanes; ++l)
                count[l] = static_cast<std::uint8_t>(count[l] + (v[i + l] != 0));
        for (const std::uint8_t c : count)
            total += c;
        for (; i < e; ++i)
            total += v[i] != 0;
    }
    return total;
}

} // namespace

RateEvaluator::RateEvaluator(const SolverConfig& cfg, const ParticleSet& initial, const Bounds& box)
    : cfg_(cfg), terms_(activeTerms(cfg.physics)), box_(box), ids_(initial.n_fluid) {
    std::iota(ids_.begin(), ids_.end(), 0u);
    // Still walls: the list lives while the flow's particles move alike (setMovingBoundary
    // goes back to the absolute rule, which also holds for walls that move on their own).
    fluid_list_.setRule(NeighbourList::Rule::Relative);
    rebuildBoundaryGrid(initial);
}

void RateEvaluator::rebuildFluidList(const ParticleSet& s, std::size_t lost,
                                     const FluidReorder& reorder, bool with_wall_pairs) {
    const std::size_t nf = s.n_fluid;
    const double radius = 2.0 * cfg_.h(), skin = kNeighbourSkin * cfg_.h();
    // Becomes the new ids: the ids' second buffer, kept from build to build, because a fresh
    // array of 4 B a particle costs its pages' first-touch faults at every build (at a million
    // particles 10 ms of a build's 30 on this machine kind, on one thread while the others wait).
    std::vector<std::uint32_t>& from = next_ids_;
    bool renumbered = false;
    if (reorder) {
        fluid_list_.gridOrder(s.x.data(), s.y.data(), nf, s.lost.data(), radius, skin, box_,
                              ids_.data(), from);
        bool same = true;
        for (std::size_t k = 0; k < nf && same; ++k)
            same = from[k] == k;
        if (!same) {
            reorder(from);
            renumbered = true;
        }
    }
    NeighbourList::TeamWork work;
    std::function<void(std::size_t, std::size_t)> pressures;
    if (renumbered) {
        // The list's padding names the particle of id 0 of the case, as unordered: its new
        // index is the place of its old one.
        fluid_list_.setPadding(static_cast<std::uint32_t>(
            std::find(from.begin(), from.end(), fluid_list_.padding()) - from.begin()));
        // The pressures the stage before this evaluation may have computed (stage_pass_done):
        // made again from the renumbered densities (the same values, element by element, and no
        // array to renumber them through); from made the new ids.
        if (pressure_.size() == nf)
            pressures = pressurePass(s);
        std::uint32_t* const f = from.data();
        const std::uint32_t* const ids = ids_.data();
        work.ranges = [&pressures, f, ids](std::size_t begin, std::size_t end) {
            if (pressures)
                pressures(begin, end);
            for (std::size_t k = begin; k < end; ++k)
                f[k] = ids[f[k]];
        };
    }
    std::atomic<std::size_t> next_chunk{0};
    if (with_wall_pairs) {
        wall_pairs_.begin(walls_.x.size());
        work.after = [&](const double* gx, const double* gy) {
            wall_pairs_.search(fluid_list_.grid(), gx, gy, radius + skin, walls_.x, walls_.y,
                               next_chunk);
        };
    }
    fluid_list_.build(s.x.data(), s.y.data(), nf, s.lost.data(), lost, radius, skin, box_, &work);
    if (with_wall_pairs) {
        wall_pairs_.finish(nf);
        wall_pairs_stale_ = false;
    }
    if (renumbered)
        ids_.swap(from);
}

void RateEvaluator::sortBoundary(const ParticleSet& s, bool with_wall_grid, bool keep_same) {
    // The boundary grids hold the active boundary particles only, indexed into the full arrays.
    const std::size_t nf = s.n_fluid;
    next_skip_.resize(s.size());
    std::fill_n(next_skip_.begin(), nf, std::uint8_t(1));
    for (std::size_t i = nf; i < s.size(); ++i)
        next_skip_[i] = s.lost[i] != 0;
    // A grid is kept when building it again would give the same one (the same particles in it,
    // each in the same cell): most evaluations of a scene with moving walls, whose bodies
    // cross a cell every few hundred steps.
    keep_same = keep_same && next_skip_ == skip_;
    skip_.swap(next_skip_);
    const double* x = s.x.data();
    const double* y = s.y.data();
    const std::uint8_t* skip = skip_.data();
    if (!(keep_same && boundary_grid_.sameCells(x, y, s.size(), skip, nf))) {
        boundary_grid_.build(x, y, s.size(), skip, std::max(cfg_.physics.r0, 1e-12), box_);
        boundary_grid_.markOccupied();
    }
    if (with_wall_grid &&
        !(keep_same && wall_grid_current_ && wall_grid_.sameCells(x, y, s.size(), skip, nf))) {
        wall_grid_.build(x, y, s.size(), skip, 2.0 * cfg_.h(), box_);
        wall_grid_.markOccupied();
    }
    wall_grid_current_ = with_wall_grid;
}

void RateEvaluator::rebuildBoundaryGrid(const ParticleSet& s) {
    sortBoundary(s, terms_.wall_pressure || terms_.shifting, false);
    // The wall particles' own arrays and pairs serve the wall pressure only (shifting reads the
    // grid).
    wall_pairs_stale_ = true;
    if (terms_.wall_pressure)
        wallVolumes(s, cfg_, wall_grid_, walls_);
    // The wall pairs of still walls are searched at the list's builds: the fluid near the wall
    // particles may move the skin from there, no more.
    if (terms_.wall_pressure && !moving_)
        fluid_list_.setFixedPoints(walls_.x, walls_.y);
    else
        fluid_list_.setFixedPoints({}, {});
}

void RateEvaluator::setMovingBoundary(const ParticleSet& s) {
    moving_ = true;
    fluid_list_.setRule(NeighbourList::Rule::Absolute);
    n_fluid_ = s.n_fluid;
    const std::size_t nb = s.nBoundary();
    boundary_ax_.resize(nb, 0.0);
    boundary_ay_.resize(nb, 0.0);
    rebuildBoundaryGrid(s);
    if (!terms_.wall_pressure)
        return;
    // A body's wall volumes are those of its particles at their case positions (a rigid body
    // keeps its own spacing), kept by particle through the reorderings of its moves.
    volume_of_.assign(nb, 0.0);
    const std::vector<std::uint32_t>& order = wall_grid_.sorted();
    for (std::size_t q = 0; q < order.size(); ++q)
        volume_of_[order[q] - s.n_fluid] = walls_.volume[q];
    wall_pairs_stale_ = true;
}

void RateEvaluator::buildMovingWallPairs(const ParticleSet& s, const double* x, const double* y) {
    // skip_ as the last sortBoundary() made it (the same losses).
    NeighbourGrid order_grid; // the wall grid's order at these positions
    order_grid.build(x, y, s.size(), skip_.data(), 2.0 * cfg_.h(), box_);
    wall_order_ = order_grid.sorted();
    const std::size_t nq = wall_order_.size();
    pair_x0_.resize(nq);
    pair_y0_.resize(nq);
    walls_.x.resize(nq);
    walls_.y.resize(nq);
    walls_.volume.resize(nq);
    for (std::size_t q = 0; q < nq; ++q) {
        const std::size_t w = wall_order_[q];
        pair_x0_[q] = walls_.x[q] = x[w];
        pair_y0_[q] = walls_.y[q] = y[w];
        walls_.volume[q] = volume_of_[w - s.n_fluid];
    }
    wall_pairs_.build(fluid_list_, walls_.x, walls_.y, s.n_fluid);
    wall_pairs_stale_ = false;
}

RateEvaluator::State RateEvaluator::state() const {
    State st{fluid_list_.state(), pressure_, {}, {}};
    // Back to id order.
    const std::size_t n = ids_.size();
    const auto by_id = [&](auto& a) {
        if (a.size() != n)
            return;
        std::remove_reference_t<decltype(a)> out(n);
        for (std::size_t i = 0; i < n; ++i)
            out[ids_[i]] = a[i];
        a.swap(out);
    };
    by_id(st.neighbours.x0);
    by_id(st.neighbours.y0);
    by_id(st.neighbours.skip);
    by_id(st.pressure);
    if (moving_ && terms_.wall_pressure && !wall_pairs_stale_) {
        // Entries of particles outside the wall grid (removed gates) are never read back.
        const std::size_t nf = n_fluid_;
        const std::size_t nb = boundary_ax_.size();
        st.wall_x0.assign(nb, 0.0);
        st.wall_y0.assign(nb, 0.0);
        for (std::size_t q = 0; q < wall_order_.size(); ++q) {
            st.wall_x0[wall_order_[q] - nf] = pair_x0_[q];
            st.wall_y0[wall_order_[q] - nf] = pair_y0_[q];
        }
    }
    return st;
}

void RateEvaluator::restore(const State& st, const ParticleSet& s, const FluidReorder& reorder) {
    rebuildBoundaryGrid(s);
    const std::size_t nf = s.n_fluid;
    ids_.resize(nf);
    std::iota(ids_.begin(), ids_.end(), 0u);
    pressure_ = st.pressure;
    const NeighbourList::State& nb = st.neighbours;
    if (reorder && nb.valid && nb.x0.size() == nf) {
        // The storage order of the last build: its grid order at the build's positions and
        // losses, ids (here the indices) ordering each cell.
        std::vector<std::uint32_t> from;
        fluid_list_.gridOrder(nb.x0.data(), nb.y0.data(), nf,
                              nb.skip.empty() ? nullptr : nb.skip.data(), 2.0 * cfg_.h(),
                              kNeighbourSkin * cfg_.h(), box_, ids_.data(), from);
        reorder(from);
        ids_ = from;
        fluid_list_.setPadding(
            static_cast<std::uint32_t>(std::find(ids_.begin(), ids_.end(), 0u) - ids_.begin()));
        NeighbourList::State renumbered = nb;
        std::vector<double> spare;
        renumber(renumbered.x0, from, spare);
        renumber(renumbered.y0, from, spare);
        std::vector<std::uint8_t> spare8;
        renumber(renumbered.skip, from, spare8);
        if (pressure_.size() == nf)
            renumber(pressure_, from, spare);
        fluid_list_.restore(renumbered, 2.0 * cfg_.h(), kNeighbourSkin * cfg_.h(), box_);
    } else {
        fluid_list_.setPadding(0);
        fluid_list_.restore(nb, 2.0 * cfg_.h(), kNeighbourSkin * cfg_.h(), box_);
    }
    if (moving_ && terms_.wall_pressure && st.wall_x0.size() == s.nBoundary() &&
        st.wall_y0.size() == s.nBoundary()) {
        // The wall pairs as the uninterrupted run built them: from the walls where they were at
        // that build, then the walls' current positions.
        std::vector<double> x(s.x), y(s.y);
        std::copy(st.wall_x0.begin(), st.wall_x0.end(), x.begin() + s.n_fluid);
        std::copy(st.wall_y0.begin(), st.wall_y0.end(), y.begin() + s.n_fluid);
        buildMovingWallPairs(s, x.data(), y.data());
        for (std::size_t q = 0; q < wall_order_.size(); ++q) {
            walls_.x[q] = s.x[wall_order_[q]];
            walls_.y[q] = s.y[wall_order_[q]];
        }
    }
}

bool RateEvaluator::moveBoundary(const ParticleSet& s, std::size_t lost, bool rebuilt,
                                 const FluidReorder& reorder) {
    sortBoundary(s, terms_.shifting, true);
    if (!terms_.wall_pressure)
        return rebuilt;
    const std::size_t nf = s.n_fluid;
    // The wall pairs hold every pair within 2h + skin at their build: a pair within the support
    // now is among them while the fluid particles (the list's rule) and the wall particles have
    // each moved less than half the skin since.
    if (!rebuilt && !wall_pairs_stale_) {
        const double half_skin = 0.5 * kNeighbourSkin * cfg_.h();
        bool far = false;
        for (std::size_t q = 0; q < wall_order_.size() && !far; ++q) {
            const double dx = s.x[wall_order_[q]] - pair_x0_[q];
            const double dy = s.y[wall_order_[q]] - pair_y0_[q];
            far = dx * dx + dy * dy > half_skin * half_skin;
        }
        if (far) {
            rebuildFluidList(s, lost, reorder, false);
            rebuilt = true;
        }
    }
    if (rebuilt || wall_pairs_stale_)
        buildMovingWallPairs(s, s.x.data(), s.y.data());
    const std::size_t nq = wall_order_.size();
    for (auto* v : {&walls_.u, &walls_.v, &walls_.gx, &walls_.gy})
        v->resize(nq);
    for (std::size_t q = 0; q < nq; ++q) {
        const std::size_t w = wall_order_[q];
        walls_.x[q] = s.x[w];
        walls_.y[q] = s.y[w];
        walls_.u[q] = s.u[w];
        walls_.v[q] = s.v[w];
        walls_.gx[q] = -boundary_ax_[w - nf];
        walls_.gy[q] = -cfg_.physics.gravity - boundary_ay_[w - nf];
    }
    return rebuilt;
}

std::function<void(std::size_t, std::size_t)> RateEvaluator::pressurePass(const ParticleSet& s) {
    const std::size_t nf = s.n_fluid;
    pressure_.resize(nf);
    return [this, &s](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i)
            pressure_[i] = pressureFromDensity(s.rho[i], cfg_.physics);
    };
}

std::function<void(std::size_t, std::size_t)> RateEvaluator::stagePass(const ParticleSet& s) {
    stage_moved_ = fluid_list_.movedInPlace();
    stage_displacements_ = {};
    if (!stage_moved_)
        return pressurePass(s);
    return [this, &s, pressures = pressurePass(s)](std::size_t begin, std::size_t end) {
        pressures(begin, end);
        const NeighbourList::Displacements d =
            fluid_list_.moved(begin, end, s.x.data(), s.y.data(), s.lost.data());
#pragma omp critical(sph_stage_moved)
        stage_displacements_.add(d);
    };
}

void RateEvaluator::evaluate(const ParticleSet& s, Rates& out, PhaseTimes* times,
                             bool stage_pass_done, const FluidReorder& reorder) {
    const std::size_t nf = s.n_fluid;
    {
        PhaseTimer t(times, PhaseTimes::Neighbours);
        const std::size_t lost = countNonZero(s.lost.data(), nf);
        const double radius = 2.0 * cfg_.h(), skin = kNeighbourSkin * cfg_.h();
        bool rebuilt = false;
        const bool moved_taken = stage_pass_done && stage_moved_;
        stage_moved_ = false; // taken once
        if (moved_taken ? fluid_list_.stale(s.x.data(), s.y.data(), nf, s.lost.data(), lost, radius,
                                            skin, stage_displacements_)
                        : fluid_list_.stale(s.x.data(), s.y.data(), nf, s.lost.data(), lost, radius,
                                            skin)) {
            rebuildFluidList(s, lost, reorder, !moving_ && terms_.wall_pressure);
            rebuilt = true;
        }
        if (moving_)
            rebuilt = moveBoundary(s, lost, rebuilt, reorder);
        else if (terms_.wall_pressure && wall_pairs_stale_) {
            wall_pairs_.build(fluid_list_, walls_.x, walls_.y, nf);
            wall_pairs_stale_ = false;
        }
    }
    {
        PhaseTimer t(times, PhaseTimes::Pressure);
        if (!stage_pass_done)
            forRanges(nf, pressurePass(s));
        if (terms_.wall_pressure)
            wallPressures(s, cfg_, wall_pairs_, pressure_, walls_, moving_);
    }
    {
        PhaseTimer t(times, PhaseTimes::FluidForces);
        // Sized (and zeroed) only when the sizes change, not in every step: the fluid pair
        // loop writes every particle's rates, zero for a lost one, and the other loops add to
        // them.
        if (out.ax.size() != nf || out.de.size() != (terms_.energy ? nf : 0) ||
            out.xu.size() != (terms_.xsph ? nf : 0))
            out.resize(nf, terms_.xsph, terms_.energy);
        fluidPairRates(s, cfg_, terms_, fluid_list_, pressure_, out, &row_shares_);
    }
    {
        PhaseTimer t(times, PhaseTimes::BoundaryForce);
        boundaryAndWallForces(s, cfg_, boundary_grid_,
                              terms_.wall_pressure ? &wall_pairs_ : nullptr, pressure_, walls_,
                              moving_, out);
    }
}

} // namespace sph
