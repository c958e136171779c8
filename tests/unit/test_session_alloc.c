/* otf_session_tick() never allocates (otforce/session.h): malloc, calloc and realloc of the
 * whole process are counted while 10^5 ticks run with engages, the clutch, faults, late
 * ticks, events and a full event queue. glibc's own allocator does the work; the count
 * cannot see allocations under a sanitizer's allocator, so the test is left out there. */
#include <math.h>
#include <stddef.h>

#include "otf_test.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define OTF_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define OTF_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef OTF_COUNT_ALLOCATIONS
#define OTF_COUNT_ALLOCATIONS 1
#endif

#if OTF_COUNT_ALLOCATIONS
extern void *__libc_malloc(size_t size);
extern void *__libc_calloc(size_t count, size_t size);
extern void *__libc_realloc(void *pointer, size_t size);
static volatile int counting;
static volatile long allocations;
void *malloc(size_t size) {
    if (counting) ++allocations;
    return __libc_malloc(size);
}
void *calloc(size_t count, size_t size) {
    if (counting) ++allocations;
    return __libc_calloc(count, size);
}
void *realloc(void *pointer, size_t size) {
    if (counting) ++allocations;
    return __libc_realloc(pointer, size);
}
#endif

START_TEST(ticks_never_allocate) {
    otf_session *s = NULL;
    otf_session_options o;
    const double start[3] = {40, 40, 40}, goal[3] = {10, 10, 1.925};
    otf_sphere bead;
    size_t n = 0;
    int k, finite = 1;
    double t = 10.0;
    OTF_ASSERT_OK(otf_session_options_init(&o, sizeof o));
    o.beam_camera_um[0] = 16;
    o.beam_camera_um[1] = 16;
    o.beam_camera_um[2] = 41.925;
    OTF_ASSERT_OK(otf_session_new(&s, start, &o));
    memset(&bead, 0, sizeof bead);
    bead.struct_size = sizeof bead;
    bead.x_px = 80;
    bead.y_px = 80;
    bead.radius_px = 8.75;
    bead.kind = OTF_SPHERE_MOBILE;
    for (k = 0; k < 3; ++k) OTF_ASSERT_OK(otf_session_detections(&n, s, &bead, 1, sizeof bead, 160, 160, t, NULL));
    OTF_ASSERT_OK(otf_session_set_goal(s, 0, goal));
    /* A camera frame now and then would allocate (the frame path may); a stale camera is
     * one more fault for the ticks to handle. */
#if OTF_COUNT_ALLOCATIONS
    counting = 1;
#endif
    for (k = 0; k < 100000; ++k) {
        otf_session_input in;
        otf_session_output out;
        memset(&in, 0, sizeof in);
        in.struct_size = sizeof in;
        t += k % 5000 == 4999 ? 0.07 : k % 997 == 0 ? 0.02 : 0.001;
        in.time_s = t;
        in.stylus_mm[0] = 10 * sin(0.001 * k);
        in.stylus_mm[1] = 10 * cos(0.0013 * k);
        in.buttons = k % 1000 < 3 ? 1 : 0;
        in.haptic_age_s = k % 700 < 5 ? 0.02 : 0.0;
        in.stage_measured = k % 50 == 0;
        in.stage_measured_um[0] = in.stage_measured_um[1] = in.stage_measured_um[2] = 40;
        if (k % 3000 == 1500) otf_session_disengage(s);
        if (k % 2000 == 100) otf_session_engage(s);
        out.struct_size = sizeof out;
        otf_session_tick(&out, s, &in);
        finite &= isfinite(out.force_N[0]) != 0; /* Check's own asserts allocate */
    }
#if OTF_COUNT_ALLOCATIONS
    counting = 0;
    ck_assert_int_eq(allocations, 0);
#endif
    ck_assert(finite);
    otf_session_free(s);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("session_alloc");
    TCase *tc = tcase_create("alloc");
    tcase_set_timeout(tc, 120); /* 10^5 ticks; slow under a sanitizer on a loaded machine */
    tcase_add_test(tc, ticks_never_allocate);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
