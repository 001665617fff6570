/*
 * bvh_wide_avx512.c - the wide-BVH traversal of accel/bvh_wide_simd.h compiled
 * for AVX-512 F/VL/DQ (EVEX encodings and mask registers for the same
 * operations; still without FMA). Selected at run time by
 * ph__bvh_select_kernel when the CPU has AVX-512 F and VL.
 */
#if defined(PH_HAVE_X86_KERNELS)
#  define PH_WIDE_SIMD_NAME ph__wide_trace_avx512
#  define PH_WIDE_SIMD_QUERY1 ph__wide_query1_avx512
#  define PH_WIDE_SIMD_QUERY1_QUADS ph__wide_query1_quads_avx512
#  define PH_WIDE_SIMD_NAME8 ph__wide_trace8_avx512
#  define PH_WIDE_SIMD_PREPARE8 ph__bvh_ray_prepare8_avx512
#  define PH_WIDE_SIMD_PREPARE1 ph__bvh_ray_prepare1_avx512
#  include "accel/bvh_wide_simd.h"
#else
typedef int ph_no_avx512_kernel; /* ISO C wants a declaration in every file */
#endif
