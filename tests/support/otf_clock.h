/* The monotonic clock and a sleep in seconds, for tests that run threads or devices in real
 * time. */
#ifndef OTF_CLOCK_H
#define OTF_CLOCK_H

#include <time.h>

static inline double otf_test_now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static inline void otf_test_sleep_s(double s) {
    struct timespec t;
    t.tv_sec = (time_t)s;
    t.tv_nsec = (long)((s - (double)t.tv_sec) * 1e9);
    nanosleep(&t, NULL);
}

#endif /* OTF_CLOCK_H */
