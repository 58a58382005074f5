#pragma once
// The OpenMP wait policy every sphmovie process runs with (app/main.cpp) and the host probe
// measures under (bench/host_probe.cpp), in one place.
#include <cstdlib>
#include <unistd.h>

// The value, declared once in scripts/openmp_env.sh (common/CMakeLists.txt passes it on).
#ifndef SPH_GOMP_SPINCOUNT
#error "SPH_GOMP_SPINCOUNT is not defined: link the target to sph_common"
#endif

namespace sph {

/// First thing in main. libgomp's waiting threads spin at a barrier for up to 300 000
/// iterations before they sleep, which keeps a core busy while the thread they wait for is
/// preempted: with another busy process on the machine every barrier of a step then costs a time
/// slice. So unless the user chose (GOMP_SPINCOUNT or OMP_WAIT_POLICY set), the process sets
/// GOMP_SPINCOUNT=SPH_GOMP_SPINCOUNT and executes itself again, once: libgomp reads the
/// variable when it is loaded, before main. Returns when nothing is to be done or the exec failed
/// (the process then runs as it is). The measurements behind the value: docs/PERFORMANCE.md,
/// "Threads at barriers".
inline void boundOpenMpSpinning(char** argv) {
    if (std::getenv("GOMP_SPINCOUNT") || std::getenv("OMP_WAIT_POLICY"))
        return;
    if (setenv("GOMP_SPINCOUNT", SPH_GOMP_SPINCOUNT, 0) != 0)
        return;
    execv("/proc/self/exe", argv);
}

} // namespace sph
