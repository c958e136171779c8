/* The calls otforce documents as safe across threads, made at the same time from the
 * threads a rig runs: a 1 kHz haptic thread, a camera thread, the stage's stream thread and
 * a monitor that reads status and messages (LabVIEW may switch threads between two calls).
 * Each case checks what must hold whatever the interleaving; under the tsan preset any data
 * race or lock-order inversion in these calls fails the case too (label threads). */
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "otforce/drivers.h"
#include "otforce/otforce.h"

/* Both libraries' thread messages: the cases call each. */
static const char *last_errors(void) {
    static __thread char text[1200];
    snprintf(text, sizeof text, "libotforce: '%s'; drivers: '%s'", otf_last_error(),
             otf_drivers_last_error());
    return text;
}
#define OTF_TEST_LAST_ERROR last_errors
#include "otf_clock.h"
#include "otf_emu.h"
#include "otf_scenes.h"

/* The flags threads hand each other: atomics, as a rig's would be. */
static void set_flag(int *flag) { __atomic_store_n(flag, 1, __ATOMIC_SEQ_CST); }
static int flag_set(const int *flag) { return __atomic_load_n(flag, __ATOMIC_SEQ_CST); }

static void start_thread(pthread_t *thread, void *(*run)(void *), void *arg) {
    ck_assert_int_eq(pthread_create(thread, NULL, run, arg), 0);
}

static void join_thread(pthread_t thread) { ck_assert_int_eq(pthread_join(thread, NULL), 0); }

/* --- the stage: stream targets, readers, and a stop and restart under both ------------- */

typedef struct stage_job {
    otf_stage *stage;
    double travel[6]; /* min xyz, then max xyz */
    int stop; /* set by the main thread once the restarted stream has moved */
    int done;
    long accepted;
} stage_job;

static void *stream_targets(void *arg) {
    stage_job *job = (stage_job *)arg;
    otf_test_rng rng = {5};
    int i, k;
    /* Until told to stop, not a fixed count: a fixed count could all be spent before the
     * restart on a fast machine, or before the stop on a slow one. */
    for (i = 0; !flag_set(&job->stop); ++i) {
        double target[3];
        int status;
        for (k = 0; k < 3; ++k) target[k] = otf_test_uniform(&rng, job->travel[k], job->travel[3 + k]);
        status = otf_stage_stream_target(job->stage, target);
        /* Refused only in the moment between the main thread's stop and restart. */
        OTF_REQUIRE(status == OTF_OK || status == OTF_E_INVALID_ARG, "stream_target: %d (%s)", status,
                    last_errors());
        if (status == OTF_OK) ++job->accepted;
        if (i % 8 == 0) otf_test_sleep_s(0.0002);
    }
    set_flag(&job->done);
    return NULL;
}

static void *watch_stage(void *arg) {
    stage_job *job = (stage_job *)arg;
    while (!flag_set(&job->done)) {
        uint64_t targets, moves, superseded;
        int32_t fault = -1;
        double p[3];
        char message[256];
        int k;
        OTF_REQUIRE(otf_stage_stream_stats(&targets, &moves, &superseded, job->stage) == OTF_OK, "stats");
        OTF_REQUIRE(moves + superseded <= targets, "%llu moves + %llu superseded > %llu targets",
                    (unsigned long long)moves, (unsigned long long)superseded, (unsigned long long)targets);
        OTF_REQUIRE(otf_stage_fault(&fault, job->stage) == OTF_OK && fault == OTF_OK, "fault %d", fault);
        OTF_REQUIRE(otf_stage_position(p, 1, job->stage) == OTF_OK, "position");
        OTF_REQUIRE(otf_stage_last_good_position(p, 1, job->stage) == OTF_OK, "last good position");
        for (k = 0; k < 3; ++k)
            OTF_REQUIRE(p[k] >= job->travel[k] && p[k] <= job->travel[3 + k], "outside the travel");
        OTF_REQUIRE(otf_stage_last_error_copy(message, sizeof message, job->stage) >= 0, "message");
    }
    return NULL;
}

