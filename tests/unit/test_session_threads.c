/* The session's threads (otforce/session.h, "Thread safety"): a haptic thread ticking, a
 * camera thread handing in frames, and a control thread engaging, clutching, draining the
 * events and reading the summary and the spheres, all at once. Under ThreadSanitizer this
 * is the race test of the lock-free paths (the stage history, the event queue, the
 * outcome); in every build it checks that the force stays finite and capped and that the
 * event sequence only grows. */
#include <math.h>
#include <pthread.h>
#include <time.h>

#include "otf_test.h"

/* The test's own shared clock and stop flag, under a lock (they are not under test). */
static otf_session *session;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static double clock_s = 100.0;
static int done;
static int frames_sent; /* by the camera thread */

static double now_s(double advance) {
    double t;
    pthread_mutex_lock(&lock);
    clock_s += advance;
    t = clock_s;
    pthread_mutex_unlock(&lock);
    return t;
}

static int finished(int set) {
    int d;
    pthread_mutex_lock(&lock);
    if (set) done = 1;
    d = done;
    pthread_mutex_unlock(&lock);
    return d;
}

static int frames_so_far(int add) {
    int n;
    pthread_mutex_lock(&lock);
    frames_sent += add;
    n = frames_sent;
    pthread_mutex_unlock(&lock);
    return n;
}

/* Every 1000 ticks the haptic thread waits (at most 10 s) for another frame the session
 * took from the camera thread: on an idle machine 20 000 unpaced ticks take a few
 * milliseconds, and the camera thread might not run at all before they end (3 frames in
 * one CI run), so no frame would arrive while ticks are being made. */
static int wait_for_frame(int at_least) {
    int waited_ms = 0;
    while (frames_so_far(0) < at_least) {
        struct timespec nap = {0, 1000000};
        if (++waited_ms > 10000) return 0;
        nanosleep(&nap, NULL);
    }
    return 1;
}

static void *haptic(void *unused) {
    int k;
    (void)unused;
    for (k = 0; k < 20000; ++k) {
        otf_session_input in;
        otf_session_output out;
        double f;
        if (k % 1000 == 0 && !wait_for_frame(k / 1000 + 1)) {
            finished(1);
            return (void *)2;
        }
        memset(&in, 0, sizeof in);
        in.struct_size = sizeof in;
        in.time_s = now_s(0.001);
        in.stylus_mm[0] = 5 * sin(0.002 * k);
        in.buttons = k % 997 < 3;
        in.stage_measured = k % 50 == 0;
        in.stage_measured_um[0] = in.stage_measured_um[1] = in.stage_measured_um[2] = 40;
        out.struct_size = sizeof out;
        otf_session_tick(&out, session, &in);
        f = sqrt(out.force_N[0] * out.force_N[0] + out.force_N[1] * out.force_N[1] + out.force_N[2] * out.force_N[2]);
        if (!(f <= 2.0 + 1e-12)) return (void *)1;
    }
    finished(1);
    return NULL;
}

static void *camera(void *unused) {
    otf_sphere s[3];
    int k;
    (void)unused;
    memset(s, 0, sizeof s);
    for (k = 0; k < 3; ++k) {
        s[k].struct_size = sizeof s[k];
        s[k].radius_px = 8.75;
        s[k].kind = k == 1 ? OTF_SPHERE_ANCHOR : OTF_SPHERE_MOBILE;
    }
    s[0].x_px = s[0].y_px = 80; /* at the beam */
    while (!finished(0)) {
        size_t n = 0;
        double stage[3];
        const double t = now_s(0);
        if (otf_session_stage_at(stage, session, t) != OTF_OK) return (void *)1;
        s[1].x_px = (-24 + stage[0]) / 0.2;
        s[1].y_px = (-30 + stage[1]) / 0.2;
        s[2].x_px = (-17 + stage[0]) / 0.2;
        s[2].y_px = (-20 + stage[1]) / 0.2;
        /* A frame can be refused (exposed more than max_latency_s before the newest tick,
         * when the haptic thread ran on meanwhile); only a taken one counts. */
        if (otf_session_detections(&n, session, s, 3, sizeof s[0], 160, 160, t, NULL) == OTF_OK) frames_so_far(1);
    }
    return NULL;
}

static void *control(void *unused) {
    uint64_t last = 0;
    int k = 0;
    (void)unused;
    while (!finished(0)) {
        otf_session_event events[32];
        otf_session_summary summary;
        int32_t ids[16];
        size_t n = 0, i;
        char text[128];
        otf_session_events(events, 32, &n, session, sizeof events[0]);
        for (i = 0; i < n; ++i) {
            if (events[i].sequence <= last) return (void *)1;
            last = events[i].sequence;
        }
        summary.struct_size = sizeof summary;
        otf_session_get_summary(&summary, session);
        otf_session_spheres(ids, NULL, NULL, NULL, NULL, 16, &n, session);
        otf_session_outcome_copy(text, sizeof text, session);
        if (++k % 50 == 0) otf_session_engage(session);
        if (k % 170 == 0) otf_session_disengage(session);
    }
    return NULL;
}

START_TEST(three_threads_at_once) {
    otf_session_options o;
    const double start[3] = {40, 40, 40}, goal[3] = {-20, -20, 1.925};
    otf_sphere bead;
    size_t n = 0;
    pthread_t threads[3];
    void *result;
    int k;
    OTF_ASSERT_OK(otf_session_options_init(&o, sizeof o));
    o.beam_camera_um[0] = o.beam_camera_um[1] = 16;
    o.beam_camera_um[2] = 41.925;
    o.max_tick_gap_s = 10; /* the threads share two cores: scheduling is no fault here */
    o.camera_stale_s = 10;
    OTF_ASSERT_OK(otf_session_new(&session, start, &o));
    memset(&bead, 0, sizeof bead);
    bead.struct_size = sizeof bead;
    bead.x_px = bead.y_px = 80;
    bead.radius_px = 8.75;
    for (k = 0; k < 3; ++k) OTF_ASSERT_OK(otf_session_detections(&n, session, &bead, 1, sizeof bead, 160, 160, 100.0, NULL));
    OTF_ASSERT_OK(otf_session_set_goal(session, 0, goal));
    ck_assert_int_eq(pthread_create(&threads[0], NULL, haptic, NULL), 0);
    ck_assert_int_eq(pthread_create(&threads[1], NULL, camera, NULL), 0);
    ck_assert_int_eq(pthread_create(&threads[2], NULL, control, NULL), 0);
    for (k = 0; k < 3; ++k) {
        ck_assert_int_eq(pthread_join(threads[k], &result), 0);
        ck_assert_msg(result != (void *)2, "the camera thread sent no frame in 10 s");
        ck_assert_msg(result == NULL, "thread %d found a broken invariant", k);
    }
    OTF_ASSERT_OK(otf_session_finish(session, OTF_FINISH_TIME_LIMIT));
    {
        otf_session_summary s;
        s.struct_size = sizeof s;
        OTF_ASSERT_OK(otf_session_get_summary(&s, session));
        ck_assert_uint_eq(s.ticks, 20000);
        ck_assert_uint_ge(s.frames, 3 + 20); /* the three before the threads, one per 1000 ticks */
        ck_assert_int_ne(s.outcome, OTF_OUTCOME_RUNNING);
    }
    otf_session_free(session);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("session_threads");
    TCase *tc = tcase_create("threads");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, three_threads_at_once);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
