#pragma OPENCL FP_CONTRACT OFF
/*
 * HOG3D gradient binning, METHOD.md sec. 4: one work-item per (cell, support
 * region, channel) sums the votes of every voxel of its cell into 20 private
 * int64 bins plus the gradient count (layout in kernel_abi.h). Frames come
 * from the same device ring as the saliency response. The reference is
 * host/description/hog3d.cpp:hog3dBinningReference.
 *
 * supports: 8 ints per region: slot of firstFrame - 1, frames, x, y, side,
 * the window's near and far as float bits, unused.
 */
#include "adhuc/kernel_abi.h"

inline int masked_sample(__global const ushort* samples, __global const float* depth_m,
                         const int slot, const int frame_width, const int frame_height, const int x,
                         const int y, const float near_m, const float far_m) {
  if (x < 0 || y < 0 || x >= frame_width || y >= frame_height) return 0;
  const int at = (slot * frame_height + y) * frame_width + x;
  return ADHUC_PASSES_THROUGH(depth_m[at], near_m, far_m) ? (int)samples[at] : 0;
}

__kernel void hog3d_binning(__global const ushort* restrict ring_intensity,
                            __global const ushort* restrict ring_depth_cm,
                            __global const float* restrict ring_depth_m, const int frame_width,
                            const int frame_height, const int capacity,
                            __global const int* restrict supports, const int support_count,
                            __constant int* normals, const int threshold, const int has_color,
                            __global long* restrict out) {
  const int cell = (int)get_global_id(0);
  const int s = (int)get_global_id(1);
  const int channel = (int)get_global_id(2);
  if (cell >= ADHUC_HOG3D_CELLS || s >= support_count || channel >= 2) return;
  long votes[ADHUC_HOG3D_BINS];
  for (int b = 0; b < ADHUC_HOG3D_BINS; ++b) votes[b] = 0;
  long count = 0;

  if (channel == 1 || has_color) {
    __global const int* sr = supports + 8 * s;
    const int slot0 = sr[0], frames = sr[1], sx = sr[2], sy = sr[3], side = sr[4];
    const float near_m = as_float(sr[5]), far_m = as_float(sr[6]);
    __global const ushort* samples = channel == 1 ? ring_depth_cm : ring_intensity;
    const int cx = cell % ADHUC_HOG3D_CELLS_X;
    const int cy = (cell / ADHUC_HOG3D_CELLS_X) % ADHUC_HOG3D_CELLS_Y;
    const int ct = cell / (ADHUC_HOG3D_CELLS_X * ADHUC_HOG3D_CELLS_Y);
    const int t0 = ct * frames / ADHUC_HOG3D_CELLS_T, t1 = (ct + 1) * frames / ADHUC_HOG3D_CELLS_T;
    const int y0 = cy * side / ADHUC_HOG3D_CELLS_Y, y1 = (cy + 1) * side / ADHUC_HOG3D_CELLS_Y;
    const int x0 = cx * side / ADHUC_HOG3D_CELLS_X, x1 = (cx + 1) * side / ADHUC_HOG3D_CELLS_X;
    for (int t = t0; t < t1; ++t) {
      /* frame firstFrame + t is slot0 + t + 1; its neighbours one either side */
      const int prev = (slot0 + t) % capacity;
      const int cur = (slot0 + t + 1) % capacity;
      const int next = (slot0 + t + 2) % capacity;
      for (int y = sy + y0; y < sy + y1; ++y)
        for (int x = sx + x0; x < sx + x1; ++x) {
#define M(slot, xx, yy) \
  masked_sample(samples, ring_depth_m, slot, frame_width, frame_height, xx, yy, near_m, far_m)
          const int gx = M(cur, x + 1, y) - M(cur, x - 1, y);
          const int gy = M(cur, x, y + 1) - M(cur, x, y - 1);
          const int gt = M(next, x, y) - M(prev, x, y);
#undef M
          if (gx == 0 && gy == 0 && gt == 0) continue;
          count += 1;
          const int magnitude = adhuc_isqrt(gx * gx + gy * gy + gt * gt);
          const int t = threshold * magnitude;
          /* normal b + 10 = -normal b: one projection votes both ways */
          for (int b = 0; b < ADHUC_HOG3D_BINS / 2; ++b) {
            const int p = normals[3 * b] * gx + normals[3 * b + 1] * gy + normals[3 * b + 2] * gt;
            votes[b] += max(p - t, 0);
            votes[b + ADHUC_HOG3D_BINS / 2] += max(-p - t, 0);
          }
        }
    }
  }
  __global long* o = out + (long)s * ADHUC_HOG3D_ROW_VALUES + channel * ADHUC_HOG3D_CHANNEL_VALUES +
                     cell * ADHUC_HOG3D_CELL_VALUES;
  for (int b = 0; b < ADHUC_HOG3D_BINS; ++b) o[b] = votes[b];
  o[ADHUC_HOG3D_BINS] = count;
}