START_TEST(stage_stream_beside_readers_stop_and_restart) {
    stage_job job;
    pthread_t streamer, watcher;
    uint64_t targets, moves, superseded;
    memset(&job, 0, sizeof job);
    OTF_ASSERT_OK(otf_stage_open(&job.stage, "sim:?slew_um_s=1000", NULL));
    OTF_ASSERT_OK(otf_stage_travel(job.travel, 2, job.stage));
    OTF_ASSERT_OK(otf_stage_stream_start(job.stage));
    start_thread(&streamer, stream_targets, &job);
    start_thread(&watcher, watch_stage, &job);
    otf_test_sleep_s(0.1);
    OTF_ASSERT_OK(otf_stage_stream_stop(job.stage)); /* while targets keep coming */
    otf_test_sleep_s(0.01);
    OTF_ASSERT_OK(otf_stage_stream_start(job.stage));
    /* The restarted stream must move again while targets keep coming (bounded wait). */
    {
        double waited_s = 0;
        do {
            otf_test_sleep_s(0.01);
            waited_s += 0.01;
            OTF_ASSERT_OK(otf_stage_stream_stats(&targets, &moves, &superseded, job.stage));
        } while (moves < 3 && waited_s < 10);
    }
    set_flag(&job.stop);
    join_thread(streamer);
    join_thread(watcher);
    ck_assert_int_gt(job.accepted, 0);
    OTF_ASSERT_OK(otf_stage_stream_stop(job.stage));
    OTF_ASSERT_OK(otf_stage_stream_stats(&targets, &moves, &superseded, job.stage));
    /* After the stop every target was sent or superseded, but for one left pending. */
    ck_assert(targets - moves - superseded <= 1);
    ck_assert_uint_gt(moves, 0);
    /* Freed with the stream running: the free stops it. */
    OTF_ASSERT_OK(otf_stage_stream_start(job.stage));
    OTF_ASSERT_OK(otf_stage_stream_target(job.stage, job.travel));
    otf_stage_free(job.stage);
}
END_TEST

/* --- the haptic device: the loop and a monitor on one handle, then a fault -------------- */

typedef struct haptic_job {
    otf_haptic *haptic;
    double max_force_N;
    int stop;
    long ticks;
    int failed_status; /* the loop's first failure, written before it stops */
} haptic_job;

static void *haptic_loop(void *arg) {
    haptic_job *job = (haptic_job *)arg;
    long k;
    for (k = 0; !flag_set(&job->stop); ++k) {
        double p[3], v[3], sent[3], force[3];
        int32_t buttons;
        int status = otf_haptic_read(p, v, 1, &buttons, job->haptic);
        if (status == OTF_OK) {
            force[0] = 0.01 * (double)(k % 300); /* up to 3 N, past some devices' caps */
            force[1] = -0.5;
            force[2] = 0;
            status = otf_haptic_set_force(sent, 1, job->haptic, force);
            if (status == OTF_OK)
                OTF_REQUIRE(otf_test_norm(sent) <= job->max_force_N * (1 + 1e-12), "sent %g N", otf_test_norm(sent));
        }
        if (status != OTF_OK) {
            job->failed_status = status;
            break;
        }
        ++job->ticks;
        otf_test_sleep_s(0.001);
    }
    return NULL;
}

static void *watch_haptic(void *arg) {
    haptic_job *job = (haptic_job *)arg;
    while (!flag_set(&job->stop)) {
        double max_N, damping, stiffness;
        int32_t fault;
        char message[256];
        OTF_REQUIRE(otf_haptic_limits(&max_N, &damping, &stiffness, job->haptic) == OTF_OK, "limits");
        OTF_REQUIRE(max_N == job->max_force_N, "limits changed");
        OTF_REQUIRE(otf_haptic_fault(&fault, job->haptic) == OTF_OK, "fault");
        OTF_REQUIRE(otf_haptic_last_error_copy(message, sizeof message, job->haptic) >= 0, "message");
        otf_test_sleep_s(0.0005);
    }
    return NULL;
}

