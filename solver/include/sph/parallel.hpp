#pragma once
// When a loop over the particles is worth a team of threads, and the vector instructions its
// body may be compiled for.
#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <omp.h>
#include <utility>

#include "sph/phase_timer.hpp"

namespace sph {

/// Element-wise loops (each particle's update reads only its own values: the integrator's
/// stages, the pressures, the step size's maxima, the guards' scan, the Verlet list's check)
/// run on one thread below this many particles, with `#pragma omp parallel for if (n >=
/// kParallelMinParticles)` or forRanges. Such a loop costs a few ns a particle, so below it a
/// loop takes about as long as starting and joining a team of threads, and every team is a
/// barrier that a thread preempted by another process holds up. The fluid pair loop gives each
/// thread the same contiguous range as these loops, so a thread finds its particles' rates in
/// its own core's cache (docs/PERFORMANCE.md, "Work sharing", has the measurements behind
/// both). The pair loops (100 ns and more a particle) always share their work. Which loops run
/// on one thread changes no result: the loops are element-wise and their reductions are maxima,
/// minima and counts.
inline constexpr std::ptrdiff_t kParallelMinParticles = 1024;

/// The largest team of threads a run may have: the limit of -j/--threads and --jobs, and the
/// longest team row a checkpoint may carry (a longer one is a damaged file).
inline constexpr int kMaxTeamSize = 1024;

/// The `min_particles` argument for a loop over items of several particles each (blocks, groups
/// of four) that `particles` particles make: shared among threads when the particles are.
inline std::ptrdiff_t minItemsFor(std::size_t particles) {
    return static_cast<std::ptrdiff_t>(particles) >= kParallelMinParticles
               ? 0
               : std::numeric_limits<std::ptrdiff_t>::max();
}

/// Atomic maximum and minimum: `to` becomes v when v is larger (smaller). Relaxed: the values
/// are read after the region that raises them has ended.
template <class T> void atomicMax(std::atomic<T>& to, T v) {
    T seen = to.load(std::memory_order_relaxed);
    while (v > seen && !to.compare_exchange_weak(seen, v, std::memory_order_relaxed)) {
    }
}
template <class T> void atomicMin(std::atomic<T>& to, T v) {
    T seen = to.load(std::memory_order_relaxed);
    while (v < seen && !to.compare_exchange_weak(seen, v, std::memory_order_relaxed)) {
    }
}

namespace detail {

inline std::int64_t nowNs() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

/// Runs body(t, nt) on each thread t of a team of nt, one team when `parallel` and more than one
/// thread is to be had, else body(0, 1) on the calling thread. Each thread reads the clock once
/// when its body returns; the team's wait, the sum over its threads of the time from a thread's
/// finish to the last thread's finish (when the region ends), is added to team_wait_seconds
/// (phase_timer.hpp).
template <class B> void team(bool parallel, B&& body) {
    if (!parallel || omp_in_parallel() || omp_get_max_threads() < 2) {
        body(std::size_t{0}, std::size_t{1});
        return;
    }
    std::atomic<std::int64_t> last{0}, sum{0};
    std::int64_t threads = 1;
#pragma omp parallel
    {
        const auto nt = static_cast<std::size_t>(omp_get_num_threads());
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
        body(t, nt);
        const std::int64_t done = nowNs();
        sum.fetch_add(done, std::memory_order_relaxed);
        atomicMax(last, done);
        if (t == 0)
            threads = static_cast<std::int64_t>(nt);
    }
    if (threads > 1)
        team_wait_seconds += 1e-9 * static_cast<double>(threads * last.load() - sum.load());
}

/// team() for a body of several passes, each reading what the others wrote in the one before:
/// body(t, nt, sync) calls sync() between passes, a barrier of the team (nothing in a team of
/// one). The threads' time in the barriers is added to team_wait_seconds with the team's wait
/// at its end.
template <class B> void syncedTeam(bool parallel, B&& body) {
    std::atomic<std::int64_t> barrier_ns{0};
    team(parallel, [&](std::size_t t, std::size_t nt) {
        const auto sync = [&barrier_ns, nt] {
            if (nt < 2)
                return;
            const std::int64_t arrived = nowNs();
#pragma omp barrier
            barrier_ns.fetch_add(nowNs() - arrived, std::memory_order_relaxed);
        };
        body(t, nt, sync);
    });
    team_wait_seconds += 1e-9 * static_cast<double>(barrier_ns.load());
}

} // namespace detail

/// Runs f(begin, end) over [0, n), one contiguous range per thread (all of it on the calling
/// thread below `min_particles`: kParallelMinParticles for element-wise loop bodies, 0 for the
/// pair loops, which always share their work).
template <class F>
void forRanges(std::size_t n, F&& f, std::ptrdiff_t min_particles = kParallelMinParticles) {
    detail::team(static_cast<std::ptrdiff_t>(n) >= min_particles,
                 [&](std::size_t t, std::size_t nt) { f(n * t / nt, n * (t + 1) / nt); });
}

/// reduceOverRanges with the threads' ranges given by `share`: thread t of nt takes
/// [share(t, nt), share(t + 1, nt)), with share(0, nt) the first item and share(nt, nt) the
/// end, for work that is not spread evenly over the items (one team when `parallel`).
template <class T, class S, class F, class C>
T reduceOverShares(bool parallel, S&& share, T identity, F&& f, C&& combine) {
    T result = identity;
    detail::team(parallel, [&](std::size_t t, std::size_t nt) {
        const T mine = f(share(t, nt), share(t + 1, nt));
#pragma omp critical(sph_reduce_over_ranges)
        result = combine(result, mine);
    });
    return result;
}

/// forRanges for an f that returns a T: the values of the threads' ranges combined by
/// `combine(a, b)` (`identity` for none). For a combination such as a minimum or a maximum,
/// whose result does not depend on how the values are grouped, the result is the same whatever
/// the threads' shares.
template <class T, class F, class C>
T reduceOverRanges(std::size_t n, T identity, F&& f, C&& combine,
                   std::ptrdiff_t min_particles = kParallelMinParticles) {
    return reduceOverShares(
        static_cast<std::ptrdiff_t>(n) >= min_particles,
        [n](std::size_t t, std::size_t nt) { return n * t / nt; }, identity, std::forward<F>(f),
        std::forward<C>(combine));
}

/// All ones for a particle in the flow (`lost` 0), zero for a lost one: a mask as wide as the
/// doubles it selects, so that a loop over doubles that tests the lost flags this way vectorises
/// without packing and unpacking the comparisons' masks.
inline std::uint64_t inFlowMask(std::uint8_t lost) {
    return 0 - static_cast<std::uint64_t>(lost == 0);
}

/// Raises `best`, a running maximum of squared lengths held as bits, by a a + b b: a NaN and a
/// lost particle's (`in_flow` inFlowMask) as 0. The values are >= 0 and not NaN (nor -0.0, as
/// sums of squares), whose order is that of their bits as integers: the maximum is taken of
/// those, an integer maximum, which the compiler vectorises (a maximum of doubles it keeps in
/// order), without a branch. The result is the same whatever the grouping; `best` starts at 0
/// (the bits of +0.0) and std::bit_cast<double>(best) is the maximum.
inline void raiseSquaredLengthBits(double a, double b, std::uint64_t in_flow, std::int64_t& best) {
    const double sq = a * a + b * b;
    const std::uint64_t bits = sq >= 0.0 ? std::bit_cast<std::uint64_t>(sq) : 0; // NaN: 0
    best = std::max(best, static_cast<std::int64_t>(bits & in_flow));
}

/// forRanges for an f that returns a double: the smallest value any thread's range returned
/// (infinity for none), a minimum, so the same whatever the threads' shares.
template <class F>
double minOverRanges(std::size_t n, F&& f, std::ptrdiff_t min_particles = kParallelMinParticles) {
    return reduceOverRanges(
        n, std::numeric_limits<double>::infinity(), std::forward<F>(f),
        [](double a, double b) { return std::min(a, b); }, min_particles);
}

} // namespace sph

// Loop bodies compiled three times on x86-64 with GCC: for any x86-64, for AVX2 and for x86-64-v4
// (AVX-512 F/BW/CD/DQ/VL), chosen at run time by the CPU through an ifunc. Floating-point
// contraction is off for the whole library (solver/CMakeLists.txt), so a wider ISA only changes
// the encoding (three-operand VEX or EVEX instructions, wider vectors, masked tails, no FMA): all
// three give the same bits, on every CPU. The clones are the integrator's stages, the guards'
// scan and the step's maxima, the boundary force and the wall terms' blocks, and the portable
// pair loop (the AVX2 and AVX-512 pair loops and the list's search are written with intrinsics).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(SPH_NO_ISA_CLONES)
#define SPH_ISA_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define SPH_ISA_CLONES
#endif
