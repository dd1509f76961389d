#pragma OPENCL FP_CONTRACT OFF
/*
 * Nearest codebook word of each descriptor, METHOD.md sec. 5 (the assignment
 * step of k-means and the bag-of-words encoding). Exact integers
 * (kernel_abi.h): the squared distance |x|^2 + |c|^2 - 2 x . c with int32 dot
 * products. One work-item per descriptor; descriptors dimension-major (lanes
 * of a work-group read adjacent descriptors), words dimension-major in
 * blocks of ADHUC_WORD_BLOCK, so one descriptor value meets 16 words at a
 * time. The reference is host/recognition/codebook.cpp:nearestWordReference.
 */
#include "adhuc/kernel_abi.h"

__kernel void nearest_word(__global const ushort* restrict descriptors, /* dims x rows */
                           const int rows, const int dims,
                           __global const ushort* restrict words, /* dims x padded */
                           __global const int* restrict word_norms, /* |c|^2, padded */
                           const int word_count, const int padded,
                           __global long* restrict out) /* rows x 2 */
{
  const int i = (int)get_global_id(0);
  if (i >= rows) return;
  int xx = 0;
  for (int d = 0; d < dims; ++d) {
    const int v = (int)descriptors[d * rows + i];
    xx += v * v;
  }
  long best = LONG_MAX;
  int best_word = 0;
  if (word_count == 1) { /* k-means++ seeding asks one word at a time */
    int dot = 0;
    for (int d = 0; d < dims; ++d) dot += (int)descriptors[d * rows + i] * (int)words[d * padded];
    out[2 * i] = 0;
    out[2 * i + 1] = (long)xx + (long)word_norms[0] - 2 * (long)dot;
    return;
  }
  for (int w0 = 0; w0 < word_count; w0 += ADHUC_WORD_BLOCK) {
    int16 dot = (int16)(0);
    for (int d = 0; d < dims; ++d) {
      const int v = (int)descriptors[d * rows + i];
      dot += v * convert_int16(vload16(0, words + d * padded + w0));
    }
    const int n = min(ADHUC_WORD_BLOCK, word_count - w0);
    int dots[ADHUC_WORD_BLOCK];
    vstore16(dot, 0, dots);
    for (int k = 0; k < n; ++k) {
      const long dist = (long)xx + (long)word_norms[w0 + k] - 2 * (long)dots[k];
      if (dist < best) {
        best = dist;
        best_word = w0 + k;
      }
    }
  }
  out[2 * i] = best_word;
  out[2 * i + 1] = best;
}