/* Runs the loop and the monitor on `haptic` for run_s, calls fault() (if any) halfway, and
 * returns the loop's first failure (OTF_OK if none). */
static int run_haptic(otf_haptic *haptic, double run_s, void (*fault)(void *), void *fault_arg) {
    haptic_job job;
    pthread_t loop, watcher;
    double damping, stiffness;
    memset(&job, 0, sizeof job);
    job.haptic = haptic;
    OTF_ASSERT_OK(otf_haptic_limits(&job.max_force_N, &damping, &stiffness, haptic));
    start_thread(&loop, haptic_loop, &job);
    start_thread(&watcher, watch_haptic, &job);
    otf_test_sleep_s(run_s / 2);
    if (fault != NULL) fault(fault_arg);
    otf_test_sleep_s(run_s / 2);
    set_flag(&job.stop);
    join_thread(loop);
    join_thread(watcher);
    ck_assert_int_gt(job.ticks, 10);
    return job.failed_status;
}

START_TEST(haptic_sim_shared_by_loop_and_monitor) {
    otf_haptic *h = NULL;
    OTF_ASSERT_OK(otf_haptic_open(&h, "sim:?script=circle&max_force_N=2", NULL));
    ck_assert_int_eq(run_haptic(h, 0.4, NULL, NULL), OTF_OK);
    otf_haptic_free(h);
}
END_TEST

static void inject_hd_error(void *library) {
    void (*inject)(unsigned int);
    *(void **)&inject = dlsym(library, "fake_hd_inject_error");
    ck_assert(inject != NULL);
    inject(0x0201);
}

/* The OpenHaptics servo thread (the fake libHD's) beside the loop and the monitor, then an
 * HD error mid-run: the loop sees the device fault, and the force sent becomes zero. */
START_TEST(haptic_openhaptics_servo_loop_and_monitor) {
    char uri[512];
    otf_haptic *h = NULL;
    otf_haptic_options opts;
    void *library = dlopen(FAKE_HD_PATH, RTLD_NOW);
    void (*force_of)(double *);
    double f[3] = {1, 1, 1};
    int status, i;
    int32_t fault;
    ck_assert_ptr_nonnull(library);
    *(void **)&force_of = dlsym(library, "fake_hd_force");
    ck_assert(force_of != NULL);
    otf_haptic_options_init(&opts, sizeof opts);
    opts.timeout_s = 2; /* a loaded machine's delays are not what is tested */
    snprintf(uri, sizeof uri, "openhaptics:?lib=%s", FAKE_HD_PATH);
    OTF_ASSERT_OK(otf_haptic_open(&h, uri, &opts));
    status = run_haptic(h, 0.6, inject_hd_error, library);
    ck_assert_msg(status == OTF_E_DEVICE || status == OTF_E_FAULTED, "loop ended with %d", status);
    OTF_ASSERT_OK(otf_haptic_fault(&fault, h));
    ck_assert_int_eq(fault, OTF_E_DEVICE);
    for (i = 0; i < 500 && otf_test_norm(f) != 0; ++i) {
        otf_test_sleep_s(0.002);
        force_of(f);
    }
    ck_assert_double_eq(otf_test_norm(f), 0);
    otf_haptic_free(h);
    dlclose(library);
}
END_TEST

static void unplug(void *emu) { otf_emu_stop((otf_emu *)emu); }

/* The Haply 2DIY over a serial link (otf-emu) beside the monitor, unplugged mid-run: the
 * loop sees the disconnection (or the fault it left) and stops. */
