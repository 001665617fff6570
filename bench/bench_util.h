/*
 * bench_util.h - the helpers the benchmark programs share: a monotonic clock
 * in milliseconds, the median of a few samples, and a reproducible random
 * sequence (Steele, Lea & Flood's SplitMix64, OOPSLA 2014).
 */
#ifndef PH_BENCH_UTIL_H
#define PH_BENCH_UTIL_H

#include <stdlib.h>
#include <string.h>
#include <time.h>

#define BENCH_MAX_SAMPLES 64 /* samples bench_median takes at the most */

static inline double bench_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static inline int bench_cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The median of v[0 .. n), 1 <= n <= BENCH_MAX_SAMPLES (the mean of the two
 * middle ones for even n); v is left as it was. */
static inline double bench_median(const double *v, int n)
{
    double tmp[BENCH_MAX_SAMPLES];
    if (n < 1)
        return 0.0;
    if (n > BENCH_MAX_SAMPLES)
        n = BENCH_MAX_SAMPLES;
    memcpy(tmp, v, (size_t)n * sizeof *v);
    qsort(tmp, (size_t)n, sizeof *tmp, bench_cmp_double);
    return n % 2 ? tmp[n / 2] : 0.5 * (tmp[n / 2 - 1] + tmp[n / 2]);
}

/* The next 64 random bits of the sequence whose state is *s. */
static inline unsigned long long bench_rng_next(unsigned long long *s)
{
    unsigned long long z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* A uniform double in [lo, hi) from 53 random bits. */
static inline double bench_rng_uniform(unsigned long long *s, double lo, double hi)
{
    return lo + (hi - lo) * (double)(bench_rng_next(s) >> 11) * (1.0 / 9007199254740992.0);
}

#endif /* PH_BENCH_UTIL_H */
