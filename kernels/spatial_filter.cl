#pragma OPENCL FP_CONTRACT OFF
/*
 * Spatial part of the saliency filter, METHOD.md eq. (1)-(3): pass-through
 * mask along depth times a separable Gaussian in x then y.
 *
 * Layout (kernel_abi.h): only the region is uploaded, dense, width x height.
 * Everything outside it is zero (docs/conventions.md, border rule), realized
 * as `radius` zero pixels around the data, so no loop has a bounds check. The
 * intermediate buffers have a row stride `stride`, width rounded up to
 * ADHUC_SPATIAL_VECTOR_WIDTH, and each work-item computes that many adjacent
 * outputs of one row with vector integer arithmetic: the same shape suits CPU
 * SIMD and GPU lanes. Outputs past `width` in a row are computed but never
 * read back.
 *
 * The reference is host/saliency/spatial_filter.cpp:spatialFilterReference.
 * The order of the integer sums differs from it (taps folded, t_k (a + b));
 * integer arithmetic without overflow makes that irrelevant.
 */
#include "adhuc/kernel_abi.h"

#define VW ADHUC_SPATIAL_VECTOR_WIDTH
#define intV int8
#define longV long8
#define vloadV vload8
#define vstoreV vstore8
#define convert_intV convert_int8
#define convert_longV convert_long8

/* eq. (1)-(2): masked samples into a buffer of `height` rows of
 * radius + stride + radius ints, zero outside the region. One work-item per
 * element (the mask is cheap; the passes below carry the cost). */
__kernel void spatial_filter_mask(__global const ushort* restrict channel,
                                    __global const float* restrict depth,
                                    const int width, const int height, const int stride,
                                    const float near_m, const float far_m,
                                    const int radius,
                                    __global int* restrict masked)
{
  const int px = (int)get_global_id(0);
  const int y = (int)get_global_id(1);
  const int padded = stride + 2 * radius;
  if (px >= padded || y >= height) return;
  const int x = px - radius;
  int v = 0;
  if (x >= 0 && x < width) {
    const int i = y * width + x;
    v = ADHUC_PASSES_THROUGH(depth[i], near_m, far_m) ? (int)channel[i] : 0;
  }
  masked[y * padded + px] = v;
}

/* The x pass of eq. (3), exact int32: 2 t_k <= 2^15 - t_0, so each folded
 * product t_k (a + b) stays below 2^31, and so does the sum. Output: rows of
 * `stride` ints, with `radius` zero rows above and below. */
__kernel void spatial_filter_x(__global const int* restrict masked,
                                 const int height, const int stride,
                                 __constant int* taps, const int radius,
                                 __global int* restrict rows)
{
  const int x0 = (int)get_global_id(0) * VW;
  const int py = (int)get_global_id(1);  /* padded row */
  if (x0 >= stride || py >= height + 2 * radius) return;
  const int y = py - radius;
  intV acc = (intV)(0);
  if (y >= 0 && y < height) {
    __global const int* m = masked + y * (stride + 2 * radius) + radius + x0;
    acc = taps[radius] * vloadV(0, m);
    for (int k = 1; k <= radius; ++k)
      acc += taps[radius + k] * (vloadV(0, m - k) + vloadV(0, m + k));
  }
  vstoreV(acc, 0, rows + py * stride + x0);
}

/* The y pass of eq. (3), exact, then the one rounding to Q8. Its sum needs
 * 47 bits, but 64-bit multiplies are slow on most SIMD units, so each x-pass
 * value r (0 <= r < 2^31) is split as r = 2^16 hi + lo and the two halves
 * summed in int32: with taps >= 0 summing to 2^15, sum t hi <= 2^15 (2^15 - 1)
 * and sum t lo <= 2^15 (2^16 - 1), both below 2^31. Then 2^16 sum t hi +
 * sum t lo, in int64, is the exact sum. */
__kernel void spatial_filter_y(__global const int* restrict rows,
                                 const int height, const int stride,
                                 __constant int* taps, const int radius,
                                 __global int* restrict out)
{
  const int x0 = (int)get_global_id(0) * VW;
  const int y = (int)get_global_id(1);
  if (x0 >= stride || y >= height) return;
  __global const int* c = rows + (y + radius) * stride + x0;
  const intV mid = vloadV(0, c);
  intV hi = taps[radius] * (mid >> 16), lo = taps[radius] * (mid & 0xffff);
  for (int k = 1; k <= radius; ++k) {
    const intV a = vloadV(0, c - k * stride), b = vloadV(0, c + k * stride);
    hi += taps[radius + k] * ((a >> 16) + (b >> 16));
    lo += taps[radius + k] * ((a & 0xffff) + (b & 0xffff));
  }
  const longV acc = (convert_longV(hi) << 16) + convert_longV(lo);
  vstoreV(convert_intV((acc + ADHUC_SPATIAL_ROUND) >> ADHUC_SPATIAL_SHIFT), 0, out + y * stride + x0);
}
