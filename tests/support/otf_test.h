/* Helpers shared by the C tests: a seeded generator for property tests, and the checks
 * every bad-input case makes. */
#ifndef OTF_TEST_H
#define OTF_TEST_H

#include <check.h>
#include <stdint.h>
#include <string.h>

#include "otforce/otforce.h"

/* SplitMix64: small, seedable and the same on every machine, so a failing property
 * reproduces from its seed. */
typedef struct otf_test_rng {
    uint64_t state;
} otf_test_rng;

static inline uint64_t otf_test_next(otf_test_rng *rng) {
    uint64_t z = (rng->state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* Uniform in [lo, hi). */
static inline double otf_test_uniform(otf_test_rng *rng, double lo, double hi) {
    return lo + (hi - lo) * (double)(otf_test_next(rng) >> 11) * (1.0 / 9007199254740992.0);
}

/* Where the thread's last message is read; the driver tests point it at
 * otf_drivers_last_error, libotforce_drivers' own. */
#ifndef OTF_TEST_LAST_ERROR
#define OTF_TEST_LAST_ERROR otf_last_error
#endif

/* A call failed as it should: the expected status, and a message on this thread that
 * names `fragment` (a parameter name, usually). */
#define OTF_ASSERT_FAILS(call, expected_status, fragment)                               \
    do {                                                                                \
        int otf_status_ = (call);                                                       \
        ck_assert_msg(otf_status_ == (expected_status), "%s returned %d (%s), not %d", \
                      #call, otf_status_, otf_strerror(otf_status_), (expected_status)); \
        ck_assert_msg(strstr(OTF_TEST_LAST_ERROR(), (fragment)) != NULL,                \
                      "message of %s is \"%s\"; it should name \"%s\"", #call,          \
                      OTF_TEST_LAST_ERROR(), (fragment));                               \
    } while (0)

#define OTF_ASSERT_OK(call)                                                             \
    do {                                                                                \
        int otf_status_ = (call);                                                       \
        ck_assert_msg(otf_status_ == OTF_OK, "%s returned %d (%s): %s", #call,          \
                      otf_status_, otf_strerror(otf_status_), OTF_TEST_LAST_ERROR());   \
    } while (0)

/* ck_assert_msg for loops of a million iterations: Check's own macros report every passing
 * assertion to the runner process, which would dominate the run time. */
#define OTF_REQUIRE(condition, ...)                 \
    do {                                            \
        if (!(condition)) ck_abort_msg(__VA_ARGS__); \
    } while (0)

/* Runs a suite and turns its result into an exit code. */
static inline int otf_test_run(Suite *suite) {
    SRunner *runner = srunner_create(suite);
    int failed;
    srunner_run_all(runner, CK_NORMAL);
    failed = srunner_ntests_failed(runner);
    srunner_free(runner);
    return failed == 0 ? 0 : 1;
}

#endif /* OTF_TEST_H */
