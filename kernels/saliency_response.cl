#pragma OPENCL FP_CONTRACT OFF
/*
 * The saliency response of METHOD.md eq. (1)-(6) over one affiliation region:
 * temporal Gabor pair on the masked samples of every frame, then the spatial
 * Gaussian on the four even/odd planes, then energy and the channel mix.
 *
 * Frames live in a device ring (one slot per frame, slot = frame mod
 * capacity) uploaded once per frame and shared by every person. Plane
 * layout: plane-major, `height` rows of `pitch` ints (radius + stride +
 * radius rounded up to VW), zero outside the region (the border rule), as
 * in spatial_filter.cl; each
 * spatial work-item computes ADHUC_SPATIAL_VECTOR_WIDTH adjacent outputs.
 *
 * The reference is host/saliency/saliency_response.cpp. Integer sums in any
 * order give the same result; the one rounding per stage is the same shift.
 */
#include "adhuc/kernel_abi.h"

#define VW ADHUC_SPATIAL_VECTOR_WIDTH
#define intV int8
#define longV long8
#define vloadV vload8
#define vstoreV vstore8
#define convert_longV convert_long8

/* eq. (1)-(2), (4)-(5): planes 0/1 intensity even/odd, 2/3 depth even/odd,
 * in Q4. `slots`, `near_m`, `far_m`, `even`, `odd`: one entry per frame
 * t_c - taps/2 .. t_c + taps/2. Each work-item writes VW adjacent padded
 * pixels; rows are `pitch` ints (a multiple of VW). Interior vectors are
 * computed with vector loads and a branch-free mask; vectors that reach
 * past the region's edge, lane by lane. */
inline void temporal_sums(__global const ushort* restrict ring_intensity,
                          __global const ushort* restrict ring_depth_cm,
                          __global const float* restrict ring_depth_m, const int frame_pixels,
                          __constant int* slots, __constant float* near_m, __constant float* far_m,
                          __constant int* even, __constant int* odd, const int taps,
                          const int pixel, const int use_intensity, const int use_depth, int* ie,
                          int* io, int* de, int* d0) {
  for (int i = 0; i < taps; ++i) {
    const int at = slots[i] * frame_pixels + pixel;
    if (!ADHUC_PASSES_THROUGH(ring_depth_m[at], near_m[i], far_m[i])) continue;
    if (use_intensity) {
      const int s = (int)ring_intensity[at];
      *ie += even[i] * s;
      *io += odd[i] * s;
    }
    if (use_depth) {
      const int s = (int)ring_depth_cm[at];
      *de += even[i] * s;
      *d0 += odd[i] * s;
    }
  }
}

__kernel void saliency_temporal(
    __global const ushort* restrict ring_intensity, __global const ushort* restrict ring_depth_cm,
    __global const float* restrict ring_depth_m, const int frame_width, const int frame_pixels,
    __constant int* slots, __constant float* near_m, __constant float* far_m, __constant int* even,
    __constant int* odd, const int taps, const int region_x, const int region_y, const int width,
    const int height, const int pitch, const int radius, const int use_intensity,
    const int use_depth, __global int* restrict planes) {
  const int px0 = (int)get_global_id(0) * VW;
  const int y = (int)get_global_id(1);
  if (px0 >= pitch || y >= height) return;
  const int x0 = px0 - radius;
  const int plane = height * pitch;
  __global int* out = planes + y * pitch + px0;
  const int row = (region_y + y) * frame_width + region_x;
  if (x0 >= 0 && x0 + VW <= width) {
    intV ie = (intV)(0), io = (intV)(0), de = (intV)(0), d0 = (intV)(0);
    for (int i = 0; i < taps; ++i) {
      const int at = slots[i] * frame_pixels + row + x0;
      const float8 z = vload8(0, ring_depth_m + at);
      /* ADHUC_PASSES_THROUGH lane by lane: -1 where it passes, else 0 */
      const intV pass = (z > 0.0f) & (z >= near_m[i]) & (z < far_m[i]);
      if (use_intensity) {
        const intV s = convert_int8(vload8(0, ring_intensity + at)) & pass;
        ie += even[i] * s;
        io += odd[i] * s;
      }
      if (use_depth) {
        const intV s = convert_int8(vload8(0, ring_depth_cm + at)) & pass;
        de += even[i] * s;
        d0 += odd[i] * s;
      }
    }
    vstoreV((ie + ADHUC_TEMPORAL_ROUND) >> ADHUC_TEMPORAL_SHIFT, 0, out);
    vstoreV((io + ADHUC_TEMPORAL_ROUND) >> ADHUC_TEMPORAL_SHIFT, 0, out + plane);
    vstoreV((de + ADHUC_TEMPORAL_ROUND) >> ADHUC_TEMPORAL_SHIFT, 0, out + 2 * plane);
    vstoreV((d0 + ADHUC_TEMPORAL_ROUND) >> ADHUC_TEMPORAL_SHIFT, 0, out + 3 * plane);
    return;
  }
  for (int lane = 0; lane < VW; ++lane) {
    const int x = x0 + lane;
    int ie = 0, io = 0, de = 0, d0 = 0;
    if (x >= 0 && x < width)
      temporal_sums(ring_intensity, ring_depth_cm, ring_depth_m, frame_pixels, slots, near_m, far_m,
                    even, odd, taps, row + x, use_intensity, use_depth, &ie, &io, &de, &d0);
    out[lane] = (ie + ADHUC_TEMPORAL_ROUND) >> ADHUC_TEMPORAL_SHIFT;
    out[plane + lane] = (io + ADHUC_TEMPORAL_ROUND) >> ADHUC_TEMPORAL_SHIFT;
    out[2 * plane + lane] = (de + ADHUC_TEMPORAL_ROUND) >> ADHUC_TEMPORAL_SHIFT;
    out[3 * plane + lane] = (d0 + ADHUC_TEMPORAL_ROUND) >> ADHUC_TEMPORAL_SHIFT;
  }
}

