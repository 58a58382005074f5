# shellcheck shell=bash
# The OpenMP wait policy every sphmovie process runs with, declared once. sphmovie and
# bench/host_probe set it for themselves (common/include/sph/openmp_spinning.hpp, which CMake
# gives this value); ./run.sh, ./test.sh and the bench scripts source this file and call
# sph_bound_openmp_spinning so that the processes they start (the tests' binaries, DualSPHysics)
# run under the same rule, and sphmovie need not re-execute itself to get it. The measurements
# behind the value: docs/PERFORMANCE.md, "Threads at barriers".
SPH_GOMP_SPINCOUNT=5000

# Exports GOMP_SPINCOUNT=$SPH_GOMP_SPINCOUNT unless the user chose a wait policy
# (GOMP_SPINCOUNT or OMP_WAIT_POLICY set): the same rule as sph::boundOpenMpSpinning.
sph_bound_openmp_spinning() {
    if [ -z "${GOMP_SPINCOUNT:-}" ] && [ -z "${OMP_WAIT_POLICY:-}" ]; then
        export GOMP_SPINCOUNT=$SPH_GOMP_SPINCOUNT
    fi
}
