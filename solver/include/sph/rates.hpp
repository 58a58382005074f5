#pragma once
// The right-hand side of the SPH equations: given positions, velocities and densities, the
// density rate (eq. 1, plus optional diffusion), acceleration (eq. 8: pressure and viscosity over
// fluid neighbours, boundary force eq. 7 or 6 over boundary neighbours, gravity) and, when asked,
// the internal-energy rate (eq. 3) and the XSPH correction. Evaluated as named, timed phases:
//   neighbours (fluid list, wall pairs) -> pressure (EOS, P/rho^2, wall pressures) -> fluid pair
//   terms -> boundary force and wall terms
// in rates.cpp, over the loops of solver/src/fluid_pairs.cpp and wall_terms.cpp (Shepard:
// shepard.cpp; the wall pairs: wall_pairs.hpp).
#include "sph/neighbour_grid.hpp"
#include "sph/neighbour_list.hpp"
#include "sph/params.hpp"
#include "sph/particles.hpp"
#include "sph/phase_timer.hpp"
#include "sph/wall_pairs.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace sph {

/// Verlet skin of the fluid neighbour list, in units of h.
inline constexpr double kNeighbourSkin = 0.2;

/// Renumbers a caller's fluid particles: the particle stored at from[k] moves to index k, in
/// the ParticleSet the evaluator reads and in every other per-fluid-particle array the caller
/// keeps (the rate evaluator renumbers its own).
using FluidReorder = std::function<void(const std::vector<std::uint32_t>& from)>;

class RateEvaluator {
public:
    /// `box` is the domain (walls included) the neighbour grids cover. The boundary particles'
    /// grid is built here once: they never move.
    RateEvaluator(const SolverConfig& cfg, const ParticleSet& initial, const Bounds& box);

    /// Re-sorts the active boundary particles (after a gate is removed).
    void rebuildBoundaryGrid(const ParticleSet& s);

    /// Declares that boundary particles move (prescribed motion): from then on every
    /// evaluate() re-sorts the boundary grids at the current positions, takes the wall
    /// particles' velocities (s.u, s.v) and accelerations (boundaryAcceleration()) into the wall
    /// terms, and rebuilds the neighbour list and wall pairs once a wall particle has moved half
    /// the Verlet skin since their last build. Call once, before the first evaluate of a run
    /// whose walls move, with the boundary particles of `s` at their case positions (the wall
    /// volumes are those of the bodies' own spacing there), and again after a gate is removed;
    /// a scene without motion never calls it and runs the static code.
    void setMovingBoundary(const ParticleSet& s);
    bool movingBoundary() const { return moving_; }
    /// The boundary particles' accelerations (m/s^2), indexed by i - n_fluid: the caller sets
    /// them with the positions before each evaluate() (moving boundary only).
    std::vector<double>& boundaryAccelerationX() { return boundary_ax_; }
    std::vector<double>& boundaryAccelerationY() { return boundary_ay_; }

    /// Fills `out` for the fluid particles of `s`. Lost particles get zero rates.
    /// `stage_pass_done`: stagePass(s) has been run over every fluid particle of `s` as it is
    /// now, so the evaluation takes its pressures and the list check's displacement from it.
    /// `reorder` (empty: none): at each build of the fluid list the evaluator first renumbers
    /// the fluid particles into the build's grid order, with the particles of a cell by id and
    /// the lost ones last by id (NeighbourList::gridOrder), through reorder, which must renumber
    /// `s` itself; ids() follows. The grid order is then the index order, and the pair loops
    /// read consecutive particles. The order of every sum over a particle's neighbours is the
    /// grid's, which the ids fix: the rates are the same bits, renumbered.
    void evaluate(const ParticleSet& s, Rates& out, PhaseTimes* times = nullptr,
                  bool stage_pass_done = false, const FluidReorder& reorder = {});
    /// The id of each fluid particle as stored: ids()[i] is the index that particle i had in
    /// the ParticleSet the evaluator was made with (the identity until a reorder).
    const std::vector<std::uint32_t>& ids() const { return ids_; }

