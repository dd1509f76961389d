#pragma OPENCL FP_CONTRACT OFF
/*
 * Chi-squared distances between two sets of histograms, METHOD.md sec. 5:
 * one work-item per (row of a, row of b), bins summed in increasing order
 * with the float operations kernel_abi.h fixes (the build asks for correctly
 * rounded division; contraction is off), so the result is the reference's
 * to the bit. The reference is host/recognition/chi_squared.cpp.
 */
#include "adhuc/kernel_abi.h"

__kernel void chi_squared(__global const float* restrict a, const int a_rows,
                          __global const float* restrict b, const int b_rows, const int bins,
                          __global float* restrict out) /* a_rows x b_rows */
{
  const int j = (int)get_global_id(0);
  const int i = (int)get_global_id(1);
  if (i >= a_rows || j >= b_rows) return;
  __global const float* x = a + (long)i * bins;
  __global const float* y = b + (long)j * bins;
  float d = 0.0f;
  for (int k = 0; k < bins; ++k) {
    const float s = x[k] + y[k];
    if (s > 0.0f) {
      const float diff = x[k] - y[k];
      const float num = diff * diff;
      d = d + num / s;
    }
  }
  out[(long)i * b_rows + j] = d;
}
