// host_probe: the state of the machine a benchmark runs on, in well under a second, as one line
// (or --json). Cloud hosts switch between states in which the same binary runs the same job at
// different speeds; a timing quoted with this line beside it says which state it was taken in.
// Measured, each as the best of several short trials (other processes only ever slow a trial):
//   - compute: 12 independent multiply-add chains per thread (AVX-512 where the CPU has it,
//     else AVX2, else the compiler's baseline), on 1 thread and on 2 threads at once, in Gflop/s
//     (2 flops per lane and chain step); their ratio is 2 when the two threads have a core each;
//   - triad c = a + 1.5 b, in GB/s counting 24 bytes an element (a and b read, c written), on
//     arrays of an L2-sized, an L3-sized and a DRAM-sized total per thread, 1 and 2 threads;
//   - a 2-thread OpenMP region's start and join from the master, back to back and after the
//     master has worked alone for long enough that the worker has gone to sleep.
// Usage: host_probe [--json] [--budget SECONDS] [--isa avx512|avx2|baseline]
#include "sph/openmp_spinning.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <omp.h>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define HOST_PROBE_X86 1
#else
#define HOST_PROBE_X86 0
#endif

namespace {

// The calling thread's CPU time (s): what it ran of the wall time.
double threadCpu() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// ---- Kernels -----------------------------------------------------------------------------------

constexpr int kChains = 12;

enum class Isa { Baseline, Avx2, Avx512 };

const char* isaName(Isa isa) {
    switch (isa) {
    case Isa::Avx512:
        return "avx512";
    case Isa::Avx2:
        return "avx2";
    case Isa::Baseline:
        break;
    }
    return "baseline";
}

int lanes(Isa isa) {
    return isa == Isa::Avx512 ? 8 : isa == Isa::Avx2 ? 4 : 1;
}

__attribute__((noinline)) double computeBaseline(long steps, double seed) {
    double acc[kChains];
    for (int k = 0; k < kChains; ++k)
        acc[k] = seed + k;
    for (long i = 0; i < steps; ++i)
        for (double& x : acc)
            x = x * 1.0000001 + 1e-9;
    double sum = 0;
    for (double x : acc)
        sum += x;
    return sum;
}

__attribute__((noinline)) void triadBaseline(double* c, const double* a, const double* b,
                                             std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
        c[i] = a[i] + 1.5 * b[i];
}

#if HOST_PROBE_X86
__attribute__((noinline, target("avx2"))) double computeAvx2(long steps, double seed) {
    __m256d acc[kChains];
    for (int k = 0; k < kChains; ++k)
        acc[k] = _mm256_set1_pd(seed + k);
    const __m256d m = _mm256_set1_pd(1.0000001), a = _mm256_set1_pd(1e-9);
    for (long i = 0; i < steps; ++i)
        for (__m256d& x : acc)
            x = _mm256_add_pd(_mm256_mul_pd(x, m), a);
    alignas(32) double lane[4];
    double sum = 0;
    for (const __m256d& x : acc) {
        _mm256_store_pd(lane, x);
        sum += lane[0] + lane[1] + lane[2] + lane[3];
    }
    return sum;
}

__attribute__((noinline, target("avx512f"))) double computeAvx512(long steps, double seed) {
    __m512d acc[kChains];
    for (int k = 0; k < kChains; ++k)
        acc[k] = _mm512_set1_pd(seed + k);
    const __m512d m = _mm512_set1_pd(1.0000001), a = _mm512_set1_pd(1e-9);
    for (long i = 0; i < steps; ++i)
        for (__m512d& x : acc)
            x = _mm512_add_pd(_mm512_mul_pd(x, m), a);
    alignas(64) double lane[8];
    double sum = 0;
    for (const __m512d& x : acc) {
        _mm512_store_pd(lane, x);
        for (double v : lane)
            sum += v;
    }
    return sum;
}

// n a multiple of 8, the arrays 64-byte aligned.
__attribute__((noinline, target("avx2"))) void triadAvx2(double* c, const double* a,
                                                         const double* b, std::size_t n) {
    const __m256d k = _mm256_set1_pd(1.5);
    for (std::size_t i = 0; i < n; i += 4)
        _mm256_store_pd(
            c + i, _mm256_add_pd(_mm256_load_pd(a + i), _mm256_mul_pd(k, _mm256_load_pd(b + i))));
}

__attribute__((noinline, target("avx512f"))) void triadAvx512(double* c, const double* a,
                                                              const double* b, std::size_t n) {
    const __m512d k = _mm512_set1_pd(1.5);
    for (std::size_t i = 0; i < n; i += 8)
        _mm512_store_pd(
            c + i, _mm512_add_pd(_mm512_load_pd(a + i), _mm512_mul_pd(k, _mm512_load_pd(b + i))));
}
#endif

bool cpuHas(Isa isa) {
#if HOST_PROBE_X86
    switch (isa) {
    case Isa::Avx512:
        return __builtin_cpu_supports("avx512f");
    case Isa::Avx2:
        return __builtin_cpu_supports("avx2");
    case Isa::Baseline:
        break;
    }
#endif
    return isa == Isa::Baseline;
}

double compute(Isa isa, long steps, double seed) {
#if HOST_PROBE_X86
    if (isa == Isa::Avx512)
        return computeAvx512(steps, seed);
    if (isa == Isa::Avx2)
        return computeAvx2(steps, seed);
#endif
    return computeBaseline(steps, seed);
}

void triad(Isa isa, double* c, const double* a, const double* b, std::size_t n) {
#if HOST_PROBE_X86
    if (isa == Isa::Avx512)
        return triadAvx512(c, a, b, n);
    if (isa == Isa::Avx2)
        return triadAvx2(c, a, b, n);
#endif
    triadBaseline(c, a, b, n);
}

// ---- The machine -------------------------------------------------------------------------------

struct Caches {
    long l2 = 0, l3 = 0; // bytes
    std::string source;
};

// "1024K" -> 1048576.
long parseCacheSize(const std::string& text) {
    char* end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (end == text.c_str() || v <= 0)
        return 0;
    if (*end == 'K')
        return v << 10;
    if (*end == 'M')
        return v << 20;
    return v;
}

// cpu0's caches from sysfs, else glibc's sysconf. sysfs first: on some virtual machines glibc's
// answer (from cpuid) is not the guest's (an AMD EPYC guest with a 32 MB L3 in sysfs gets 384 MB).
Caches findCaches() {
    Caches c;
    for (int i = 0; i < 8; ++i) {
        const std::string dir = "/sys/devices/system/cpu/cpu0/cache/index" + std::to_string(i);
        std::ifstream level(dir + "/level"), type(dir + "/type"), size(dir + "/size");
        int lv = 0;
        std::string ty, sz;
        if (!(level >> lv) || !(type >> ty) || !(size >> sz) || ty == "Instruction")
            continue;
        if (lv == 2)
            c.l2 = parseCacheSize(sz);
        else if (lv == 3)
            c.l3 = parseCacheSize(sz);
    }
    if (c.l2 > 0 && c.l3 > 0) {
        c.source = "sysfs";
        return c;
    }
    c.source = "sysconf";
#ifdef _SC_LEVEL2_CACHE_SIZE
    if (c.l2 <= 0)
        c.l2 = sysconf(_SC_LEVEL2_CACHE_SIZE);
    if (c.l3 <= 0)
        c.l3 = sysconf(_SC_LEVEL3_CACHE_SIZE);
#endif
    if (c.l2 <= 0 || c.l3 <= 0) {
        c.source = "assumed (the CPU reports no L2/L3 size)";
        if (c.l2 <= 0)
            c.l2 = 1L << 20;
        if (c.l3 <= 0)
            c.l3 = 32L << 20;
    }
    return c;
}

double loadAverage() {
    std::ifstream f("/proc/loadavg");
    double l = -1;
    f >> l;
    return l;
}

// ---- Measurements ------------------------------------------------------------------------------

// A trial's length: short, so that the best of a slice's trials is one that no other process
// interrupted (a time slice is a few ms) even on a loaded machine.
constexpr double kTrial = 5e-4;

// Runs `trial(place)` (which returns its own seconds) for place = 0, 1, ..., places - 1, 0, 1,
// ... for at least `min_rounds` rounds and until `slice` seconds have gone; the sum over the
// places of each one's best trial. Other processes only ever lengthen a trial, and a trial of
// each place keeps its share: a place that stays in a cache counts once, as in a whole pass.
// What the other processes took shows instead in the thread's CPU time against the wall time.
// The 1-thread measurements' thread CPU and wall seconds, added up by best().
double g_cpu_s = 0, g_wall_s = 0;

template <class Trial> double best(double slice, int min_rounds, std::size_t places, Trial trial) {
    std::vector<double> b(places, 1e30);
    const double cpu0 = threadCpu();
    const double start = now();
    const std::size_t min_trials = static_cast<std::size_t>(min_rounds) * places;
    for (std::size_t i = 0; i < min_trials || now() - start < slice; ++i)
        b[i % places] = std::min(b[i % places], trial(i % places));
    g_wall_s += now() - start;
    g_cpu_s += threadCpu() - cpu0;
    double sum = 0;
    for (double t : b)
        sum += t;
    return sum;
}

// The same on 2 threads at once: a trial runs from a barrier to the barrier after both threads'
// `work(thread, place)`, timed by the master, which alone decides when to stop.
template <class Work>
double bestTwoThreads(double slice, int min_rounds, std::size_t places, Work work) {
    std::vector<double> b(places, 1e30);
    bool stop = false;
    const double start = now();
    const std::size_t min_trials = static_cast<std::size_t>(min_rounds) * places;
#pragma omp parallel num_threads(2)
    for (std::size_t i = 0;; ++i) {
#pragma omp barrier
        const double t0 = now();
        work(omp_get_thread_num(), i % places);
#pragma omp barrier
#pragma omp master
        {
            b[i % places] = std::min(b[i % places], now() - t0);
            stop = i + 1 >= min_trials && now() - start >= slice;
        }
#pragma omp barrier
        if (stop)
            break;
    }
    double sum = 0;
    for (double t : b)
        sum += t;
    return sum;
}

// The kernels' results, one a thread, so that no call is left out as unused.
volatile double g_sink[2] = {0, 0};

struct ComputeResult {
    double gflops1 = 0, gflops2 = 0;
};

ComputeResult measureCompute(Isa isa, double slice) {
    // Steps for a trial of `kTrial`, from a first short run (which also brings the core out of
    // any low-power state).
    long steps = 1L << 12;
    const auto one = [&] {
        const double t0 = now();
        g_sink[0] = g_sink[0] + compute(isa, steps, 1.0);
        return now() - t0;
    };
    double t = one();
    for (; t < 2e-4 && steps < (1L << 30); t = one())
        steps *= 4;
    steps = std::max(steps, static_cast<long>(static_cast<double>(steps) * kTrial / t));
    const double flops = 2.0 * kChains * lanes(isa) * static_cast<double>(steps);
    ComputeResult r;
    const double t1 = best(slice, 2, 1, [&](std::size_t) { return one(); });
    r.gflops1 = flops / t1 / 1e9;
    const double t2 = bestTwoThreads(slice, 2, 1, [&](int thread, std::size_t) {
        g_sink[thread] = g_sink[thread] + compute(isa, steps, thread + 1.0);
    });
    r.gflops2 = 2 * flops / t2 / 1e9;
    return r;
}

struct Arrays {
    double *a = nullptr, *b = nullptr, *c = nullptr;
};

// Each thread's three arrays, first touched by the thread that streams them.
struct TriadBuffers {
    std::vector<Arrays> set;
    std::vector<void*> blocks;
    ~TriadBuffers() {
        for (void* p : blocks)
            std::free(p);
    }
};

struct TriadResult {
    double gbs1 = 0, gbs2 = 0;
};

// A trial streams `chunk` elements of each array (a multiple of 8) `passes` times, at one of the
// chunk-sized places of a thread's first `total` elements, in turn: 1 thread goes through
// `sets1` threads' sets, 2 threads each through its own. With `chunk` = `total`, L2- and
// L3-sized arrays stay in their cache from trial to trial; with `chunk` below `total` (the
// DRAM-sized arrays), a place comes round again only after more than the L3 has been streamed,
// yet a trial is short.
TriadResult measureTriad(Isa isa, TriadBuffers& buf, std::size_t total, std::size_t chunk,
                         int sets1, double slice) {
    const std::size_t places = total / chunk;
    const auto stream = [&](int set, std::size_t place, long passes) {
        const Arrays& x = buf.set[static_cast<std::size_t>(set)];
        const std::size_t o = place * chunk;
        for (long p = 0; p < passes; ++p) {
            triad(isa, x.c + o, x.a + o, x.b + o, chunk);
            asm volatile("" ::: "memory");
        }
    };
    // Passes for a trial of `kTrial`, from a first pass (which also brings the arrays into the
    // caches they fit).
    const double first = now();
    stream(0, 0, 1);
    const double pass_s = now() - first;
    const long passes = chunk < total ? 1 : std::max(1L, static_cast<long>(kTrial / pass_s));
    const double bytes = 24.0 * static_cast<double>(chunk) * static_cast<double>(passes);
    TriadResult r;
    const auto sets = static_cast<std::size_t>(sets1);
    const double t1 = best(slice, 3, places * sets, [&](std::size_t at) {
        const double t0 = now();
        stream(static_cast<int>(at / places), at % places, passes);
        return now() - t0;
    });
    r.gbs1 = bytes * static_cast<double>(places * sets) / t1 / 1e9;
    const double t2 = bestTwoThreads(
        slice, 3, places, [&](int thread, std::size_t at) { stream(thread, at, passes); });
    r.gbs2 = 2 * bytes * static_cast<double>(places) / t2 / 1e9;
    return r;
}

struct OmpResult {
    double hot_us = 0, idle_us = 0;
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// A 2-thread region with nothing in it, timed from the master: back to back, and after the
// master has worked alone for `gap` seconds (longer than libgomp's spin at the GOMP_SPINCOUNT
// sphmovie sets, so the worker sleeps and the region pays for waking it).
OmpResult measureOmp(double slice) {
    OmpResult r;
    std::vector<double> hot, idle;
    double start = now();
    while (hot.size() < 20 || (now() - start < slice / 4 && hot.size() < 100000)) {
        const double t0 = now();
#pragma omp parallel num_threads(2)
        { asm volatile("" ::: "memory"); }
        hot.push_back(now() - t0);
    }
    const double gap = 1e-3;
    start = now();
    while (idle.size() < 5 || now() - start < slice * 3 / 4) {
        const double g0 = now();
        while (now() - g0 < gap) {
        }
        const double t0 = now();
#pragma omp parallel num_threads(2)
        { asm volatile("" ::: "memory"); }
        idle.push_back(now() - t0);
    }
    r.hot_us = median(hot) * 1e6;
    r.idle_us = median(idle) * 1e6;
    return r;
}

// ---- Main --------------------------------------------------------------------------------------

[[noreturn]] void usage(const char* why) {
    std::fprintf(stderr,
                 "host_probe: %s\n"
                 "usage: host_probe [--json] [--budget SECONDS] [--isa avx512|avx2|baseline]\n"
                 "  --budget: seconds for the measurements, 0.001 to 60 (default 0.3; the arrays'\n"
                 "            first touch comes on top)\n",
                 why);
    std::exit(2);
}

} // namespace

int main(int argc, char** argv) {
    // The wait policy sphmovie runs with, unless the user chose one.
    sph::boundOpenMpSpinning(argv);

    bool json = false;
    double budget = 0.3;
    Isa isa = cpuHas(Isa::Avx512) ? Isa::Avx512 : cpuHas(Isa::Avx2) ? Isa::Avx2 : Isa::Baseline;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--json") {
            json = true;
        } else if (arg == "--budget" && i + 1 < argc) {
            char* end = nullptr;
            budget = std::strtod(argv[++i], &end);
            if (*end != '\0' || !(budget >= 0.001 && budget <= 60))
                usage(("--budget '" + std::string(argv[i]) +
                       "' is not a number of seconds from 0.001 to 60")
                          .c_str());
        } else if (arg == "--isa" && i + 1 < argc) {
            const std::string name = argv[++i];
            if (name == "avx512")
                isa = Isa::Avx512;
            else if (name == "avx2")
                isa = Isa::Avx2;
            else if (name == "baseline")
                isa = Isa::Baseline;
            else
                usage(("--isa '" + name + "' is not one of avx512, avx2, baseline").c_str());
            if (!cpuHas(isa))
                usage(("this CPU has no " + name + "; leave --isa out to use the best it has")
                          .c_str());
        } else if (arg == "-h" || arg == "--help") {
            usage("the state of this machine: compute, triad bandwidth, OpenMP region cost");
        } else {
            usage(("unknown argument '" + arg + "'").c_str());
        }
    }

    const double begin = now();
    const double load = loadAverage();
    const Caches caches = findCaches();
    // Per thread, the three arrays together: half the L2; a quarter of the L3 (two threads'
    // sets fit it together); twice the L3 (1 thread streams both sets, four times the L3).
    const auto elements = [](long bytes) {
        return std::max<std::size_t>(64, static_cast<std::size_t>(bytes) / 24 / 64 * 64);
    };
    const std::size_t n_l2 = elements(caches.l2 / 2), n_l3 = elements(caches.l3 / 4),
                      n_dram = elements(caches.l3 * 2);

    TriadBuffers buf;
    buf.set.resize(2);
    buf.blocks.resize(2);
    const std::size_t block = 3 * n_dram * sizeof(double);
    for (void*& p : buf.blocks) {
        p = std::aligned_alloc(64, block);
        if (!p) {
            std::fprintf(stderr,
                         "host_probe: cannot allocate 2 x %.0f MB for the DRAM-sized triad (twice "
                         "the L3 of %.0f MB per thread); free some memory\n",
                         static_cast<double>(block) / 1e6, static_cast<double>(caches.l3) / 1e6);
            return 1;
        }
    }
    const double touch0 = now();
