#pragma OPENCL FP_CONTRACT OFF
/*
 * HOG3D gradient binning, METHOD.md sec. 4: the votes of every voxel of a
 * support region's cells into 20 bins plus the gradient count (layout in
 * kernel_abi.h). Frames come from the same device ring as the saliency
 * response. The reference is host/description/hog3d.cpp:hog3dBinningReference.
 *
 * One work-item per (band, support region, channel), a band being the
 * ADHUC_HOG3D_CELLS_X cells of one cell row (cy) and cell frame (ct). It
 * walks the band's rows ADHUC_HOG3D_LANES voxels at a time, one voxel per
 * vector lane (the support's width in lanes, the lanes past it masked off),
 * and keeps int32 sums per lane and bin; those go into their cells' int64
 * bins (each lane's x lies in one cell) before they could overflow. Integer
 * sums in any order: the same votes as the reference's voxel by voxel.
 *
 * supports: 8 ints per region: slot of firstFrame - 1, frames, x, y, side,
 * the window's near and far as float bits, unused.
 */
#include "adhuc/kernel_abi.h"

#define LANES ADHUC_HOG3D_LANES
#if LANES != 16
#error "hog3d_binning: int16 vectors, one voxel per lane"
#endif
#define BINS ADHUC_HOG3D_BINS
#define HALF (ADHUC_HOG3D_BINS / 2)
/* A vote is at most 1024 |g| <= 1024 * 1773 < 2^21, so 1023 rows of votes
 * fit a lane's int32 sum. */
#define FLUSH_ROWS 1023

inline int masked_sample(__global const ushort* samples, __global const float* depth_m,
                         const int slot, const int frame_width, const int frame_height, const int x,
                         const int y, const float near_m, const float far_m) {
  if (x < 0 || y < 0 || x >= frame_width || y >= frame_height) return 0;
  const int at = (slot * frame_height + y) * frame_width + x;
  return ADHUC_PASSES_THROUGH(depth_m[at], near_m, far_m) ? (int)samples[at] : 0;
}

/* Masked samples at x .. x + 15 of row y: vector loads inside the frame,
 * lane by lane where the row leaves it (0 outside, as the reference). */
inline int16 masked_row(__global const ushort* samples, __global const float* depth_m,
                        const int slot, const int frame_width, const int frame_height, const int x,
                        const int y, const float near_m, const float far_m) {
  if (x >= 0 && x + LANES <= frame_width && y >= 0 && y < frame_height) {
    /* ADHUC_PASSES_THROUGH lane by lane: -1 where it passes, else 0 */
    const int at = (slot * frame_height + y) * frame_width + x;
    const float16 z = vload16(0, depth_m + at);
    const int16 pass = (z > 0.0f) & (z >= near_m) & (z < far_m);
    return convert_int16(vload16(0, samples + at)) & pass;
  }
  int v[LANES];
  for (int k = 0; k < LANES; ++k)
    v[k] = masked_sample(samples, depth_m, slot, frame_width, frame_height, x + k, y, near_m,
                         far_m);
  return vload16(0, v);
}

/* floor(sqrt(v)) lane by lane for 0 <= v < 2^22, as adhuc_isqrt, in
 * float: v and every root^2 compared are exact floats (< 2^24), so two
 * corrections each way make a float square root within 3 ulp (OpenCL's
 * bound, far less than one unit here) exact. Float, not integer 0/1
 * corrections: oclgrind 21.10 read 255 for true where a lane comparison
 * was made a 0/1 integer (seen with printf; PoCL read 1), which also rules
 * out counting gradients that way (the count below is fmin(|g|, 1)). */
inline float16 isqrt16(const float16 v) {
  float16 root = trunc(sqrt(v));
  root = select(root, root - 1.0f, root * root > v);
  root = select(root, root - 1.0f, root * root > v);
  root = select(root, root + 1.0f, (root + 1.0f) * (root + 1.0f) <= v);
  root = select(root, root + 1.0f, (root + 1.0f) * (root + 1.0f) <= v);
  return root;
}

/* The lanes' sums into their cells' bins; the sums start again. */
inline void flush(int16* acc, int16* count, const int lane_cell[LANES],
                  long votes[ADHUC_HOG3D_CELLS_X][ADHUC_HOG3D_CELL_VALUES]) {
  int lanes[BINS + 1][LANES];
  for (int b = 0; b < BINS; ++b) vstore16(acc[b], 0, lanes[b]);
  vstore16(*count, 0, lanes[BINS]);
  for (int k = 0; k < LANES; ++k) {
    const int c = lane_cell[k];
    if (c < 0) continue;
    for (int b = 0; b <= BINS; ++b) votes[c][b] += lanes[b][k];
  }
  for (int b = 0; b < BINS; ++b) acc[b] = (int16)(0);
  *count = (int16)(0);
}

