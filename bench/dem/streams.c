// How much single-core memory bandwidth a loop gets as the number of arrays it streams grows
// (docs/dem.md section 8, "The 100k cell"): R arrays read and W of them also written back,
// element by element (x_w = x_w + sum of the read arrays, a sweep like the DEM's pass B over
// its structure-of-arrays state), over arrays too large for any cache (the R arrays together
// 640 MB), best of 3; then the same fields stored as one array of records (one stream, the
// same bytes). Counted: 8 B per field read and 8 B more per field written (the write-back; the
// write-allocate read is the read itself). triad.c is the 3-stream end of it.
//
//   gcc -O2 -march=native -o streams bench/dem/streams.c && taskset -c 1 ./streams
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

enum { kMaxArrays = 32 };

int main(void) {
  const size_t total = 80u * 1000u * 1000u;  // doubles over all arrays: 640 MB
  const int reads[] = {2, 4, 8, 16, 24, 32};
  for (size_t c = 0; c < sizeof reads / sizeof reads[0]; c++) {
    const int R = reads[c], W = R / 3 > 0 ? R / 3 : 1;
    const size_t n = total / (size_t)R;
    double* x[kMaxArrays];
    for (int k = 0; k < R; k++) {
      x[k] = malloc(n * sizeof(double));
      if (!x[k]) return 1;
      for (size_t i = 0; i < n; i++) x[k][i] = (double)(k + 1);
    }
    double best = 1e9;
    for (int rep = 0; rep < 3; rep++) {
      const double t0 = now();
      for (size_t i = 0; i < n; i++) {
        double s = 0.0;
        for (int k = 0; k < R; k++) s += x[k][i];
        for (int k = 0; k < W; k++) x[k][i] += 1e-9 * s;
      }
      const double t1 = now();
      if (t1 - t0 < best) best = t1 - t0;
    }
    for (int k = 0; k < R; k++) free(x[k]);
    // The same fields as one array of records (R doubles each, the first W written back): one
    // stream, the same bytes.
    double* rec = malloc(n * (size_t)R * sizeof(double));
    if (!rec) return 1;
    for (size_t i = 0; i < n * (size_t)R; i++) rec[i] = 1.0;
    double best_rec = 1e9;
    for (int rep = 0; rep < 3; rep++) {
      const double t0 = now();
      for (size_t i = 0; i < n; i++) {
        double* e = rec + i * (size_t)R;
        double s = 0.0;
        for (int k = 0; k < R; k++) s += e[k];
        for (int k = 0; k < W; k++) e[k] += 1e-9 * s;
      }
      const double t1 = now();
      if (t1 - t0 < best_rec) best_rec = t1 - t0;
    }
    free(rec);
    printf("%2d fields read, %2d written back: %6.2f GB/s as %2d arrays, %6.2f GB/s as records\n", R,
           W, 8.0 * (double)(R + W) * (double)n / best / 1e9,
           R, 8.0 * (double)(R + W) * (double)n / best_rec / 1e9);
  }
  return 0;
}
