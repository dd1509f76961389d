#pragma OPENCL FP_CONTRACT OFF
/*
 * Features: local maxima of R on the person's surface (METHOD.md sec. 3),
 * one work-item per region pixel. The tie rule (kernel_abi.h) makes the
 * result independent of the order work-items run in. The reference is
 * host/saliency/local_maxima.cpp.
 */
#include "adhuc/kernel_abi.h"

/* response: R, `stride` values a row (the response kernels' padded rows,
 * or the region's width); depth: the region's depth, pixel (x, y) at
 * depth_offset + y * depth_stride + x (a frame of the device ring, or the
 * region alone); out: width x height flags. */
__kernel void local_maxima(__global const long* restrict response, const int stride,
                           __global const float* restrict depth, const int depth_offset,
                           const int depth_stride, const int width, const int height,
                           const float near_m, const float far_m, const long threshold,
                           const int radius, __global uchar* restrict out) {
  const int x = (int)get_global_id(0);
  const int y = (int)get_global_id(1);
  if (x >= width || y >= height) return;
  const long v = response[y * stride + x];
  uchar best = 0;
  if (v > threshold &&
      ADHUC_PASSES_THROUGH(depth[depth_offset + y * depth_stride + x], near_m, far_m)) {
    best = 1;
    const int ya = max(y - radius, 0), yb = min(y + radius, height - 1);
    const int xa = max(x - radius, 0), xb = min(x + radius, width - 1);
    for (int qy = ya; qy <= yb && best; ++qy)
      for (int qx = xa; qx <= xb; ++qx) {
        const long q = response[qy * stride + qx];
        const int before = qy < y || (qy == y && qx < x);
        const int after = qy > y || (qy == y && qx > x);
        if ((before && q >= v) || (after && q > v)) {
          best = 0;
          break;
        }
      }
  }
  out[y * width + x] = best;
}
