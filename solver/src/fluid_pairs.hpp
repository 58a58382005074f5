#pragma once
// The fluid-fluid pair sums of the rates (the fluid_forces phase): continuity, momentum with
// artificial viscosity, density diffusion, energy and XSPH over each fluid particle's neighbour
// list, with the pair terms of physics.hpp.
#include "sph/neighbour_list.hpp"
#include "sph/params.hpp"
#include "sph/particles.hpp"

#include <cstddef>
#include <vector>

namespace sph {

/// Neighbours per block of the wall terms' pair loop, and the neighbours per vector of the
/// fluid loop in AVX2 intrinsics (which reads on into the list's padding to a whole vector).
inline constexpr std::size_t kPairBlock = 64, kPairVector = 4;
static_assert(kPairBlock % kPairVector == 0 && kPairVector <= NeighbourList::kListPadding);

/// Writes every fluid particle's rates into `out` (sized for them): the fluid pairs' sums plus
/// gravity, the terms of `terms` only; zero for a lost particle. Each pair is evaluated once
/// (over the forward lists of NeighbourList) and its terms added to both particles, in an order
/// fixed by the positions: the same bits for any thread count. `p_over_rho2` and `inv_rho` are
/// P/rho^2 and 1/rho of every fluid particle. With the default terms (energy and XSPH off) on a CPU
/// with AVX2 the loop written in AVX2 intrinsics runs: the same pair terms, summed in another order
/// than the portable loop's (other bits in the last places).
void fluidPairRates(const ParticleSet& s, const SolverConfig& cfg, const ActiveTerms& terms,
                    const NeighbourList& nbrs, const std::vector<double>& p_over_rho2,
                    const std::vector<double>& inv_rho, Rates& out);

} // namespace sph
