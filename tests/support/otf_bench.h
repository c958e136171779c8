/* What the C benchmarks share: quantiles of a sample (and, through otf_clock.h, the
 * monotonic clock). */
#ifndef OTF_BENCH_H
#define OTF_BENCH_H

#include <math.h>
#include <stdlib.h>

#include "otf_clock.h"

static int otf_bench_by_value(const void *a, const void *b) {
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The q-quantile of v[0..n) (sorted in place), the nearest rank; NaN for no values. */
static inline double otf_bench_quantile(double *v, int n, double q) {
    if (n <= 0) return NAN;
    qsort(v, (size_t)n, sizeof *v, otf_bench_by_value);
    return v[(int)(q * (n - 1) + 0.5)];
}

#endif /* OTF_BENCH_H */