START_TEST(haptic_haply_loop_monitor_and_unplug) {
    otf_emu emu;
    otf_haptic *h = NULL;
    otf_haptic_options opts;
    int status;
    int32_t fault;
    otf_emu_start(&emu, "haply2diy", "", NULL);
    otf_haptic_options_init(&opts, sizeof opts);
    opts.timeout_s = 2; /* a loaded machine's delays are not what is tested */
    OTF_ASSERT_OK(otf_haptic_open(&h, emu.uri, &opts));
    status = run_haptic(h, 0.8, unplug, &emu);
    ck_assert_msg(status != OTF_OK, "the loop did not notice the unplugged device");
    OTF_ASSERT_OK(otf_haptic_fault(&fault, h));
    ck_assert_int_ne(fault, OTF_OK);
    otf_haptic_free(h);
}
END_TEST

/* --- the camera: one handle grabbed from two threads ------------------------------------ */

enum { camera_frames = 6 };

typedef struct camera_job {
    otf_camera *camera;
    int grabbed, ended;
    int seen[camera_frames];
} camera_job;

static void *grab_until_the_end(void *arg) {
    camera_job *job = (camera_job *)arg;
    for (;;) {
        uint8_t pixels[4 * 3];
        double t;
        const int status = otf_camera_grab(pixels, sizeof pixels, &t, job->camera);
        if (status == OTF_E_END_OF_STREAM) {
            ++job->ended;
            return NULL;
        }
        OTF_REQUIRE(status == OTF_OK, "grab: %d (%s)", status, last_errors());
        OTF_REQUIRE(pixels[0] % 10 == 0 && pixels[0] / 10 < camera_frames, "pixel %d", pixels[0]);
        ++job->seen[pixels[0] / 10];
        ++job->grabbed;
    }
}

/* opencv: runs every VideoCapture call on a worker thread of its own; two callers share
 * the handle. Together they get each frame once, in whatever split, then both the end. */
START_TEST(camera_grabbed_from_two_threads) {
    char dir[64], path[128], uri[256];
    otf_camera_options opts;
    camera_job a, b;
    pthread_t ta, tb;
    int i, x;
    snprintf(dir, sizeof dir, "/tmp/otf-threads-XXXXXX");
    ck_assert_ptr_nonnull(mkdtemp(dir));
    for (i = 0; i < camera_frames; ++i) {
        FILE *f;
        snprintf(path, sizeof path, "%s/frame_%03d.pgm", dir, i);
        f = fopen(path, "wb");
        ck_assert_ptr_nonnull(f);
        fprintf(f, "P5\n4 3\n255\n");
        for (x = 0; x < 12; ++x) fputc(10 * i, f);
        fclose(f);
    }
    snprintf(uri, sizeof uri, "opencv://%s/frame_%%2503d.pgm", dir);
    memset(&a, 0, sizeof a);
    /* The first open loads OpenCV's codecs (GDAL registers all its drivers): seconds under
     * ThreadSanitizer on a busy machine, and no part of what is checked here. */
    otf_camera_options_init(&opts, sizeof opts);
    opts.timeout_s = 30;
    OTF_ASSERT_OK(otf_camera_open(&a.camera, uri, &opts));
    b = a;
    start_thread(&ta, grab_until_the_end, &a);
    start_thread(&tb, grab_until_the_end, &b);
    join_thread(ta);
    join_thread(tb);
    ck_assert_int_eq(a.grabbed + b.grabbed, camera_frames);
    for (i = 0; i < camera_frames; ++i) ck_assert_int_eq(a.seen[i] + b.seen[i], 1);
    ck_assert_int_eq(a.ended + b.ended, 2);
    otf_camera_free(a.camera);
    for (i = 0; i < camera_frames; ++i) {
        snprintf(path, sizeof path, "%s/frame_%03d.pgm", dir, i);
        unlink(path);
    }
    rmdir(dir);
}
END_TEST

/* --- the scene: readers that come and go while a writer publishes ----------------------- */

enum { obstacles = 20, readers = 3 };

typedef struct scene_job {
    otf_scene *scene;
    int done;
    long ticks;
} scene_job;

