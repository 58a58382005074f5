#pragma once
// The pieces of the solver's loops in vector intrinsics that more than one file uses: where
// they are built (SPH_X86_SIMD), the AVX-512 target, the CPU's features and GCC 12's warnings
// (the fluid pairs, the wall loops and the neighbour grid); the pair terms' transpose and kernel
// functions (fluid_pairs.cpp, wall_terms.cpp), each of which reproduces the scalar pair terms of
// physics.hpp lane by lane (the same operations on the same operands, no FMA), so that a loop
// built from them gives the scalar loop's bits.
#include "sph/kernel.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && !defined(SPH_NO_ISA_CLONES)
#define SPH_X86_SIMD 1
#include <immintrin.h>
#endif

#include <type_traits>

namespace sph::simd {

/// The factor every pair's gradientFactor starts with: sigma / h (spline), -5 sigma / h^2
/// (Wendland), as the scalar forms multiply it out.
inline double gradientLead(const CubicSplineKernel& k) {
    return k.sigma * k.inv_h;
}
inline double gradientLead(const WendlandC2Kernel& k) {
    return -5.0 * k.sigma * k.inv_h * k.inv_h;
}

#ifdef SPH_X86_SIMD
/// The instruction sets of the AVX-512 loops.
#define SPH_AVX512 "avx2,avx512f,avx512dq,avx512vl"
// GCC 12's AVX-512 intrinsics start their results from a self-initialised "undefined" vector,
// which -Wuninitialized takes for a use of an uninitialised value (GCC bug 105593): the AVX-512
// code goes between SPH_AVX512_BEGIN and SPH_AVX512_END. clang has no -Wmaybe-uninitialized,
// and its intrinsics do not warn.
#if defined(__clang__)
#define SPH_AVX512_BEGIN                                                                           \
    _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wuninitialized\"")
#else
#define SPH_AVX512_BEGIN                                                                           \
    _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wuninitialized\"")           \
        _Pragma("GCC diagnostic ignored \"-Wmaybe-uninitialized\"")
#endif
#define SPH_AVX512_END _Pragma("GCC diagnostic pop")

/// Whether the CPU runs the AVX2 loops, and the AVX-512 ones (__builtin_cpu_init first: a
/// caller's static initialiser may run before the one that fills in the CPU's features).
inline bool cpuHasAvx2() {
    static const bool has = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
    return has;
}
inline bool cpuHasAvx512() {
    static const bool has = cpuHasAvx2() && __builtin_cpu_supports("avx512f") &&
                            __builtin_cpu_supports("avx512dq") &&
                            __builtin_cpu_supports("avx512vl");
    return has;
}

SPH_AVX512_BEGIN

/// The 8 x 8 transpose of eight records (c_k[l] = r_l[k]) but for its last column (the
/// records' diff): unpacks of pairs, then two rounds of 128-bit lane shuffles.
__attribute__((target(SPH_AVX512), always_inline)) inline void
transpose8(const __m512d (&r)[8], __m512d& c0, __m512d& c1, __m512d& c2, __m512d& c3, __m512d& c4,
           __m512d& c5, __m512d& c6) {
    const __m512d t0 = _mm512_unpacklo_pd(r[0], r[1]), t1 = _mm512_unpackhi_pd(r[0], r[1]);
    const __m512d t2 = _mm512_unpacklo_pd(r[2], r[3]), t3 = _mm512_unpackhi_pd(r[2], r[3]);
    const __m512d t4 = _mm512_unpacklo_pd(r[4], r[5]), t5 = _mm512_unpackhi_pd(r[4], r[5]);
    const __m512d t6 = _mm512_unpacklo_pd(r[6], r[7]), t7 = _mm512_unpackhi_pd(r[6], r[7]);
    // 128-bit lanes 0 and 2 of a and of b (fields 0 and 4, or 1 and 5), or 1 and 3 (2 and 6,
    // or 3 and 7).
    constexpr int kEven = 0x88, kOdd = 0xdd;
    const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, kEven),
                  u1 = _mm512_shuffle_f64x2(t1, t3, kEven);
    const __m512d u2 = _mm512_shuffle_f64x2(t0, t2, kOdd), u3 = _mm512_shuffle_f64x2(t1, t3, kOdd);
    const __m512d u4 = _mm512_shuffle_f64x2(t4, t6, kEven),
                  u5 = _mm512_shuffle_f64x2(t5, t7, kEven);
    const __m512d u6 = _mm512_shuffle_f64x2(t4, t6, kOdd), u7 = _mm512_shuffle_f64x2(t5, t7, kOdd);
    c0 = _mm512_shuffle_f64x2(u0, u4, kEven);
    c1 = _mm512_shuffle_f64x2(u1, u5, kEven);
    c2 = _mm512_shuffle_f64x2(u2, u6, kEven);
    c3 = _mm512_shuffle_f64x2(u3, u7, kEven);
    c4 = _mm512_shuffle_f64x2(u0, u4, kOdd);
    c5 = _mm512_shuffle_f64x2(u1, u5, kOdd);
    c6 = _mm512_shuffle_f64x2(u2, u6, kOdd);
}

