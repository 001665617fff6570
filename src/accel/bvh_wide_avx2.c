/*
 * bvh_wide_avx2.c - the wide-BVH traversal of accel/bvh_wide_simd.h compiled
 * for AVX2 (without FMA; see CMakeLists.txt). Selected at run time by
 * ph__bvh_select_kernel when the CPU has AVX2.
 */
#if defined(PH_HAVE_X86_KERNELS)
#  define PH_WIDE_SIMD_NAME ph__wide_trace_avx2
#  define PH_WIDE_SIMD_QUERY1 ph__wide_query1_avx2
#  define PH_WIDE_SIMD_QUERY1_QUADS ph__wide_query1_quads_avx2
#  define PH_WIDE_SIMD_NAME8 ph__wide_trace8_avx2
#  define PH_WIDE_SIMD_PREPARE8 ph__bvh_ray_prepare8_avx2
#  define PH_WIDE_SIMD_PREPARE1 ph__bvh_ray_prepare1_avx2
#  include "accel/bvh_wide_simd.h"
#else
typedef int ph_no_avx2_kernel; /* ISO C wants a declaration in every file */
#endif