static void *move_and_commit(void *arg) {
    scene_job *job = (scene_job *)arg;
    otf_test_rng rng = {11};
    int k, i;
    for (k = 0; k < 400; ++k) {
        for (i = 0; i < obstacles; ++i) {
            const double c[3] = {otf_test_uniform(&rng, -10, 10), otf_test_uniform(&rng, -10, 10), 2};
            OTF_REQUIRE(otf_scene_move(job->scene, 100 + i, c) == OTF_OK, "move");
        }
        OTF_REQUIRE(otf_scene_commit(job->scene) == OTF_OK, "commit");
    }
    set_flag(&job->done);
    return NULL;
}

/* A haptic thread that registers a reader (a guidance handle), ticks, and leaves, again
 * and again: the store's attach and detach run beside its publish and collect. */
static void *come_tick_and_go(void *arg) {
    scene_job *job = (scene_job *)arg;
    long ticks = 0;
    while (!flag_set(&job->done)) {
        otf_guidance *g = otf_test_guidance(job->scene, NULL);
        int t;
        OTF_REQUIRE(otf_guidance_engage(g, 0) == OTF_OK, "engage");
        for (t = 0; t < 50; ++t, ++ticks) {
            otf_guidance_forces out;
            const double p[3] = {(double)(t % 20) - 10, 0.5, 2}, v[3] = {1, 0, 0};
            otf_test_forces_init(&out);
            OTF_REQUIRE(otf_guidance_evaluate(&out, g, p, v, 1.0) == OTF_OK, "evaluate");
            OTF_REQUIRE(isfinite(otf_test_norm(out.total_N)) && otf_test_norm(out.total_N) <= 2.0, "force %g N",
                        otf_test_norm(out.total_N));
        }
        otf_guidance_free(g);
    }
    __atomic_add_fetch(&job->ticks, ticks, __ATOMIC_SEQ_CST);
    return NULL;
}

/* The read-side scene calls, documented for any thread beside the writer. */
static void *query_contacts(void *arg) {
    scene_job *job = (scene_job *)arg;
    while (!flag_set(&job->done)) {
        int32_t ids[obstacles];
        double depth[obstacles], normal[3 * obstacles];
        const double centre[3] = {0, 0, 2};
        size_t n = 0, i;
        OTF_REQUIRE(otf_scene_contacts(ids, depth, normal, obstacles, &n, job->scene, centre, 3.0) == OTF_OK,
                    "contacts");
        for (i = 0; i < n; ++i) OTF_REQUIRE(ids[i] >= 100 && ids[i] < 100 + obstacles, "id %d", ids[i]);
    }
    return NULL;
}

START_TEST(scene_readers_come_and_go_while_a_writer_publishes) {
    scene_job job;
    pthread_t writer, reader[readers], query;
    int i;
    memset(&job, 0, sizeof job);
    job.scene = otf_test_scene_with_trapped(OTF_TEST_R_TRAPPED);
    for (i = 0; i < obstacles; ++i) {
        const double c[3] = {i, 0, 2};
        OTF_ASSERT_OK(otf_scene_add_sphere(job.scene, 100 + i, OTF_ROLE_OBSTACLE, c, 1.5));
    }
    OTF_ASSERT_OK(otf_scene_commit(job.scene));
    for (i = 0; i < readers; ++i) start_thread(&reader[i], come_tick_and_go, &job);
    start_thread(&query, query_contacts, &job);
    start_thread(&writer, move_and_commit, &job);
    join_thread(writer);
    for (i = 0; i < readers; ++i) join_thread(reader[i]);
    join_thread(query);
    ck_assert_int_gt(job.ticks, 0);
    otf_scene_free(job.scene);
}
END_TEST

/* --- messages: the thread's own, and a shared handle's ---------------------------------- */

enum { failing_threads = 4 };

typedef struct message_job {
    otf_frames *frames;
    int from_frame; /* each thread's own bad value */
    int *done;
} message_job;

