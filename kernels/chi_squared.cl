#pragma OPENCL FP_CONTRACT OFF
/*
 * Chi-squared distances between two sets of histograms, METHOD.md sec. 5:
 * each pair's bins summed in increasing order with the float operations
 * kernel_abi.h fixes (the build asks for correctly rounded division;
 * contraction is off), so the result is the reference's to the bit. The
 * reference is host/recognition/chi_squared.cpp.
 *
 * A work-item takes one row of a and ADHUC_CHI_ROWS (kernel_abi.h: 8)
 * consecutive rows of b,
 * one vector lane per row: every lane runs the reference's sum for its pair
 * (the bin's term added where x + y > 0, the same value selected), and the
 * row of a is read once for all of them. Rows past the end of b repeat its
 * last row in their lanes and are not written.
 */
#include "adhuc/kernel_abi.h"

#if ADHUC_CHI_ROWS != 8
#error "chi_squared: one float8 lane per row of b"
#endif

__kernel void chi_squared(__global const float* restrict a, const int a_rows,
                          __global const float* restrict b, const int b_rows, const int bins,
                          __global float* restrict out) /* a_rows x b_rows */
{
  const int j0 = (int)get_global_id(0) * ADHUC_CHI_ROWS;
  const int i = (int)get_global_id(1);
  if (i >= a_rows || j0 >= b_rows) return;
  __global const float* x = a + (long)i * bins;
  const int8 rows = min((int8)(j0) + (int8)(0, 1, 2, 3, 4, 5, 6, 7), (int8)(b_rows - 1));
  __global const float* y0 = b + (long)rows.s0 * bins;
  __global const float* y1 = b + (long)rows.s1 * bins;
  __global const float* y2 = b + (long)rows.s2 * bins;
  __global const float* y3 = b + (long)rows.s3 * bins;
  __global const float* y4 = b + (long)rows.s4 * bins;
  __global const float* y5 = b + (long)rows.s5 * bins;
  __global const float* y6 = b + (long)rows.s6 * bins;
  __global const float* y7 = b + (long)rows.s7 * bins;
  float8 d = (float8)(0.0f);
  for (int k = 0; k < bins; ++k) {
    const float8 xv = (float8)(x[k]);
    const float8 yv = (float8)(y0[k], y1[k], y2[k], y3[k], y4[k], y5[k], y6[k], y7[k]);
    const float8 s = xv + yv;
    const float8 diff = xv - yv;
    const float8 num = diff * diff;
    d = select(d, d + num / s, s > 0.0f);
  }
  float r[ADHUC_CHI_ROWS];
  vstore8(d, 0, r);
  __global float* o = out + (long)i * b_rows;
  for (int l = 0; l < ADHUC_CHI_ROWS && j0 + l < b_rows; ++l) o[j0 + l] = r[l];
}
