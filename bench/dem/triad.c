// The machine's single-core memory bandwidth, to hold the DEM's traffic against (docs/dem.md
// section 8, "The 100k cell: latency, not bandwidth"): a STREAM-like triad a = b + 3 c over
// three arrays of 40 M doubles (320 MB each, far beyond any cache), and a read-only sum, best
// of 5 each. The triad's figure counts 24 B per element (no write-allocate).
//
//   gcc -O2 -march=native -o triad bench/dem/triad.c && taskset -c 1 ./triad
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(void) {
  const size_t n = 40u * 1000u * 1000u;
  double* a = malloc(n * sizeof *a);
  double* b = malloc(n * sizeof *b);
  double* c = malloc(n * sizeof *c);
  if (!a || !b || !c) return 1;
  for (size_t i = 0; i < n; i++) a[i] = 0.0, b[i] = 1.0, c[i] = 2.0;
  double best_triad = 1e9, best_read = 1e9, keep = 0.0;
  for (int r = 0; r < 5; r++) {
    double t0 = now();
    for (size_t i = 0; i < n; i++) a[i] = b[i] + 3.0 * c[i];
    double t1 = now();
    if (t1 - t0 < best_triad) best_triad = t1 - t0;
    t0 = now();
    double s = 0.0;
    for (size_t i = 0; i < n; i++) s += a[i];
    t1 = now();
    keep += s;  // (so that the sum is not optimised away)
    if (t1 - t0 < best_read) best_read = t1 - t0;
  }
  printf("triad %.2f GB/s (24 B per element), read %.2f GB/s (checksum %g)\n",
         24.0 * (double)n / best_triad / 1e9, 8.0 * (double)n / best_read / 1e9, keep);
  free(a);
  free(b);
  free(c);
  return 0;
}