__kernel void hog3d_binning(__global const ushort* restrict ring_intensity,
                            __global const ushort* restrict ring_depth_cm,
                            __global const float* restrict ring_depth_m, const int frame_width,
                            const int frame_height, const int capacity,
                            __global const int* restrict supports, const int support_count,
                            __constant int* normals, const int threshold, const int has_color,
                            __global long* restrict out) {
  const int band = (int)get_global_id(0);
  const int s = (int)get_global_id(1);
  const int channel = (int)get_global_id(2);
  if (band >= ADHUC_HOG3D_BANDS || s >= support_count || channel >= 2)
    return;
  long votes[ADHUC_HOG3D_CELLS_X][ADHUC_HOG3D_CELL_VALUES];
  for (int c = 0; c < ADHUC_HOG3D_CELLS_X; ++c)
    for (int b = 0; b < ADHUC_HOG3D_CELL_VALUES; ++b) votes[c][b] = 0;
  const int cy = band % ADHUC_HOG3D_CELLS_Y, ct = band / ADHUC_HOG3D_CELLS_Y;

  if (channel == 1 || has_color) {
    __global const int* sr = supports + 8 * s;
    const int slot0 = sr[0], frames = sr[1], sx = sr[2], sy = sr[3], side = sr[4];
    const float near_m = as_float(sr[5]), far_m = as_float(sr[6]);
    __global const ushort* samples = channel == 1 ? ring_depth_cm : ring_intensity;
    const int t0 = ct * frames / ADHUC_HOG3D_CELLS_T, t1 = (ct + 1) * frames / ADHUC_HOG3D_CELLS_T;
    const int y0 = cy * side / ADHUC_HOG3D_CELLS_Y, y1 = (cy + 1) * side / ADHUC_HOG3D_CELLS_Y;
    int16 acc[BINS];
    for (int b = 0; b < BINS; ++b) acc[b] = (int16)(0);
    int16 count = (int16)(0);
    for (int xb = 0; xb < side; xb += LANES) {
      int lane_cell[LANES]; /* the cell of the lane's x; -1 past the support */
      int in_support[LANES];
      for (int k = 0; k < LANES; ++k) {
        const int x = xb + k;
        int c = -1;
        for (int cx = 0; cx < ADHUC_HOG3D_CELLS_X; ++cx)
          if (x >= cx * side / ADHUC_HOG3D_CELLS_X && x < (cx + 1) * side / ADHUC_HOG3D_CELLS_X)
            c = cx;
        lane_cell[k] = c;
        in_support[k] = x < side ? -1 : 0;
      }
      const int16 live = vload16(0, in_support);
      int rows = 0;
      for (int t = t0; t < t1; ++t) {
        /* frame firstFrame + t is slot0 + t + 1; its neighbours one either side */
        const int prev = (slot0 + t) % capacity;
        const int cur = (slot0 + t + 1) % capacity;
        const int next = (slot0 + t + 2) % capacity;
        const int x = sx + xb;
        for (int y = sy + y0; y < sy + y1; ++y) {
#define M(slot, xx, yy) \
  masked_row(samples, ring_depth_m, slot, frame_width, frame_height, xx, yy, near_m, far_m)
          const int16 gx = (M(cur, x + 1, y) - M(cur, x - 1, y)) & live;
          const int16 gy = (M(cur, x, y + 1) - M(cur, x, y - 1)) & live;
          const int16 gt = (M(next, x, y) - M(prev, x, y)) & live;
#undef M
          const float16 magnitude = isqrt16(convert_float16(gx * gx + gy * gy + gt * gt));
          count += convert_int16(fmin(magnitude, 1.0f)); /* 1 where a gradient */
          const int16 th = threshold * convert_int16(magnitude);
          /* normal b + 10 = -normal b: one projection votes both ways */
          for (int b = 0; b < HALF; ++b) {
            const int16 p = normals[3 * b] * gx + normals[3 * b + 1] * gy + normals[3 * b + 2] * gt;
            acc[b] += max(p - th, (int16)(0));
            acc[b + HALF] += max(-p - th, (int16)(0));
          }
          if (++rows == FLUSH_ROWS) {
            flush(acc, &count, lane_cell, votes);
            rows = 0;
          }
        }
      }
      flush(acc, &count, lane_cell, votes);
    }
  }
  for (int cx = 0; cx < ADHUC_HOG3D_CELLS_X; ++cx) {
    const int cell = (ct * ADHUC_HOG3D_CELLS_Y + cy) * ADHUC_HOG3D_CELLS_X + cx;
    __global long* o = out + (long)s * ADHUC_HOG3D_ROW_VALUES +
                       channel * ADHUC_HOG3D_CHANNEL_VALUES + cell * ADHUC_HOG3D_CELL_VALUES;
    for (int b = 0; b < ADHUC_HOG3D_CELL_VALUES; ++b) o[b] = votes[cx][b];
  }
}
