#!/usr/bin/env bash
# The sanitizer and fuzzing stages of .ci/run (issue 9), on their own:
#   1. builds the unit and CLI tests, the sphmovie binary they run and the five fuzz targets with
#      clang, AddressSanitizer and UndefinedBehaviorSanitizer (UB is fatal, float-to-int casts
#      that overflow included) in $ASAN_BUILD_DIR (build-asan);
#   2. runs `ctest -L unit` there (gtest suites, CLI scripts, the Python suite against the
#      sanitized binary, the fuzz targets' regression inputs) with the suppressions of
#      tests/sanitizer/ (Mesa's own leak in OSMesaMakeCurrent);
#   3. runs each fuzz target for $FUZZ_RUNS inputs from seed $FUZZ_SEED (at most $FUZZ_SECONDS s)
#      from a copy of its seed corpus, two at a
#      time on this 2-core machine; a finding is kept under $ASAN_BUILD_DIR/fuzz-findings/.
# Any failure fails the script. Usage: scripts/ci_sanitize.sh [deps|build|test|fuzz]... (default:
# build test fuzz; the toolchain check, `deps`, comes first every time, and alone with `deps`).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${ASAN_BUILD_DIR:-build-asan}
FUZZ_SECONDS=${FUZZ_SECONDS:-60}
FUZZ_RUNS=${FUZZ_RUNS:-60000}
FUZZ_SEED=${FUZZ_SEED:-1}
JOBS=${JOBS:-$(nproc)}
FUZZ_TARGETS=(case_loader snapshot png run_index checkpoint)
STAGES=("$@")
[ ${#STAGES[@]} -gt 0 ] || STAGES=(build test fuzz)

die() { echo "ci_sanitize: $*" >&2; exit 1; }
want() { local s; for s in "${STAGES[@]}"; do [ "$s" = "$1" ] && return 0; done; return 1; }
timed() { # timed NAME COMMAND...: runs it and prints how long it took
    local name=$1 t0=$SECONDS rc=0
    shift
    echo "=== $name"
    "$@" || rc=$?
    echo "=== $name: $((SECONDS - t0)) s$([ $rc = 0 ] || echo ", FAILED (exit $rc)")"
    return $rc
}

# The toolchain: clang with its sanitizer runtimes and libFuzzer (libclang-rt-dev) and OpenMP
# (libomp-dev: the solver's loops). Installed like scripts/setup.sh installs its packages (only
# what is missing, through sudo when not root), then checked by building a small program with
# every flag the build uses.
TOOLCHAIN=(clang libclang-rt-dev libomp-dev)
missing=()
for p in "${TOOLCHAIN[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2> /dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ] && command -v apt-get > /dev/null; then
    echo "ci_sanitize: installing missing Debian packages: ${missing[*]}"
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then
        command -v sudo > /dev/null || die "need root or sudo to install ${missing[*]}"
        SUDO="sudo"
    fi
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        "${missing[@]}"
fi
command -v clang++ > /dev/null && command -v clang > /dev/null ||
    die "clang++ is not installed: the sanitizer and fuzz builds need clang with libFuzzer" \
        "(Debian: apt-get install ${TOOLCHAIN[*]})"
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
cat > "$probe/probe.cpp" << 'CPP'
#include <cstddef>
#include <cstdint>
#include <omp.h>
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) {
    return omp_get_max_threads() > 0 ? 0 : 1;
}
CPP
clang++ -fopenmp -fsanitize=fuzzer,address,undefined,float-cast-overflow "$probe/probe.cpp" \
    -o "$probe/probe" 2> "$probe/err" ||
    die "clang++ cannot build an OpenMP libFuzzer target with ASan and UBSan:" \
        "$(head -3 "$probe/err") (Debian: apt-get install ${TOOLCHAIN[*]})"
want deps && [ ${#STAGES[@]} = 1 ] && { echo "ci_sanitize: toolchain ok ($(clang++ --version | head -1))"; exit 0; }

# Sanitizer settings for everything below (the CLI scripts and the Python suite pass them on to
# the binary they run). Throwing operator new under ASan reports and exits instead of throwing
# std::bad_alloc, so allocator_may_return_null only concerns malloc.
SUPP=$ROOT/tests/sanitizer
export ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=0:allocator_may_return_null=1:print_summary=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$SUPP/ubsan.supp"
export LSAN_OPTIONS="suppressions=$SUPP/lsan.supp:print_suppressions=0"

if want build; then
    # Ninja builds the targets below in one parallel graph (make goes target by target).
    generator=()
    if command -v ninja > /dev/null && { [ ! -f "$BUILD/CMakeCache.txt" ] ||
        grep -qx 'CMAKE_GENERATOR:INTERNAL=Ninja' "$BUILD/CMakeCache.txt"; }; then
        generator=(-G Ninja)
    fi
    configure() {
        cmake -S . -B "$BUILD" "${generator[@]}" -DCMAKE_C_COMPILER=clang \
            -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
            -DCMAKE_CXX_FLAGS="-fno-sanitize-recover=undefined" \
            -DSPH_SANITIZE=address,undefined,float-cast-overflow,fuzzer-no-link \
            -DSPH_BUILD_FUZZ=ON -DSPH_BUILD_BENCH=OFF > "$probe/configure.log" ||
            { cat "$probe/configure.log"; return 1; }
    }
    timed "sanitizer build: configure ($BUILD)" configure
    # Only what `ctest -L unit` runs (the gtest suite, the binary the CLI and Python tests call,
    # the replay drivers) and the fuzz targets: the render and validation suites are not run here.
    targets=(unit_tests sphmovie)
    for t in "${FUZZ_TARGETS[@]}"; do targets+=("fuzz_${t}" "fuzz_${t}_replay"); done
    timed "sanitizer build: ${targets[*]}" cmake --build "$BUILD" -j "$JOBS" --target "${targets[@]}"
fi

if want test; then
    timed "sanitizer tests: ctest -L unit ($BUILD)" \
        ctest --test-dir "$BUILD" -L unit --output-on-failure -j "$JOBS"
fi

if want fuzz; then
    work=$(mktemp -d "${TMPDIR:-/tmp}/sph-fuzz.XXXXXX")
    trap 'rm -rf "$probe" "$work"' EXIT
    findings=$ROOT/$BUILD/fuzz-findings
    rm -rf "$findings"
    fuzz_one() { # the target's corpus copied to a temp dir, so the run never writes the repo
        local t=$1 dict=()
        mkdir -p "$work/$t" "$findings/$t"
        cp "$ROOT/tests/fuzz/corpus/$t/"* "$work/$t/"
        if [ -d "$ROOT/tests/fuzz/regressions/$t" ]; then # what once found a bug seeds too
            cp "$ROOT/tests/fuzz/regressions/$t/"* "$work/$t/"
        fi
        [ -f "$ROOT/tests/fuzz/$t.dict" ] && dict=(-dict="$ROOT/tests/fuzz/$t.dict")
        # A fixed seed and a fixed number of runs (one thread in the target): the same inputs
        # in the same order on every machine, so a CI run finds exactly what this one found;
        # -max_total_time only caps a slow machine, which then runs a prefix of the same inputs.
        # FUZZ_RUNS=0 FUZZ_SEED=0 explore freely for FUZZ_SECONDS instead.
        local budget=(-seed="$FUZZ_SEED" -max_total_time="$FUZZ_SECONDS")
        [ "$FUZZ_RUNS" != 0 ] && budget+=(-runs="$FUZZ_RUNS")
        OMP_NUM_THREADS=1 "$BUILD/tests/fuzz/fuzz_$t" "$work/$t" "${dict[@]}" "${budget[@]}" \
            -timeout=30 -rss_limit_mb=3072 -print_final_stats=1 \
            -artifact_prefix="$findings/$t/" > "$work/$t.log" 2>&1
    }
    pids=() names=() failed=()
    t0=$SECONDS
    echo "=== fuzzing: ${FUZZ_TARGETS[*]}, $FUZZ_SECONDS s each, $JOBS at a time"
    for t in "${FUZZ_TARGETS[@]}"; do
        fuzz_one "$t" &
        pids+=($!) names+=("$t")
        if [ ${#pids[@]} -ge "$JOBS" ]; then
            wait "${pids[0]}" || failed+=("${names[0]}")
            pids=("${pids[@]:1}") names=("${names[@]:1}")
        fi
    done
    for i in "${!pids[@]}"; do wait "${pids[$i]}" || failed+=("${names[$i]}"); done
    for t in "${FUZZ_TARGETS[@]}"; do
        stats=$(grep -E '^stat::(number_of_executed_units|new_units_added|peak_rss_mb)' "$work/$t.log" |
                sed 's/^stat:://; s/: */=/' | tr '\n' ' ' || true)
        cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+/[0-9]+[a-zA-Z]*' "$work/$t.log" | tail -1 || true)
        echo "fuzz_$t: $stats$cov"
    done
    echo "=== fuzzing: $((SECONDS - t0)) s"
    if [ ${#failed[@]} -gt 0 ]; then
        for t in "${failed[@]}"; do
            echo "--- fuzz_$t found a problem (log tail):" >&2
            tail -60 "$work/$t.log" >&2
            echo "--- the input: $(ls "$findings/$t/"* 2> /dev/null | tr '\n' ' ')" >&2
        done
        die "fuzzing failed for: ${failed[*]}; fix it and keep the input as" \
            "tests/fuzz/regressions/<target>/ (tests/fuzz/README.md)"
    fi
fi