#pragma omp parallel num_threads(2)
    {
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
        auto* base = static_cast<double*>(buf.blocks[t]);
        buf.set[t] = {base, base + n_dram, base + 2 * n_dram};
        for (std::size_t i = 0; i < 3 * n_dram; ++i)
            base[i] = 1.0;
    }
    const double touch_s = now() - touch0;

    // The budget's shares; each slice is spent once on 1 thread and once on 2.
    const ComputeResult comp = measureCompute(isa, budget * 0.07);
    const TriadResult l2 = measureTriad(isa, buf, n_l2, n_l2, 1, budget * 0.07);
    const TriadResult l3 = measureTriad(isa, buf, n_l3, n_l3, 1, budget * 0.08);
    const TriadResult dram = measureTriad(isa, buf, n_dram, n_dram / 8, 2, budget * 0.18);
    const OmpResult omp = measureOmp(budget * 0.2);
    const double total_s = now() - begin;
    // The share of the wall time the 1-thread measurements' thread ran: below 1 when other
    // processes took its CPU (a 1-thread timing's wall time is its CPU time over this).
    const double share = g_cpu_s / g_wall_s;
    const char* spin = std::getenv("GOMP_SPINCOUNT");
    const char* policy = std::getenv("OMP_WAIT_POLICY");
    const std::string wait = policy ? std::string("OMP_WAIT_POLICY=") + policy
                                    : std::string("GOMP_SPINCOUNT=") + (spin ? spin : "default");
    const auto mb = [](std::size_t n) { return 24.0 * static_cast<double>(n) / (1 << 20); };

    if (json) {
        std::printf(
            "{\"isa\": \"%s\", \"cpus\": %d, \"l2_bytes\": %ld, \"l3_bytes\": %ld, "
            "\"cache_source\": \"%s\", \"compute_gflops_1t\": %.2f, \"compute_gflops_2t\": %.2f, "
            "\"compute_ratio_2t_1t\": %.3f, \"triad_l2_bytes_per_thread\": %zu, "
            "\"triad_l2_gbs_1t\": %.2f, \"triad_l2_gbs_2t\": %.2f, "
            "\"triad_l3_bytes_per_thread\": %zu, \"triad_l3_gbs_1t\": %.2f, "
            "\"triad_l3_gbs_2t\": %.2f, \"triad_dram_bytes_per_thread\": %zu, "
            "\"triad_dram_gbs_1t\": %.2f, \"triad_dram_gbs_2t\": %.2f, "
            "\"cpu_share_1t\": %.3f, \"omp_region_us\": %.3f, \"omp_region_after_idle_us\": %.3f, "
            "\"wait_policy\": "
            "\"%s\", \"load_average\": %.2f, \"first_touch_s\": %.4f, \"seconds\": %.4f}\n",
            isaName(isa), omp_get_num_procs(), caches.l2, caches.l3, caches.source.c_str(),
            comp.gflops1, comp.gflops2, comp.gflops2 / comp.gflops1, 24 * n_l2, l2.gbs1, l2.gbs2,
            24 * n_l3, l3.gbs1, l3.gbs2, 24 * n_dram, dram.gbs1, dram.gbs2, share, omp.hot_us,
            omp.idle_us, wait.c_str(), load, touch_s, total_s);
    } else {
        std::printf("host_probe: compute %.1f Gflop/s 1 thread, %.1f 2 threads (x%.2f); triad "
                    "GB/s 1/2 threads: L2 %.2g MB %.0f/%.0f, L3 %.2g MB %.0f/%.0f, DRAM %.3g MB "
                    "%.0f/%.0f (a thread's arrays); 1 thread ran %.0f %% of the time; omp region "
                    "%.2f us, after 1 ms alone %.2f "
                    "us; %s, %d CPUs, L2 %.3g MB L3 %.3g MB (%s), %s, load %.2f, %.2f s\n",
                    comp.gflops1, comp.gflops2, comp.gflops2 / comp.gflops1, mb(n_l2), l2.gbs1,
                    l2.gbs2, mb(n_l3), l3.gbs1, l3.gbs2, mb(n_dram), dram.gbs1, dram.gbs2,
                    100 * share, omp.hot_us, omp.idle_us, isaName(isa), omp_get_num_procs(),
                    static_cast<double>(caches.l2) / (1 << 20),
                    static_cast<double>(caches.l3) / (1 << 20), caches.source.c_str(), wait.c_str(),
                    load, total_s);
    }
    return 0;
}