/* eq. (3), x pass on plane first_plane + get_global_id(2), exact int32
 * (|Q4| < 2^15, taps sum to 2^15). Output: `height` + 2 radius rows of
 * `stride` ints per plane, the extra rows zero. */
__kernel void saliency_response_x(__global const int* restrict planes, const int height,
                                  const int stride, const int pitch, __constant int* taps,
                                  const int radius, const int first_plane,
                                  __global int* restrict rows) {
  const int x0 = (int)get_global_id(0) * VW;
  const int py = (int)get_global_id(1);
  const int plane = first_plane + (int)get_global_id(2);
  if (x0 >= stride || py >= height + 2 * radius) return;
  const int y = py - radius;
  intV acc = (intV)(0);
  if (y >= 0 && y < height) {
    __global const int* m = planes + (plane * height + y) * pitch + radius + x0;
    acc = taps[radius] * vloadV(0, m);
    for (int k = 1; k <= radius; ++k)
      acc += taps[radius + k] * (vloadV(0, m - k) + vloadV(0, m + k));
  }
  vstoreV(acc, 0, rows + (plane * (height + 2 * radius) + py) * stride + x0);
}

/* eq. (3) y pass of one plane at one output vector, rounded to Q12. Exact
 * without 64-bit multiplies (slow on most SIMD units): each x-pass value r,
 * |r| < 2^30, is r = 2^16 hi + lo with hi = r >> 16 (|hi| <= 2^14) and
 * lo = r & 0xffff (0 to 2^16 - 1); with taps >= 0 summing to 2^15 both
 * halves' sums stay inside int32, and 2^16 sum t hi + sum t lo, in int64, is
 * the exact sum (as in spatial_filter_y). */
inline longV y_pass(__global const int* rows, const int plane, const int height, const int stride,
                    __constant int* taps, const int radius, const int y, const int x0) {
  __global const int* c = rows + (plane * (height + 2 * radius) + y + radius) * stride + x0;
  const intV mid = vloadV(0, c);
  intV hi = taps[radius] * (mid >> 16), lo = taps[radius] * (mid & 0xffff);
  for (int k = 1; k <= radius; ++k) {
    const intV a = vloadV(0, c - k * stride), b = vloadV(0, c + k * stride);
    hi += taps[radius + k] * ((a >> 16) + (b >> 16));
    lo += taps[radius + k] * ((a & 0xffff) + (b & 0xffff));
  }
  const longV acc = (convert_longV(hi) << 16) + convert_longV(lo);
  return (acc + ADHUC_SPATIAL_ROUND) >> ADHUC_SPATIAL_SHIFT;
}

/* eq. (3) y pass of all four planes, then eq. (6). */
__kernel void saliency_response_y(__global const int* restrict rows, const int height,
                                  const int stride, __constant int* taps, const int radius,
                                  const int alpha, __global long* restrict out) {
  const int x0 = (int)get_global_id(0) * VW;
  const int y = (int)get_global_id(1);
  if (x0 >= stride || y >= height) return;
  longV ei = (longV)(0), ed = (longV)(0);
  if (alpha != ADHUC_ALPHA_ONE) {
    const longV e = y_pass(rows, 0, height, stride, taps, radius, y, x0);
    const longV o = y_pass(rows, 1, height, stride, taps, radius, y, x0);
    ei = e * e + o * o;
  }
  if (alpha != 0) {
    const longV e = y_pass(rows, 2, height, stride, taps, radius, y, x0);
    const longV o = y_pass(rows, 3, height, stride, taps, radius, y, x0);
    ed = e * e + o * o;
  }
  vstoreV((long)(ADHUC_ALPHA_ONE - alpha) * ei + (long)alpha * ed, 0, out + y * stride + x0);
}
