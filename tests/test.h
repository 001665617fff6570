/*
 * test.h - the tiny harness every test executable uses. Each CHECK states a
 * property; a failing one prints the file, line and expression (with values
 * for the _EQ/_NEAR forms) and the executable exits non-zero at the end.
 *
 *   static void test_something(void) { CHECK(x == 1); CHECK_NEAR(a, b, 1e-6); }
 *   int main(void) { RUN(test_something); return test_report(); }
 */
#ifndef PH_TEST_H
#define PH_TEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int test_failures_;
static int test_checks_;
static const char *test_current_ = "";

#define CHECK(cond) do { \
    test_checks_++; \
    if (!(cond)) { \
        test_failures_++; \
        fprintf(stderr, "%s:%d: %s: CHECK(%s) failed\n", __FILE__, __LINE__, test_current_, #cond); \
    } \
} while (0)

#define CHECK_EQ_INT(a, b) do { \
    long long va_ = (long long)(a), vb_ = (long long)(b); \
    test_checks_++; \
    if (va_ != vb_) { \
        test_failures_++; \
        fprintf(stderr, "%s:%d: %s: %s == %s failed: %lld != %lld\n", __FILE__, __LINE__, \
                test_current_, #a, #b, va_, vb_); \
    } \
} while (0)

#define CHECK_NEAR(a, b, tol) do { \
    double va_ = (double)(a), vb_ = (double)(b), vt_ = (double)(tol); \
    test_checks_++; \
    if (!(fabs(va_ - vb_) <= vt_)) { \
        test_failures_++; \
        fprintf(stderr, "%s:%d: %s: |%s - %s| <= %g failed: %.9g vs %.9g\n", __FILE__, \
                __LINE__, test_current_, #a, #b, vt_, va_, vb_); \
    } \
} while (0)

#define CHECK_STR_CONTAINS(haystack, needle) do { \
    const char *h_ = (haystack), *n_ = (needle); \
    test_checks_++; \
    if (!h_ || !strstr(h_, n_)) { \
        test_failures_++; \
        fprintf(stderr, "%s:%d: %s: \"%s\" does not contain \"%s\"\n", __FILE__, __LINE__, \
                test_current_, h_ ? h_ : "(null)", n_); \
    } \
} while (0)

#define RUN(fn) do { test_current_ = #fn; fn(); } while (0)

static inline int test_report(void)
{
    printf("%d checks, %d failed\n", test_checks_, test_failures_);
    return test_failures_ ? 1 : 0;
}

/* A small deterministic generator (splitmix64) so that random tests replay. */
static inline unsigned long long test_rng_next(unsigned long long *s)
{
    unsigned long long z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* Uniform in [lo, hi). */
static inline double test_rng_uniform(unsigned long long *s, double lo, double hi)
{
    return lo + (hi - lo) * (double)(test_rng_next(s) >> 11) * (1.0 / 9007199254740992.0);
}

#endif /* PH_TEST_H */
