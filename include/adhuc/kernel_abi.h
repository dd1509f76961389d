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
 * exact int64 sum (the OpenCL kernel forms it from two int32 sums, of each
 * x-pass value's high and low 16 bits: spatial_filter.cl). The one rounding
 * is the final shift to Q8 (half up; every value is non-negative). Output
 * unit: 1/256 of the sample's unit.                                        */
#define ADHUC_TAP_FRAC_BITS 15
#define ADHUC_TAP_ONE (1 << ADHUC_TAP_FRAC_BITS)
#define ADHUC_SPATIAL_OUT_FRAC_BITS 8
#define ADHUC_SPATIAL_SHIFT (2 * ADHUC_TAP_FRAC_BITS - ADHUC_SPATIAL_OUT_FRAC_BITS)
#define ADHUC_SPATIAL_ROUND ((adhuc_i64)1 << (ADHUC_SPATIAL_SHIFT - 1))
/* Taps are -radius..radius; the radius is ceil(3 sigma), at most this. */
/* Adjacent outputs one OpenCL work-item computes; device row strides are a
 * multiple of it (kernels/spatial_filter.cl). */
#define ADHUC_SPATIAL_VECTOR_WIDTH 8
#define ADHUC_MAX_SPATIAL_RADIUS 127

/* eq. (2) pass-through f(z) = H(z - near) - H(z - far) with H(0) = 1, i.e. the
 * half-open window [near, far). Zero depth means "no measurement" and never
 * passes; NaN fails every comparison. near/far are floats computed on the host. */
#define ADHUC_PASSES_THROUGH(z, near_m, far_m) \
  ((z) > 0.0f && (z) >= (near_m) && (z) < (far_m))


/* ---- channel samples (saliency/frame_history.hpp) ------------------------------
 * Both channels are small unsigned integers so every filter below is exact in
 * int32/int64: intensity is 8-bit luma, depth is centimetres, both clamped to
 * ADHUC_MAX_SAMPLE. Centimetres put depth on intensity's scale (a person 2.5 m
 * away against nothing is a 250-unit step; a bright shirt against a dark wall
 * is a 100-200 unit step), so alpha = 0.5 weighs the channels alike, and a
 * centimetre is the Kinect's own noise at 2.5 m (docs/features.md).        */
#define ADHUC_MAX_SAMPLE 1023

/* ---- temporal Gabor and the saliency response, eq. (4)-(6) ------------------
 * Temporal taps: the even (cos) and odd (sin) halves of eq. (5) at integer
 * frame offsets -radius..radius, Q15. Per pixel the temporal sum of masked
 * samples is an exact int32 (|sample| <= 1023, sum |tap| < 2^16), rounded
 * once to Q4 (arithmetic shift: floor((v + 2^10) / 2^11)). The spatial
 * Gaussian of eq. (3) then runs on those Q4 planes exactly as in the spatial
 * filter (x pass int32, y pass an exact int64 sum, one rounding to Q(4+8) = Q12). The
 * energy of a channel is even^2 + odd^2 (int64 < 2^45); R mixes the two
 * channels with alpha in Q8: R = (256 - a) E_i + a E_d (< 2^54).          */
#define ADHUC_MAX_TEMPORAL_RADIUS 31
#define ADHUC_TEMPORAL_SHIFT 11
#define ADHUC_TEMPORAL_ROUND (1 << (ADHUC_TEMPORAL_SHIFT - 1))
#define ADHUC_ALPHA_ONE 256

/* ---- local maxima of R, sec. 3 ------------------------------------------------
 * A pixel is a feature iff R > threshold, its depth lies on the person's
 * surface (the pass-through window given) and it beats every other pixel of
 * the (2 radius + 1)^2 window inside the region: strictly those before it in
 * row-major order, or equally those after it. A plateau therefore yields
 * exactly one feature, its first pixel, on every backend.                  */
#define ADHUC_MAX_SUPPRESSION_RADIUS 31

/* ---- HOG3D gradient binning, eq. (9)-(12) -------------------------------------
 * Per support region: Nx x Ny x Nt cells, 20 bins (the icosahedron's face
 * normals, Q10 integers, ordered so that normal b + 10 = -normal b), per cell 20 integer votes and the count of voxels
 * with a non-zero gradient (the M of eq. (12) is their sum over the cells).
 * A voxel's gradient is the central difference of masked samples (exact
 * ints, |g_k| <= 1023); it votes max(0, n_b . g - T |g|) into bin b, T the
 * Q10 cosine between neighbouring normals and |g| the floor of the exact
 * integer square root. Output row per support: channel-major, then cell
 * (t, y, x order), then 20 votes and the count.                           */
#define ADHUC_HOG3D_BINS 20
#define ADHUC_HOG3D_NORMAL_ONE 1024
#define ADHUC_HOG3D_CELLS_X 4
#define ADHUC_HOG3D_CELLS_Y 4
#define ADHUC_HOG3D_CELLS_T 3
#define ADHUC_HOG3D_CELLS (ADHUC_HOG3D_CELLS_X * ADHUC_HOG3D_CELLS_Y * ADHUC_HOG3D_CELLS_T)
#define ADHUC_HOG3D_CELL_VALUES (ADHUC_HOG3D_BINS + 1)
#define ADHUC_HOG3D_CHANNEL_VALUES (ADHUC_HOG3D_CELLS * ADHUC_HOG3D_CELL_VALUES)
#define ADHUC_HOG3D_ROW_VALUES (2 * ADHUC_HOG3D_CHANNEL_VALUES)
#define ADHUC_HOG3D_MAX_SIDE 255
/* The OpenCL kernel: one work-item per band (a cell row of one cell frame:
 * ADHUC_HOG3D_CELLS_X cells), its voxels ADHUC_HOG3D_LANES to a vector
 * (16 measured 2.7 ms, 8 2.9 ms for BM_Hog3d_OpenCl on PoCL; before, one
 * work-item per cell, 10.4 ms). */
#define ADHUC_HOG3D_BANDS (ADHUC_HOG3D_CELLS_Y * ADHUC_HOG3D_CELLS_T)
#define ADHUC_HOG3D_LANES 16

/* floor(sqrt(v)) for 0 <= v < 2^24, exactly: a float square root (v is
 * exact in a float), then integer corrections, so the result does not
 * depend on how the square root is rounded on any backend. */
#ifdef __OPENCL_C_VERSION__
#define ADHUC_SQRTF(v) sqrt(v)
#else
#include <math.h>
#define ADHUC_SQRTF(v) sqrtf(v)
#endif
static inline adhuc_i32 adhuc_isqrt(adhuc_i32 v)
{
  adhuc_i32 root = (adhuc_i32)ADHUC_SQRTF((float)v);
  while (root * root > v) --root;
  while ((root + 1) * (root + 1) <= v) ++root;
  return root;
}


/* ---- bag of words: nearest codebook word, METHOD.md sec. 5 ------------------------
 * Descriptors and words are quantized to unsigned Q8 (value * 256, rounded,
 * saturated at ADHUC_MAX_WORD_VALUE), so x . c, |x|^2 and |c|^2 over the 1920
 * dimensions are exact int32 (1000^2 * 1920 < 2^31) and the squared distance
 * |x|^2 + |c|^2 - 2 x . c an exact int64, whatever the summation order. The
 * nearest word is the one of least distance, the lowest index on a tie.
 * The device keeps descriptors row-major and words dimension-major padded
 * to a multiple of ADHUC_WORD_BLOCK (kernels/nearest_word.cl).                   */
#define ADHUC_WORD_FRAC_BITS 8
#define ADHUC_MAX_WORD_VALUE 1000
#define ADHUC_MAX_WORD_DIMS 1920
#define ADHUC_WORD_BLOCK 16
/* Descriptors per work-item of nearest_word (its four accumulators). */
#define ADHUC_WORD_ROWS 4

/* ---- chi-squared distance between histograms, sec. 5 -----------------------------
 * D(x, y) = sum_i (x_i - y_i)^2 / (x_i + y_i) over bins with x_i + y_i > 0, in
 * float, bins in increasing order, each term rounded as IEEE does (no
 * contraction; correctly rounded division), so every backend gives the same
 * float. K = exp(-gamma D) is taken on the host.                          */
/* Rows of the second set per work-item of chi_squared (one vector lane each). */
#define ADHUC_CHI_ROWS 8

#endif /* ADHUC_KERNEL_ABI_H */