    /// evaluate()'s element-wise first pass, each fluid particle's pressure (the equation of
    /// state), P/rho^2 and 1/rho from its density, as a function over ranges [begin, end) of
    /// the fluid particles of `s`, for the integrator stage before an evaluation to run in its
    /// own loop (integratorStage's `then`): the same values in one parallel region fewer.
    std::function<void(std::size_t, std::size_t)> pressurePass(const ParticleSet& s);
    /// The pass the stage before an evaluation runs (integratorStage's `then`, each range once
    /// its positions and densities are final): pressurePass's, and for a list of particles in
    /// its grid's order (NeighbourList::movedInPlace) the list check's displacements since
    /// the build (NeighbourList::moved), so that the evaluation's check neither
    /// sweeps the particles again nor starts a team to. evaluate() with `stage_pass_done` takes
    /// both; the same values as evaluate() makes without it.
    std::function<void(std::size_t, std::size_t)> stagePass(const ParticleSet& s);

    /// Shepard re-initialisation of the fluid density from the current positions:
    /// rho_i = sum_j m W_ij / sum_j (m / rho_j) W_ij over fluid neighbours, self included.
    void shepard(ParticleSet& s);

    /// The optional terms evaluate() computes (from the physics settings, fixed for the run).
    const ActiveTerms& terms() const { return terms_; }
    /// Pressure of every fluid particle from the last evaluate() (Pa).
    const std::vector<double>& pressure() const { return pressure_; }
    /// Grid of the fluid neighbour list: valid for searches up to 2h around current positions.
    const NeighbourGrid& fluidGrid() const { return fluid_list_.grid(); }
    /// The fluid neighbour list of the last evaluate(): valid for the positions it saw.
    const NeighbourList& fluidNeighbours() const { return fluid_list_; }
    /// The active boundary particles in cells of 2h (built when the wall pressure or particle
    /// shifting is on; empty otherwise).
    const NeighbourGrid& wallGrid() const { return wall_grid_; }

    /// What evaluate() carries from one call to the next (the neighbour list's build, the last
    /// pressures): a checkpoint holds it so that a resumed run is bitwise the uninterrupted one.
    /// Per fluid particle in id order; with the build's positions and losses it fixes the
    /// storage order a reordering evaluator had (restore() makes it again).
    struct State {
        NeighbourList::State neighbours;
        std::vector<double> pressure;
        /// Moving boundary only (empty otherwise): the boundary particles' positions at the last
        /// build of the wall pairs, indexed by i - n_fluid.
        std::vector<double> wall_x0, wall_y0;
    };
    State state() const;
    /// Restores `st` for the particles `s` (whose gate flags and losses it must match), given in
    /// id order. With `reorder`, the fluid particles are renumbered through it into the order
    /// the evaluator had when `st` was taken (the grid order of the list's last build), as
    /// evaluate() renumbers them.
    void restore(const State& st, const ParticleSet& s, const FluidReorder& reorder = {});

