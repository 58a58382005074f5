#pragma once
// The boundary's share of the rates: the boundary force (eq. 8 as the sum of eq. 7 or eq. 6 over
// the boundary particles within r0) and, with physics.wall_model = "adami", the wall particles'
// volumes, their pressures extrapolated from the fluid, and their terms in each fluid
// particle's pressure and continuity sums.
#include "sph/neighbour_grid.hpp"
#include "sph/params.hpp"
#include "sph/particles.hpp"
#include "sph/rates.hpp"
#include "sph/wall_pairs.hpp"

#include <vector>

namespace sph {

/// The wall particles' positions and volumes (wallVolume, from the boundary particles around
/// each one), in the wall grid's order.
void wallVolumes(const ParticleSet& s, const SolverConfig& cfg, const NeighbourGrid& wall_grid,
                 RateEvaluator::WallArrays& walls);

/// The wall particles' pressures extrapolated from the fluid's `pressure` over their pairs, and
/// from them the densities, masses and P/rho^2 of `walls`. `moving`: the walls move, and each
/// wall particle's extrapolation carries its own g - a_wall (walls.gx, walls.gy) in place of g.
void wallPressures(const ParticleSet& s, const SolverConfig& cfg, const WallPairs& pairs,
                   const std::vector<double>& pressure, RateEvaluator::WallArrays& walls,
                   bool moving = false);

/// Adds the boundary force of the boundary particles within r0 to every fluid particle's
/// acceleration and, when `pairs` is given (the wall pressure on), the wall particles' terms of
/// its pressure and continuity sums; sets out.min_boundary_distance, the closest fluid-boundary
/// pair within r0 (infinity if none). `moving`: the walls move, and the continuity term takes
/// the velocity relative to the wall particle's (walls.u, walls.v).
/// `pressure`: every fluid particle's pressure.
void boundaryAndWallForces(const ParticleSet& s, const SolverConfig& cfg,
                           const NeighbourGrid& boundary_grid, const WallPairs* pairs,
                           const std::vector<double>& pressure,
                           const RateEvaluator::WallArrays& walls, bool moving, Rates& out);

} // namespace sph