static void *fail_repeatedly(void *arg) {
    message_job *job = (message_job *)arg;
    char expected[64];
    int i;
    const double in[3] = {1, 2, 3};
    double out[3];
    snprintf(expected, sizeof expected, "from_frame is %d", job->from_frame);
    for (i = 0; i < 300; ++i) {
        OTF_REQUIRE(otf_frames_convert(out, 1, job->frames, job->from_frame, 0, in, 1) == OTF_E_INVALID_ARG,
                    "convert accepted frame %d", job->from_frame);
        /* The thread's message is its own failure, never another thread's. */
        OTF_REQUIRE(strstr(otf_last_error(), expected) != NULL, "thread message '%s', expected '%s'",
                    otf_last_error(), expected);
    }
    return NULL;
}

static void *read_handle_message(void *arg) {
    message_job *job = (message_job *)arg;
    while (!flag_set(job->done)) {
        char message[512];
        const int n = otf_frames_last_error_copy(message, sizeof message, job->frames);
        /* Whole messages only: one of the failing threads', or none yet. */
        OTF_REQUIRE(n == 0 || (strncmp(message, "otf_frames_convert: ", 20) == 0 &&
                               strstr(message, "from_frame is ") != NULL && (size_t)n == strlen(message)),
                    "handle message '%s'", message);
    }
    return NULL;
}

START_TEST(messages_stay_whole_across_threads) {
    otf_frames *frames = NULL;
    message_job jobs[failing_threads], reader;
    pthread_t threads[failing_threads], reader_thread;
    int done = 0, i;
    OTF_ASSERT_OK(otf_frames_new(&frames, NULL));
    reader.frames = frames;
    reader.done = &done;
    start_thread(&reader_thread, read_handle_message, &reader);
    for (i = 0; i < failing_threads; ++i) {
        jobs[i].frames = frames;
        jobs[i].from_frame = 10 + i;
        start_thread(&threads[i], fail_repeatedly, &jobs[i]);
    }
    for (i = 0; i < failing_threads; ++i) join_thread(threads[i]);
    set_flag(&done);
    join_thread(reader_thread);
    otf_frames_free(frames);
}
END_TEST

/* --- the teleoperation loop: haptic, camera and stream threads, and a monitor ----------- */

typedef struct rig_job {
    otf_scene *scene;
    otf_teleop *teleop;
    otf_guidance *guidance;
    otf_stage *stage;
    double travel[6];
    double camera_time_s; /* atomic: the camera thread's newest commit */
    int stop;
    long ticks, faulted, streamed;
    double max_force_N;
} rig_job;

enum { ring = 6 };

/* Obstacle k of the ring around the sphere, 6 um out, turned by `turn` radians. */
static void ring_position(int k, double turn, double *c) {
    const double a = turn + 2 * 3.14159265358979323846 * k / ring;
    c[0] = 40 + 6 * cos(a);
    c[1] = 40 + 6 * sin(a);
    c[2] = 2;
}

/* As vision would: each frame moves every obstacle a little, then commits. */
static void *camera_commits(void *arg) {
    rig_job *job = (rig_job *)arg;
    int frame, k;
    for (frame = 1; !flag_set(&job->stop); ++frame) {
        for (k = 0; k < ring; ++k) {
            double c[3];
            ring_position(k, 0.01 * frame, c);
            OTF_REQUIRE(otf_scene_move(job->scene, 100 + k, c) == OTF_OK, "move");
        }
        OTF_REQUIRE(otf_scene_commit(job->scene) == OTF_OK, "commit");
        __atomic_store(&job->camera_time_s, &(double){otf_test_now_s()}, __ATOMIC_SEQ_CST);
        otf_test_sleep_s(1.0 / 30);
    }
    return NULL;
}