    /// The wall grid's particles in its order (wall_grid_.sorted()), so that the wall-pair loop
    /// reads each run of a particle's candidates as consecutive values.
    struct WallArrays {
        std::vector<double> x, y;   ///< m, fixed from one rebuildBoundaryGrid to the next
        std::vector<double> volume; ///< m^2 (wallVolume), the same
        std::vector<double> rho; ///< kg/m^3, from the extrapolated pressure (EOS); each evaluate()
        std::vector<double> inv_rho;     ///< 1 / rho (m^3/kg)
        std::vector<double> mass;        ///< rho V (kg/m)
        std::vector<double> p_over_rho2; ///< P_w/rho_w^2 (m^5/(kg s^2))
        /// Moving boundary only (empty otherwise): the wall particles' velocities (m/s) and the
        /// effective gravity g - a_wall (m/s^2) their pressure extrapolation uses.
        std::vector<double> u, v, gx, gy;
        /// What the wall terms read of each wall particle, one cache line a particle (the
        /// AVX-512 loop's two loads and a transpose for eight of them in place of seven
        /// gathers): made with the densities, and only where that loop runs. u = v = 0 for
        /// walls at rest.
        struct alignas(64) Record {
            double x, y, u, v, inv_rho, mass, p_over_rho2, unused;
        };
        std::vector<Record> records;
        /// The same loop's record of each fluid particle with a wall pair (WallPairs::near_fluid,
        /// in its order), which the wall pressures read: position, density, pressure, and
        /// live = 1 (0 for a lost particle, whose pairs add nothing).
        struct alignas(64) FluidRecord {
            double x, y, rho, p, live, unused[3];
        };
        std::vector<FluidRecord> fluid_records;
    };

private:
    SolverConfig cfg_;
    ActiveTerms terms_;
    Bounds box_;
    NeighbourList fluid_list_;
    PairRowShares row_shares_; ///< the pair loop's shares of the rows, from their times
    NeighbourGrid boundary_grid_;
    std::vector<double> pressure_;
    /// stagePass's displacements so far (combined over its ranges), and whether the last
    /// stagePass() takes them.
    NeighbourList::Displacements stage_displacements_;
    bool stage_moved_ = false;
    std::vector<double> scratch_; ///< shepard()'s densities before they replace rho
    /// Active boundary particles, cell = kernel support (adami or shifting; empty otherwise).
    NeighbourGrid wall_grid_;
    WallArrays walls_;     ///< physics.wall_model = "adami" only (empty otherwise)
    WallPairs wall_pairs_; ///< the same
    bool wall_pairs_stale_ = true;

    /// Fluid particle storage index -> id (see ids()).
    std::vector<std::uint32_t> ids_;
    /// rebuildFluidList's new ids, made in this buffer and swapped into ids_ (the old ids'
    /// buffer then serves the next build).
    std::vector<std::uint32_t> next_ids_;
    /// The fluid list built again for the current positions (`lost` particles lost), the fluid
    /// particles of `s` and the evaluator's per-particle arrays first renumbered into the grid
    /// order of that build (with `reorder`, evaluate's), and, `with_wall_pairs`, the wall pairs
    /// of the fixed walls made again: the pressures made again after a renumbering, the ids'
    /// renumbering and the wall pairs' search on the build's team.
    void rebuildFluidList(const ParticleSet& s, std::size_t lost, const FluidReorder& reorder,
                          bool with_wall_pairs);

    /// The active boundary particles into boundary_grid_ and, `with_wall_grid`, wall_grid_;
    /// `keep_same`: a grid that the build would make the same as it stands is kept.
    void sortBoundary(const ParticleSet& s, bool with_wall_grid, bool keep_same);
    std::vector<std::uint8_t> skip_;      ///< sortBoundary's: fluid and lost particles
    std::vector<std::uint8_t> next_skip_; ///< the same, being made
    bool wall_grid_current_ = false;      ///< wall_grid_ made by the last sortBoundary

    // Moving boundary (setMovingBoundary) only.
    /// The boundary grids at the current positions, the list and the wall pairs rebuilt when a
    /// wall has moved too far, the wall arrays at the current positions; returns whether the
    /// fluid list has been rebuilt in this evaluation.
    bool moveBoundary(const ParticleSet& s, std::size_t lost, bool rebuilt,
                      const FluidReorder& reorder);
    /// The wall order, positions and pairs from the wall positions (x, y) (over all particles).
    void buildMovingWallPairs(const ParticleSet& s, const double* x, const double* y);
    bool moving_ = false;
    std::size_t n_fluid_ = 0;
    std::vector<double> boundary_ax_, boundary_ay_; ///< by i - n_fluid
    std::vector<double> volume_of_;                 ///< wall volume by i - n_fluid (m^2)
    std::vector<std::uint32_t> wall_order_;         ///< q -> particle at the last pair build
    std::vector<double> pair_x0_, pair_y0_;         ///< wall positions then, by q
};

} // namespace sph
