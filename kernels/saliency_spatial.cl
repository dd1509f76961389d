#pragma OPENCL FP_CONTRACT OFF
/*
 * Spatial part of the saliency filter, METHOD.md eq. (1)-(3): pass-through
 * mask along depth times a separable Gaussian in x then y. One work-item per
 * output pixel. The buffers hold only the region (row-major, width x height);
 * pixels outside it are zero (docs/conventions.md, border rule). Arithmetic
 * and bounds: kernel_abi.h. The CPU reference is
 * host/saliency/spatial_filter.cpp:spatialFilterReference.
 */
#include "adhuc/kernel_abi.h"

/* eq. (1)-(2) and the x pass of eq. (3): exact int32. */
__kernel void saliency_spatial_x(__global const ushort* restrict channel,
                                 __global const float* restrict depth,
                                 const int width, const int height,
                                 const float near_m, const float far_m,
                                 __constant int* taps, const int radius,
                                 __global int* restrict rows)
{
  const int x = (int)get_global_id(0);
  const int y = (int)get_global_id(1);
  if (x >= width || y >= height) return;
  const int base = y * width;
  const int k0 = max(-radius, -x);
  const int k1 = min(radius, width - 1 - x);
  adhuc_i32 acc = 0;
  for (int k = k0; k <= k1; ++k) {
    const int i = base + x + k;
    const int sample = ADHUC_PASSES_THROUGH(depth[i], near_m, far_m) ? (int)channel[i] : 0;
    acc += taps[k + radius] * sample;
  }
  rows[base + x] = acc;
}

/* The y pass of eq. (3): exact int64, then the one rounding to Q8. */
__kernel void saliency_spatial_y(__global const int* restrict rows,
                                 const int width, const int height,
                                 __constant int* taps, const int radius,
                                 __global int* restrict out)
{
  const int x = (int)get_global_id(0);
  const int y = (int)get_global_id(1);
  if (x >= width || y >= height) return;
  const int k0 = max(-radius, -y);
  const int k1 = min(radius, height - 1 - y);
  adhuc_i64 acc = 0;
  for (int k = k0; k <= k1; ++k)
    acc += (adhuc_i64)taps[k + radius] * (adhuc_i64)rows[(y + k) * width + x];
  out[y * width + x] = (int)((acc + ADHUC_SPATIAL_ROUND) >> ADHUC_SPATIAL_SHIFT);
}
