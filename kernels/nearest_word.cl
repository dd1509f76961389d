#pragma OPENCL FP_CONTRACT OFF
/*
 * Nearest codebook word of each descriptor, METHOD.md sec. 5 (the assignment
 * step of k-means and the bag-of-words encoding). Exact integers
 * (kernel_abi.h): the squared distance |x|^2 + |c|^2 - 2 x . c with int32 dot
 * products, so the summation order is free. One work-item per four
 * descriptors (ADHUC_WORD_ROWS), which reads their rows (row-major,
 * contiguous, cache-resident) against the words in blocks of
 * ADHUC_WORD_BLOCK: words are dimension-major in blocks, so one descriptor
 * value meets 16 words in one vector multiply-add, and each block (dims x 16
 * words, 61 KB) is read once for the four. A frame's few descriptors would
 * leave most of the device idle, so the words are also split into chunks
 * (the second dimension): each work-item finds the nearest word of its
 * descriptors in one chunk, and the host takes the nearest over chunks in
 * chunk order (the lowest word index on ties, as the reference). The
 * reference is host/recognition/codebook.cpp:nearestWordReference.
 */
#include "adhuc/kernel_abi.h"

/* Values are at most ADHUC_MAX_WORD_VALUE (1000, checked by the host), so
 * masking them with LOW15 changes nothing; it tells the compiler that each
 * 32-bit product's factors fit in 15 bits, and LLVM's x86 backend then
 * multiplies with vpmaddwd (one micro-op) instead of vpmulld (two, on one
 * port): a frame's encoding 1.12x, k-means' /64 row 1.22x on PoCL
 * (docs/benchmarks.md). */
#if ADHUC_MAX_WORD_VALUE > 0x7fff
#error "nearest_word: the 15-bit mask below would change values"
#endif
#define LOW15 0x7fff

/* x . y over n values of two contiguous rows, 16 at a time. */
inline int dot_rows(__global const ushort* x, __global const ushort* y, const int n)
{
  int16 acc = (int16)(0);
  int d = 0;
  for (; d + 16 <= n; d += 16)
    acc += convert_int16(vload16(0, x + d) & (ushort16)(LOW15)) *
           convert_int16(vload16(0, y + d) & (ushort16)(LOW15));
  int s = acc.s0 + acc.s1 + acc.s2 + acc.s3 + acc.s4 + acc.s5 + acc.s6 + acc.s7 + acc.s8 +
          acc.s9 + acc.sa + acc.sb + acc.sc + acc.sd + acc.se + acc.sf;
  for (; d < n; ++d) s += (int)x[d] * (int)y[d];
  return s;
}

/* The nearest word of ADHUC_WORD_ROWS (kernel_abi.h: 4) descriptors at once
 * (rows i0 .. i0 + 3, the last row repeated past the end and not written):
 * each block of words is read once for all of them, a quarter of the cache
 * traffic of one descriptor per work-item. */
#if ADHUC_WORD_ROWS != 4
#error "nearest_word: four accumulators, one per descriptor"
#endif

__kernel void nearest_word(__global const ushort* restrict descriptors, /* rows x dims */
                           const int rows, const int dims,
                           __global const ushort* restrict words, /* dims x padded */
                           __global const ushort* restrict first_word, /* dims */
                           __global const int* restrict word_norms, /* |c|^2, padded */
                           const int word_count, const int padded,
                           const int chunk_words, /* a multiple of ADHUC_WORD_BLOCK */
                           __global long* restrict out) /* rows x chunks x 2 */
{
  const int i0 = (int)get_global_id(0) * ADHUC_WORD_ROWS;
  const int chunk = (int)get_global_id(1);
  const int chunks = (int)get_global_size(1);
  if (i0 >= rows) return;
  __global const ushort* x[ADHUC_WORD_ROWS];
  int xx[ADHUC_WORD_ROWS];
  long best[ADHUC_WORD_ROWS];
  int best_word[ADHUC_WORD_ROWS];
  for (int r = 0; r < ADHUC_WORD_ROWS; ++r) {
    x[r] = descriptors + (long)min(i0 + r, rows - 1) * dims;
    xx[r] = dot_rows(x[r], x[r], dims);
    best[r] = LONG_MAX;
    best_word[r] = 0;
  }
  const int w_end = min(word_count, (chunk + 1) * chunk_words);
  if (word_count == 1) { /* k-means++ seeding asks one word at a time */
    if (chunk == 0)
      for (int r = 0; r < ADHUC_WORD_ROWS; ++r)
        best[r] = (long)xx[r] + (long)word_norms[0] - 2 * (long)dot_rows(x[r], first_word, dims);
  } else {
    for (int w0 = chunk * chunk_words; w0 < w_end; w0 += ADHUC_WORD_BLOCK) {
      int16 dot0 = (int16)(0), dot1 = (int16)(0), dot2 = (int16)(0), dot3 = (int16)(0);
      for (int d = 0; d < dims; ++d) {
        const int16 w =
            convert_int16(vload16(0, words + (long)d * padded + w0) & (ushort16)(LOW15));
        dot0 += (int)(x[0][d] & LOW15) * w;
        dot1 += (int)(x[1][d] & LOW15) * w;
        dot2 += (int)(x[2][d] & LOW15) * w;
        dot3 += (int)(x[3][d] & LOW15) * w;
      }
      const int n = min(ADHUC_WORD_BLOCK, w_end - w0);
      int dots[ADHUC_WORD_ROWS][ADHUC_WORD_BLOCK];
      vstore16(dot0, 0, dots[0]);
      vstore16(dot1, 0, dots[1]);
      vstore16(dot2, 0, dots[2]);
      vstore16(dot3, 0, dots[3]);
      for (int r = 0; r < ADHUC_WORD_ROWS; ++r)
        for (int k = 0; k < n; ++k) {
          const long dist = (long)xx[r] + (long)word_norms[w0 + k] - 2 * (long)dots[r][k];
          if (dist < best[r]) {
            best[r] = dist;
            best_word[r] = w0 + k;
          }
        }
    }
  }
  for (int r = 0; r < ADHUC_WORD_ROWS && i0 + r < rows; ++r) {
    const long at = 2 * ((long)(i0 + r) * chunks + chunk);
    out[at] = best_word[r];
    out[at + 1] = best[r];
  }
}
