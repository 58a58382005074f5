// Shepard re-initialisation of the fluid density (RateEvaluator::shepard).
#include "sph/rates.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace sph {
namespace {

template <class Kernel>
void shepardFilter(ParticleSet& s, const SolverConfig& cfg, const NeighbourList::Full& nbrs,
                   std::vector<double>& out) {
    const Kernel k(cfg.h());
    const double support2 = k.support() * k.support(), w0 = k.W(0.0);
    const auto n = static_cast<std::ptrdiff_t>(s.n_fluid);
    out.resize(s.n_fluid);
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t ii = 0; ii < n; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        if (s.lost[i]) {
            out[i] = s.rho[i];
            continue;
        }
        // rho_i = sum_j W_ij / sum_j (W_ij / rho_j), self term included (the mass cancels).
        double num = w0, den = w0 / s.rho[i];
        nbrs.forEach(i, [&](std::size_t j) {
            const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
            const double r2 = dx * dx + dy * dy;
            if (r2 >= support2)
                return;
            const double w = k.W(std::sqrt(r2));
            num += w;
            den += w / s.rho[j];
        });
        out[i] = num / den;
    }
    std::copy(out.begin(), out.end(), s.rho.begin());
}

} // namespace

void RateEvaluator::shepard(ParticleSet& s) {
    if (cfg_.physics.kernel == KernelType::CubicSpline)
        shepardFilter<CubicSplineKernel>(s, cfg_, fluid_list_.full(), scratch_);
    else
        shepardFilter<WendlandC2Kernel>(s, cfg_, fluid_list_.full(), scratch_);
}

} // namespace sph
