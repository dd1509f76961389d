/*
 * The one header shared by the CPU reference and the OpenCL kernels: fixed-point
 * layouts, limits and the small decisions both must take identically. It is
 * plain C that compiles as C++20 and as OpenCL C 1.2; the build pastes it into
 * every kernel source (cmake/EmbedKernels.cmake). Change a number here and both
 * backends change together.
 */
#ifndef ADHUC_KERNEL_ABI_H
#define ADHUC_KERNEL_ABI_H

#ifdef __OPENCL_C_VERSION__
typedef int adhuc_i32;
typedef long adhuc_i64;
#else
#include <stdint.h>
typedef int32_t adhuc_i32;
typedef int64_t adhuc_i64;
#endif

/* ---- spatial saliency filter, eq. (1)-(3) ------------------------------------
 * Samples are uint16 (8-bit intensity or depth in mm). Gaussian taps are Q15
 * integers that sum to exactly 2^15, so the x pass of a non-negative sample
 * never exceeds 65535 * 2^15 < 2^31 and is an exact int32; the y pass is an
 * exact int64. The one rounding is the final shift to Q8 (half up; every
 * value is non-negative). Output unit: 1/256 of the sample's unit.         */
#define ADHUC_TAP_FRAC_BITS 15
#define ADHUC_TAP_ONE (1 << ADHUC_TAP_FRAC_BITS)
#define ADHUC_SPATIAL_OUT_FRAC_BITS 8
#define ADHUC_SPATIAL_SHIFT (2 * ADHUC_TAP_FRAC_BITS - ADHUC_SPATIAL_OUT_FRAC_BITS)
#define ADHUC_SPATIAL_ROUND ((adhuc_i64)1 << (ADHUC_SPATIAL_SHIFT - 1))
/* Taps are -radius..radius; the radius is ceil(3 sigma), at most this. */
/* Adjacent outputs one OpenCL work-item computes; device row strides are a
 * multiple of it (kernels/saliency_spatial.cl). */
#define ADHUC_SPATIAL_VECTOR_WIDTH 8
#define ADHUC_MAX_SPATIAL_RADIUS 127

/* eq. (2) pass-through f(z) = H(z - near) - H(z - far) with H(0) = 1, i.e. the
 * half-open window [near, far). Zero depth means "no measurement" and never
 * passes; NaN fails every comparison. near/far are floats computed on the host. */
#define ADHUC_PASSES_THROUGH(z, near_m, far_m) \
  ((z) > 0.0f && (z) >= (near_m) && (z) < (far_m))

#endif /* ADHUC_KERNEL_ABI_H */