static void *haptic_ticks(void *arg) {
    rig_job *job = (rig_job *)arg;
    const double t0 = otf_test_now_s();
    while (!flag_set(&job->stop)) {
        otf_teleop_input in;
        otf_teleop_output out;
        double camera_s, t = otf_test_now_s();
        uint64_t targets, moves, superseded;
        int32_t fault = OTF_OK;
        int k;
        memset(&in, 0, sizeof in);
        in.struct_size = sizeof in;
        in.time_s = t;
        in.stylus_mm[0] = 5 * sin(2 * (t - t0)); /* the operator's hand, slowly */
        in.stylus_mm[1] = 5 * cos(2 * (t - t0)) - 5;
        __atomic_load(&job->camera_time_s, &camera_s, __ATOMIC_SEQ_CST);
        in.camera_age_s = t - camera_s;
        OTF_REQUIRE(otf_stage_fault(&fault, job->stage) == OTF_OK, "stage fault");
        if (fault != OTF_OK) in.faults |= OTF_TELEOP_FAULT_STAGE;
        OTF_REQUIRE(otf_stage_stream_stats(&targets, &moves, &superseded, job->stage) == OTF_OK, "stats");
        memset(&out, 0, sizeof out);
        out.struct_size = sizeof out;
        OTF_REQUIRE(otf_teleop_tick(&out, job->teleop, &in) == OTF_OK, "tick: %s", last_errors());
        OTF_REQUIRE(isfinite(otf_test_norm(out.force_N)) && otf_test_norm(out.force_N) <= job->max_force_N, "force %g N",
                    otf_test_norm(out.force_N));
        for (k = 0; k < 3; ++k)
            OTF_REQUIRE(out.stage_target_um[k] >= job->travel[k] && out.stage_target_um[k] <= job->travel[3 + k],
                        "target outside the travel");
        if (out.flags & OTF_TELEOP_FAULTED) {
            ++job->faulted;
        } else {
            OTF_REQUIRE(otf_stage_stream_target(job->stage, out.stage_target_um) == OTF_OK, "stream");
            ++job->streamed;
        }
        ++job->ticks;
        otf_test_sleep_s(0.001);
    }
    return NULL;
}

/* The monitor: reads each handle's last message and the committed sites, as a user
 * interface (or LabVIEW, switching threads) does while the loops run. */
static void *monitor_rig(void *arg) {
    rig_job *job = (rig_job *)arg;
    while (!flag_set(&job->stop)) {
        char message[256];
        double sites[3];
        size_t n = 0;
        OTF_REQUIRE(otf_teleop_last_error_copy(message, sizeof message, job->teleop) >= 0, "teleop message");
        OTF_REQUIRE(otf_guidance_last_error_copy(message, sizeof message, job->guidance) >= 0, "message");
        OTF_REQUIRE(otf_scene_binding_sites(sites, 1, &n, job->scene) == OTF_OK && n == 1, "sites");
        otf_test_sleep_s(0.005);
    }
    return NULL;
}

/* A sphere under the beam (camera (50, 50, 2), stage at (10, 10, 0): the sphere at (40, 40,
 * 2)), an anchor with one binding site, and a ring of obstacles that the camera thread
 * keeps moving, on the sim: stage's stream, for a second of real time. */
