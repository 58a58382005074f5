#pragma once
// The fluid-fluid pair sums of the rates (the fluid_forces phase): continuity, momentum with
// artificial viscosity, density diffusion, energy and XSPH over each fluid particle's neighbour
// list, with the pair terms of physics.hpp.
#include "sph/neighbour_list.hpp"
#include "sph/params.hpp"
#include "sph/particles.hpp"

#include <cstddef>
#include <optional>
#include <vector>

namespace sph {

/// Neighbours per block of the wall terms' pair loop, and the neighbours per vector of the
/// fluid loop in AVX2 intrinsics (which reads on into the list's padding to a whole vector).
inline constexpr std::size_t kPairBlock = 64, kPairVector = 4;
static_assert(kPairBlock % kPairVector == 0 && kPairVector <= NeighbourList::kListPadding);

/// Writes every fluid particle's rates into `out` (sized for them): the fluid pairs' sums plus
/// gravity, the terms of `terms` only; zero for a lost particle. Each pair is evaluated once
/// (over the forward lists of NeighbourList) and its terms added to both particles, in an order
/// fixed by the positions: the same bits for any thread count. `pressure` is every fluid
/// particle's pressure (P/rho^2 and 1/rho are made from it and rho where the loop reads them, as
/// pressureOverDensity2 and 1 / rho). With the default terms (energy and XSPH off) on a CPU
/// with AVX2 a loop written in intrinsics runs (pairLoop()): the same pair terms summed in the
/// same order as the portable loop's, the same bits. `shares`: how the team shares the rows,
/// carried from one evaluation to the next (PairRowShares); none: shares by the list's counts.
void fluidPairRates(const ParticleSet& s, const SolverConfig& cfg, const ActiveTerms& terms,
                    const NeighbourList& nbrs, const std::vector<double>& pressure, Rates& out,
                    PairRowShares* shares = nullptr);

/// The loops that can run the default terms (energy and XSPH off): the portable one, the one in
/// AVX2 intrinsics (four pairs to a vector) and the one in AVX-512 (eight), all three the same
/// bits.
enum class PairLoop { Portable, Avx2, Avx512 };
/// The loop the default terms run: the widest the build and the CPU have, unless
/// choosePairLoop has chosen another.
PairLoop pairLoop();
/// For tests and benchmarks: the default terms run `loop` from now on (std::nullopt: the
/// widest again). False, and nothing changed, when the build or the CPU cannot run it. Not to
/// be called while rates are evaluated.
bool choosePairLoop(std::optional<PairLoop> loop);
/// For tests and benchmarks: the AVX2 and AVX-512 loops keep their records in a ring of each
/// thread's from `min_particles` particles in the list's grid on (std::nullopt: the default,
/// 65 536), below that in one array. Not to be called while rates are evaluated.
void chooseRecordRings(std::optional<std::size_t> min_particles);

} // namespace sph