/// gradientFactor4 for eight distances.
template <class Kernel>
__attribute__((target(SPH_AVX512), always_inline)) inline __m512d
gradientFactor8(__m512d r, __m512d inv_h, __m512d lead) {
    const __m512d zero = _mm512_setzero_pd();
    __m512d f;
    if constexpr (std::is_same_v<Kernel, CubicSplineKernel>) {
        const __m512d q = _mm512_mul_pd(r, inv_h);
        const __m512d t = _mm512_max_pd(zero, _mm512_sub_pd(_mm512_set1_pd(Kernel::kSupport), q));
        const __m512d a = _mm512_max_pd(zero, _mm512_sub_pd(_mm512_set1_pd(Kernel::kKnot), q));
        const __m512d a2 = _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(3.0), a), a);
        const __m512d t2 = _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(3.0 * Kernel::kC), t), t);
        f = _mm512_div_pd(_mm512_mul_pd(lead, _mm512_sub_pd(a2, t2)), r);
    } else {
        const __m512d sq =
            _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(Kernel::kInvSupport), r), inv_h);
        const __m512d t = _mm512_max_pd(zero, _mm512_sub_pd(_mm512_set1_pd(1.0), sq));
        f = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(lead, t), t), t);
    }
    return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(r, zero, _CMP_GT_OQ), f); // r > 0 ? f : 0
}

/// kernelValueBranchFree (physics.hpp) for eight distances: the same pieces in the same order,
/// the selects as masks.
template <class Kernel>
__attribute__((target(SPH_AVX512), always_inline)) inline __m512d kernelValue8(const Kernel& k,
                                                                               __m512d r) {
    const __m512d q = _mm512_mul_pd(r, _mm512_set1_pd(k.inv_h));
    const __m512d sigma = _mm512_set1_pd(k.sigma), one = _mm512_set1_pd(1.0);
    const __m512d support = _mm512_set1_pd(Kernel::kSupport);
    if constexpr (Kernel::type == KernelType::CubicSpline) {
        const __m512d q2 = _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(Kernel::kA), q), q);
        const __m512d q3 =
            _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(Kernel::kB), q), q), q);
        const __m512d inner = _mm512_mul_pd(sigma, _mm512_add_pd(_mm512_sub_pd(one, q2), q3));
        const __m512d t = _mm512_sub_pd(support, q);
        const __m512d outer = _mm512_mul_pd(
            _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(sigma, _mm512_set1_pd(Kernel::kC)), t), t),
            t);
        const __m512d beyond_knot =
            _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(q, support, _CMP_LT_OQ), outer);
        return _mm512_mask_blend_pd(
            _mm512_cmp_pd_mask(q, _mm512_set1_pd(Kernel::kKnot), _CMP_LT_OQ), beyond_knot, inner);
    } else {
        const __m512d t = _mm512_sub_pd(one, _mm512_mul_pd(_mm512_set1_pd(Kernel::kInvSupport), q));
        const __m512d t4 =
            _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(sigma, t), t), t), t);
        const __m512d w =
            _mm512_mul_pd(t4, _mm512_add_pd(_mm512_mul_pd(_mm512_set1_pd(Kernel::kSlope), q), one));
        // q >= support ? 0 : w, NaN included (a NaN q keeps w, as the scalar select does).
        return _mm512_maskz_mov_pd(_mm512_cmp_pd_mask(q, support, _CMP_NGE_UQ), w);
    }
}

SPH_AVX512_END
#endif

} // namespace sph::simd