START_TEST(teleop_loop_with_stream_camera_and_monitor) {
    rig_job job;
    pthread_t haptic, camera, monitor;
    otf_frames *frames = NULL;
    otf_governor *governor = NULL;
    otf_governor_options go;
    otf_teleop_options opts;
    const double start[3] = {10, 10, 0}, sphere[3] = {40, 40, 2}, anchor[3] = {40, 47, 2};
    const double angle = -90, stylus[3] = {0, 0, 0};
    double t0;
    otf_guidance_options gopts;
    int k;
    memset(&job, 0, sizeof job);
    OTF_ASSERT_OK(otf_stage_open(&job.stage, "sim:", NULL));
    OTF_ASSERT_OK(otf_stage_travel(job.travel, 2, job.stage));
    OTF_ASSERT_OK(otf_scene_new(&job.scene, NULL));
    OTF_ASSERT_OK(otf_scene_add_sphere(job.scene, 1, OTF_ROLE_MOBILE, sphere, OTF_TEST_R_TRAPPED));
    OTF_ASSERT_OK(otf_scene_add_sphere(job.scene, 2, OTF_ROLE_ANCHOR, anchor, OTF_TEST_R_ANCHOR));
    for (k = 0; k < ring; ++k) {
        double c[3];
        ring_position(k, 0, c);
        OTF_ASSERT_OK(otf_scene_add_sphere(job.scene, 100 + k, OTF_ROLE_OBSTACLE, c, 1.5));
    }
    OTF_ASSERT_OK(otf_scene_set_trapped(job.scene, 1));
    OTF_ASSERT_OK(otf_scene_set_pattern(job.scene, 2, &angle, 1));
    OTF_ASSERT_OK(otf_scene_select_site(job.scene, 0));
    OTF_ASSERT_OK(otf_scene_commit(job.scene));
    job.guidance = otf_test_guidance(job.scene, NULL);
    otf_guidance_options_init(&gopts, sizeof gopts);
    OTF_ASSERT_OK(otf_guidance_get_options(&gopts, job.guidance));
    job.max_force_N = gopts.force_max_N * (1 + 1e-12);
    OTF_ASSERT_OK(otf_governor_options_init(&go, sizeof go));
    for (k = 0; k < 3; ++k) {
        go.travel_min_um[k] = job.travel[k];
        go.travel_max_um[k] = job.travel[3 + k];
    }
    OTF_ASSERT_OK(otf_governor_new(&governor, start, &go));
    OTF_ASSERT_OK(otf_frames_new(&frames, NULL));
    OTF_ASSERT_OK(otf_teleop_options_init(&opts, sizeof opts));
    opts.beam_camera_um[0] = 50;
    opts.beam_camera_um[1] = 50;
    opts.beam_camera_um[2] = 2;
    /* The ages judge this machine's scheduling, not the code: under a sanitizer and a
     * loaded machine a 1 ms sleep can take far longer. */
    opts.haptic_stale_s = opts.stage_stale_s = opts.camera_stale_s = 10;
    opts.max_tick_gap_s = 10; /* a tick 50 ms late (the default limit) is a fault */
    OTF_ASSERT_OK(otf_teleop_new(&job.teleop, job.guidance, governor, frames, &opts));
    otf_frames_free(frames);
    OTF_ASSERT_OK(otf_stage_stream_start(job.stage));
    t0 = otf_test_now_s();
    __atomic_store(&job.camera_time_s, &t0, __ATOMIC_SEQ_CST);
    OTF_ASSERT_OK(otf_teleop_engage(job.teleop, stylus, t0));
    start_thread(&camera, camera_commits, &job);
    start_thread(&haptic, haptic_ticks, &job);
    start_thread(&monitor, monitor_rig, &job);
    otf_test_sleep_s(1.0);
    set_flag(&job.stop);
    join_thread(haptic);
    join_thread(camera);
    join_thread(monitor);
    OTF_ASSERT_OK(otf_stage_stream_stop(job.stage));
    ck_assert_int_gt(job.ticks, 20);
    ck_assert_int_eq(job.faulted, 0);
    ck_assert_int_eq(job.streamed, job.ticks);
    otf_teleop_free(job.teleop);
    otf_governor_free(governor);
    otf_guidance_free(job.guidance);
    otf_scene_free(job.scene);
    otf_stage_free(job.stage);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("threads");
    TCase *tc = tcase_create("threads");
    tcase_set_timeout(tc, 60); /* ThreadSanitizer runs these 5 to 20 times slower */
    tcase_add_test(tc, stage_stream_beside_readers_stop_and_restart);
    tcase_add_test(tc, haptic_sim_shared_by_loop_and_monitor);
    tcase_add_test(tc, haptic_openhaptics_servo_loop_and_monitor);
    tcase_add_test(tc, haptic_haply_loop_monitor_and_unplug);
    tcase_add_test(tc, camera_grabbed_from_two_threads);
    tcase_add_test(tc, scene_readers_come_and_go_while_a_writer_publishes);
    tcase_add_test(tc, messages_stay_whole_across_threads);
    tcase_add_test(tc, teleop_loop_with_stream_camera_and_monitor);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
