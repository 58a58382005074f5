#pragma once
// Process-wide settings of the libraries sphmovie uses, in one place: how long OpenMP threads
// spin at a barrier (sph/openmp_spinning.hpp, shared with the host probe), whether llvmpipe
// starts rasteriser threads, and transparent huge pages.
// They change how fast a run is on a machine it shares, never a byte of what it writes. The
// measurements behind them: docs/PERFORMANCE.md, "Measured facts behind the defaults".
#include "sph/render_settings.hpp"

namespace sph::app {

/// Once, before the thread that draws `plan`'s pictures starts. `beside_solver`: the solver
/// steps on the other cores meanwhile (`run`, not `render`).
/// - With the solver beside it, llvmpipe rasterises on the drawing thread (LP_NUM_THREADS=0,
///   unless the user set it; Mesa reads it when the first GL context is made): its own
///   rasteriser threads, one per core, only take the cores from the solver's threads while the
///   drawing thread waits for them.
/// - When a movie is written, no transparent huge pages for the process: x264 asks for them
///   (madvise) for its frame buffers, and the kernel then zeroes a 2 MB page at each first
///   touch, which a short movie never earns back. Nothing else asks for them; where the kernel
///   gives them to every large mapping ("always"), the solver's arrays lose them too. A kernel
///   without the call only runs slower.
void tuneForOutputs(const OutputPlan& plan, bool beside_solver);

} // namespace sph::app
