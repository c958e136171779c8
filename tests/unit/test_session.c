/* The rig session (otforce/session.h) through the C ABI: frames placed with the stage
 * where it was at the exposure, stable ids, escapes, the fault policy, the force step on
 * late ticks and the outcome rules. Detections are given as records (the tracker and the
 * scene policy are under test here, not the detector), so 10^4 frames take a second. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "otf_scenes.h"

#define PX 0.2                /* um per pixel */
#define FRAME_W 160           /* 32 um x 32 um of coverslip in view */
#define FRAME_H 160
#define V_MAX 42.4
#define TAU_S 0.005           /* the stage's closed loop: a first-order lag */
#define MEASURE_EVERY 50      /* ticks between the stage's measured positions (20 Hz) */
#define MAX_TRUTH 128

/* The random-session property runs 200 sessions and the id test 10^4 frames; a sanitizer
 * build, 30 times slower, runs a quarter of each. */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define POLICY_SESSIONS 50
#define ID_FRAMES 2500
#else
#define POLICY_SESSIONS 200
#define ID_FRAMES 10000
#endif

static const double beam[3] = {16.0, 16.0, 41.925}; /* the beam at the centre of the view */

/* A simulated rig around one session: the stage follows its targets with a lag, is measured
 * every 50 ms, and the coverslip carries spheres at known places. */
typedef struct rig {
    otf_session *session;
    double t;
    double target[3], stage[3];           /* commanded and true stage */
    double measured[3], measured_t;       /* the newest measurement */
    double stylus[3], stylus_v[3];
    int32_t buttons;
    int32_t statuses[3];
    double haptic_age, stage_age;
    long ticks;
    /* the coverslip: spheres at fixed places (x, y in um), anchors or mobile */
    int n_truth;
    double truth[MAX_TRUTH][2];
    double radius[MAX_TRUTH];
    int kind[MAX_TRUTH];
    int bead_escaped;                     /* the trapped bead stays on the coverslip */
    double bead_lag[2];                   /* its offset from the beam under drag */
    int miss_bead_every;                  /* the camera misses the bead in every n-th frame */
    long frames;
    double bead[2];
    otf_session_output out;
} rig;

static otf_session_options rig_options(void) {
    otf_session_options o;
    OTF_ASSERT_OK(otf_session_options_init(&o, sizeof o));
    memcpy(o.beam_camera_um, beam, sizeof o.beam_camera_um);
    return o;
}

static void rig_init(rig *r, const otf_session_options *opts) {
    const double start[3] = {40, 40, 40};
    memset(r, 0, sizeof *r);
    memcpy(r->target, start, sizeof start);
    memcpy(r->stage, start, sizeof start);
    memcpy(r->measured, start, sizeof start);
    r->t = 100.0;
    r->measured_t = -1;
    OTF_ASSERT_OK(otf_session_new(&r->session, start, opts));
}

/* One tick at the rig's clock, then the stage moves for `dt` under its lag. */
static void rig_tick(rig *r, double dt) {
    otf_session_input in;
    int i;
    memset(&in, 0, sizeof in);
    in.struct_size = sizeof in;
    in.time_s = r->t;
    memcpy(in.stylus_mm, r->stylus, sizeof in.stylus_mm);
    memcpy(in.stylus_velocity_mm_s, r->stylus_v, sizeof in.stylus_velocity_mm_s);
    in.buttons = r->buttons;
    in.haptic_age_s = r->haptic_age;
    in.stage_age_s = r->stage_age;
    if (r->measured_t >= 0) {
        memcpy(in.stage_measured_um, r->measured, sizeof in.stage_measured_um);
        in.stage_measured_age_s = r->t - r->measured_t;
        in.stage_measured = 1;
    }
    in.haptic_status = r->statuses[0];
    in.stage_status = r->statuses[1];
    in.camera_status = r->statuses[2];
    memset(&r->out, 0, sizeof r->out);
    r->out.struct_size = sizeof r->out;
    otf_session_tick(&r->out, r->session, &in);
    memcpy(r->target, r->out.stage_target_um, sizeof r->target);
    for (i = 0; i < 2; ++i) {
        const double step = (r->target[i] - r->stage[i]) * (1 - exp(-dt / TAU_S));
        r->bead_lag[i] = 0.5 * step / (V_MAX * dt);
    }
    for (i = 0; i < 3; ++i) r->stage[i] += (r->target[i] - r->stage[i]) * (1 - exp(-dt / TAU_S));
    r->t += dt;
    if (++r->ticks % MEASURE_EVERY == 0) {
        memcpy(r->measured, r->stage, sizeof r->measured);
        r->measured_t = r->t;
    }
}

/* Where the camera sees the spheres of the coverslip with the stage at `stage`: camera
 * pixels, only those whose disc lies at least 80 % inside the frame (a detector finds a
 * sphere cut a little by the edge). The trapped bead is at the beam unless it escaped. */
static size_t rig_detections(const rig *r, const double stage[3], otf_sphere *out) {
    size_t n = 0;
    int k;
    const int miss = r->miss_bead_every > 0 && r->frames % r->miss_bead_every == 0;
    for (k = miss ? 0 : -1; k < r->n_truth; ++k) {
        double x_um, y_um, radius = k < 0 ? 1.75 : r->radius[k];
        if (k < 0) {
            /* The fluid drags the bead behind the beam, up to 0.5 um at v_max. */
            x_um = r->bead_escaped ? r->bead[0] + stage[0] : beam[0] + r->bead_lag[0];
            y_um = r->bead_escaped ? r->bead[1] + stage[1] : beam[1] + r->bead_lag[1];
        } else {
            x_um = r->truth[k][0] + stage[0];
            y_um = r->truth[k][1] + stage[1];
        }
        if (x_um < 0.8 * radius - 0.5 * PX || y_um < 0.8 * radius - 0.5 * PX ||
            x_um > (FRAME_W - 0.5) * PX - 0.8 * radius || y_um > (FRAME_H - 0.5) * PX - 0.8 * radius)
            continue;
        memset(&out[n], 0, sizeof out[n]);
        out[n].struct_size = sizeof out[n];
        out[n].x_px = x_um / PX;
        out[n].y_px = y_um / PX;
        out[n].radius_px = radius / PX;
        out[n].kind = k >= 0 && r->kind[k] == OTF_SPHERE_ANCHOR ? OTF_SPHERE_ANCHOR : OTF_SPHERE_MOBILE;
        ++n;
    }
    return n;
}

static void rig_frame(rig *r, const double stage_at_exposure[3], double exposure_s) {
    otf_sphere found[MAX_TRUTH + 1];
    size_t count = 0, known = 0;
    count = rig_detections(r, stage_at_exposure, found);
    ++r->frames;
    OTF_ASSERT_OK(otf_session_detections(&known, r->session, found, count, sizeof found[0], FRAME_W,
                                         FRAME_H, exposure_s, NULL));
}

/* The rig's first frames (the stage at rest), and a steering task to a goal. */
static void rig_start(rig *r, int engage) {
    const double goal[3] = {10, 10, 1.925};
    int k;
    for (k = 0; k < 3; ++k) {
        rig_tick(r, 0.001);
        rig_frame(r, r->stage, r->t - 0.0005);
    }
    OTF_ASSERT_OK(otf_session_set_goal(r->session, 0, goal));
    if (engage) {
        OTF_ASSERT_OK(otf_session_engage(r->session));
        rig_tick(r, 0.001);
        ck_assert(r->out.flags & OTF_TELEOP_ENGAGED);
    }
}

static int has_event(const otf_session_event *events, size_t n, int32_t kind) {
    size_t i;
    for (i = 0; i < n; ++i)
        if (events[i].kind == kind) return 1;
    return 0;
}

static otf_session_summary summary_of(const rig *r) {
    otf_session_summary s;
    memset(&s, 0, sizeof s);
    s.struct_size = sizeof s;
    OTF_ASSERT_OK(otf_session_get_summary(&s, r->session));
    return s;
}

/* A session needs the beam's position: NULL options, default options and the flat
 * constructor without one are refused, with a message that says what is missing. */
START_TEST(session_without_a_beam_is_refused) {
    otf_session *s = NULL;
    otf_session_options o;
    const double start[3] = {40, 40, 40}, lo[3] = {0, 0, 0}, hi[3] = {80, 80, 80};
    OTF_ASSERT_FAILS(otf_session_new(&s, start, NULL), OTF_E_INVALID_ARG, "beam_camera_um is not set");
    ck_assert_ptr_null(s);
    OTF_ASSERT_OK(otf_session_options_init(&o, sizeof o));
    ck_assert(isnan(o.beam_camera_um[0]) && isnan(o.beam_camera_um[1]) && isnan(o.beam_camera_um[2]));
    OTF_ASSERT_FAILS(otf_session_new(&s, start, &o), OTF_E_INVALID_ARG, "beam_camera_um");
    OTF_ASSERT_FAILS(otf_session_new_flat(&s, start, NULL, PX, lo, hi, V_MAX, 2, 0.005), OTF_E_NULL,
                     "beam_camera_um");
    ck_assert_ptr_null(s);
    OTF_ASSERT_OK(otf_session_new_flat(&s, start, beam, PX, lo, hi, V_MAX, 2, 0.005));
    otf_session_free(s);
    otf_session_free(NULL);
    /* The stage must start inside its travel. */
    {
        const double outside[3] = {90, 40, 40};
        memcpy(o.beam_camera_um, beam, sizeof beam);
        OTF_ASSERT_FAILS(otf_session_new(&s, outside, &o), OTF_E_DOMAIN, "travel");
    }
}
END_TEST

/* Frames arrive 0 to 300 ms after their exposure while the stage moves at v_max along a
 * path that turns; the session's history places the stage at each exposure, so every
 * sphere of the scene is within 0.1 um of where it is on the coverslip, and there is never
 * a sphere in the scene that is not on the coverslip (no ghosts). */
START_TEST(frames_late_by_0_to_300_ms_keep_the_scene_right) {
    rig r;
    const otf_session_options o = rig_options();
    double worst_um = 0, worst_stage_um = 0;
    int k, frame = 0;
    struct pending {
        double exposure_s, stage[3];
    } queue[512];
    int head = 0, tail = 0;
    rig_init(&r, &o);
    /* Spheres on a 6 um grid around the circle the trapped sphere follows (centre
     * (-24, -6), radius at most 18 um), at least 4 um clear of it and near enough to come
     * into view. */
    for (k = 0; k < 13 * 13; ++k) {
        const double x = -62 + 6.0 * (k % 13) + 0.37 * (k % 5), y = -44 + 6.0 * (k / 13) + 0.29 * (k % 7);
        const double d = hypot(x + 24, y + 6);
        if (d < 22 || d > 36) continue;
        ck_assert_int_lt(r.n_truth, MAX_TRUTH);
        r.truth[r.n_truth][0] = x;
        r.truth[r.n_truth][1] = y;
        r.radius[r.n_truth] = 1.6 + 0.05 * (k % 5);
        r.kind[r.n_truth] = k % 9 == 0 ? OTF_SPHERE_ANCHOR : OTF_SPHERE_MOBILE;
        ++r.n_truth;
    }
    rig_start(&r, 1);
    /* The hand sweeps a circle far faster than the stage may follow: the governor holds
     * the stage at v_max while its direction turns. 8 s of 1 kHz ticks, a frame every
     * 33 ms, each delivered after a latency cycling through 0..300 ms. */
    for (k = 0; k < 8000; ++k) {
        const double phase = 4.0 * k * 0.001; /* 72 um/s of wanted sphere motion */
        r.stylus[0] = 30 * sin(phase);
        r.stylus[1] = 30 * (1 - cos(phase));
        rig_tick(&r, 0.001);
        if (k % 33 == 0) { /* exposed now, with the stage where it truly is */
            queue[head].exposure_s = r.t;
            memcpy(queue[head].stage, r.stage, sizeof r.stage);
            head = (head + 1) % 512;
        }
        while (tail != head) {
            const double latency = 0.300 * ((frame * 7) % 11) / 10.0;
            if (r.t < queue[tail].exposure_s + latency) break;
            {
                otf_sphere found[MAX_TRUTH + 1];
                size_t count = rig_detections(&r, queue[tail].stage, found), known = 0;
                double placed[3];
                OTF_ASSERT_OK(otf_session_detections(&known, r.session, found, count, sizeof found[0],
                                                     FRAME_W, FRAME_H, queue[tail].exposure_s, NULL));
                OTF_ASSERT_OK(otf_session_stage_at(placed, r.session, queue[tail].exposure_s));
                worst_stage_um = fmax(worst_stage_um, hypot(placed[0] - queue[tail].stage[0],
                                                            placed[1] - queue[tail].stage[1]));
            }
            tail = (tail + 1) % 512;
            ++frame;
            /* Every sphere the session knows is a sphere of the coverslip, where it is. */
            {
                int32_t ids[128], roles[128];
                double xyz[3 * 128];
                size_t n = 0, i;
                OTF_ASSERT_OK(otf_session_spheres(ids, roles, xyz, NULL, NULL, 128, &n, r.session));
                for (i = 0; i < n; ++i) {
                    double best = HUGE_VAL;
                    int t;
                    if (roles[i] == OTF_ROLE_TRAPPED) continue;
                    for (t = 0; t < r.n_truth; ++t)
                        best = fmin(best, hypot(xyz[3 * i] - r.truth[t][0], xyz[3 * i + 1] - r.truth[t][1]));
                    OTF_REQUIRE(best < 0.1, "frame %d: sphere %d at (%g, %g) is %g um from any true sphere",
                                frame, ids[i], xyz[3 * i], xyz[3 * i + 1], best);
                    worst_um = fmax(worst_um, best);
                }
                OTF_REQUIRE(n <= (size_t)r.n_truth + 1, "frame %d: %zu spheres for %d", frame, n, r.n_truth + 1);
            }
        }
    }
    {
        const otf_session_summary s = summary_of(&r);
        ck_assert_uint_eq(s.frames_refused, 0);
        ck_assert_uint_gt(s.frames, 200);
        ck_assert_uint_eq(s.faulted_ticks, 0);
    }
    ck_assert(r.out.flags & OTF_TELEOP_SPEED_LIMITED); /* the stage ran at v_max */
    printf("registration: worst sphere error %.4f um, worst stage error %.4f um over %d frames\n",
           worst_um, worst_stage_um, frame);
    ck_assert_double_lt(worst_stage_um, 0.1);
    otf_session_free(r.session);
}
END_TEST


/* 10^4 frames (a quarter under a sanitizer) of a 20 um view wandering at v_max over a field of 64 spheres: spheres leave
 * the view and come back many times, detections are noisy, 1 % are missed and a spurious
 * blob shows up in 1 % of the frames. Every sphere keeps one id for the whole run (coming
 * back into view included), no two spheres share one, and no blob ever enters the scene.
 * The beam is outside the view: tracking, not trapping, is under test here. */
START_TEST(ids_stay_stable_over_ten_thousand_frames) {
    otf_session_options o = rig_options();
    otf_session *s = NULL;
    otf_test_rng rng = {7};
    const double start[3] = {40, 40, 40};
    double truth[64][2], radius[64];
    int32_t id_of[64];
    int n = 0, k, frame, returns = 0, was_in[64] = {0}, left[64] = {0};
    o.beam_camera_um[0] = -100; /* far outside the view */
    OTF_ASSERT_OK(otf_session_new(&s, start, &o));
    for (k = 0; k < 8 * 8 && n < 64; ++k) {
        truth[n][0] = -60 + 7.5 * (k % 8) + otf_test_uniform(&rng, -1.5, 1.5);
        truth[n][1] = -60 + 7.5 * (k / 8) + otf_test_uniform(&rng, -1.5, 1.5);
        radius[n] = otf_test_uniform(&rng, 1.5, 2.0);
        id_of[n] = 0;
        ++n;
    }
    for (frame = 0; frame < ID_FRAMES; ++frame) {
        /* The stage: a Lissajous figure over 45 um, at most 1.4 um per frame (v_max at 30 Hz). */
        const double t = frame / 30.0;
        const double stage[3] = {40 + 22 * sin(0.61 * t), 40 + 22 * sin(0.83 * t + 1), 40};
        otf_sphere found[65];
        size_t count = 0, known = 0, i, m;
        int32_t ids[128], roles[128], flags[128];
        double xyz[3 * 128];
        for (k = 0; k < n; ++k) {
            const double x_um = truth[k][0] + stage[0], y_um = truth[k][1] + stage[1];
            const int in = x_um > 0.8 * radius[k] && y_um > 0.8 * radius[k] &&
                           x_um < 100 * PX - 0.8 * radius[k] && y_um < 100 * PX - 0.8 * radius[k];
            if (in && !was_in[k] && left[k]) ++returns;
            if (!in && was_in[k]) left[k] = 1;
            was_in[k] = in;
            if (!in || otf_test_uniform(&rng, 0, 1) < 0.01) continue;
            memset(&found[count], 0, sizeof found[count]);
            found[count].struct_size = sizeof found[count];
            found[count].x_px = (x_um + otf_test_uniform(&rng, -0.03, 0.03)) / PX;
            found[count].y_px = (y_um + otf_test_uniform(&rng, -0.03, 0.03)) / PX;
            found[count].radius_px = radius[k] / PX;
            found[count].kind = OTF_SPHERE_MOBILE;
            ++count;
        }
        if (otf_test_uniform(&rng, 0, 1) < 0.01) { /* a blob for one frame */
            memset(&found[count], 0, sizeof found[count]);
            found[count].struct_size = sizeof found[count];
            found[count].x_px = otf_test_uniform(&rng, 10, 90);
            found[count].y_px = otf_test_uniform(&rng, 10, 90);
            found[count].radius_px = 8;
            found[count].kind = OTF_SPHERE_UNKNOWN;
            ++count;
        }
        OTF_ASSERT_OK(otf_session_detections(&known, s, found, count, sizeof found[0], 100, 100,
                                             t, stage));
        OTF_ASSERT_OK(otf_session_spheres(ids, roles, xyz, NULL, flags, 128, &m, s));
        ck_assert_uint_eq(m, known);
        for (i = 0; i < m; ++i) {
            int best = -1;
            double best_d = 0.3;
            for (k = 0; k < n; ++k) {
                const double d = hypot(xyz[3 * i] - truth[k][0], xyz[3 * i + 1] - truth[k][1]);
                if (d < best_d) best_d = d, best = k;
            }
            OTF_REQUIRE(best >= 0, "frame %d: sphere %d at (%g, %g) is on no true sphere", frame, ids[i],
                        xyz[3 * i], xyz[3 * i + 1]);
            if (id_of[best] == 0) id_of[best] = ids[i];
            OTF_REQUIRE(id_of[best] == ids[i], "frame %d: true sphere %d was id %d, is now id %d", frame,
                        best, id_of[best], ids[i]);
        }
        /* One id per sphere: the ids in the scene are distinct truths' ids (checked above)
         * and distinct ids (sorted, so neighbours differ). */
        for (i = 1; i < m; ++i) OTF_REQUIRE(ids[i] > ids[i - 1], "frame %d: ids out of order", frame);
    }
    {
        otf_session_summary sum;
        int seen = 0;
        sum.struct_size = sizeof sum;
        OTF_ASSERT_OK(otf_session_get_summary(&sum, s));
        ck_assert_uint_eq(sum.frames, ID_FRAMES);
        for (k = 0; k < n; ++k) seen += id_of[k] != 0;
        printf("ids: %d spheres seen, %d returns into view, all with their first id\n", seen, returns);
        ck_assert_int_ge(seen, 40);
        ck_assert_int_ge(returns, ID_FRAMES / 50);
    }
    otf_session_free(s);
}
END_TEST


/* Ticks at 1 kHz and a frame every 33 ms exposed at the tick (latency 0); the stylus
 * sweeps so that the stage runs at v_max. */
static void run(rig *r, int ticks, otf_session_event *events, size_t *n_events, size_t capacity) {
    int k;
    for (k = 0; k < ticks; ++k) {
        const double phase = 4.0 * r->ticks * 0.001;
        size_t n = 0;
        r->stylus[0] = 30 * sin(phase);
        r->stylus[1] = 30 * (1 - cos(phase));
        rig_tick(r, 0.001);
        if (r->ticks % 33 == 0) rig_frame(r, r->stage, r->t);
        if (events != NULL && *n_events < capacity) {
            OTF_ASSERT_OK(otf_session_events(events + *n_events, capacity - *n_events, &n, r->session,
                                             sizeof events[0]));
            *n_events += n;
        }
    }
}

static void add_anchor_and_neighbours(rig *r) {
    /* An anchor 6 um from where the trapped sphere starts (-24, -24), and two spheres. */
    r->truth[0][0] = -24;
    r->truth[0][1] = -30;
    r->radius[0] = 1.845;
    r->kind[0] = OTF_SPHERE_ANCHOR;
    r->truth[1][0] = -16;
    r->truth[1][1] = -20;
    r->radius[1] = 1.7;
    r->truth[2][0] = -31;
    r->truth[2][1] = -19;
    r->radius[2] = 1.8;
    r->n_truth = 3;
}

/* Seen from the camera alone: the trapped sphere stays on the coverslip while the stage
 * carries the beam on at v_max. Within 2 frames the session says so: an escape event,
 * zero force on the next tick, the outcome, and no engage after it. */
START_TEST(an_escape_is_seen_within_two_frames) {
    int variant;
    for (variant = 0; variant < 2; ++variant) { /* seen left behind; not seen at all */
        rig r;
        const otf_session_options o = rig_options();
        otf_session_event events[256];
        size_t n = 0, i;
        int frames = 0;
        rig_init(&r, &o);
        add_anchor_and_neighbours(&r);
        rig_start(&r, 1);
        run(&r, 1500, events, &n, 256);
        ck_assert(!has_event(events, n, OTF_EVENT_ESCAPED));
        ck_assert_double_gt(otf_test_norm(r.out.force_N), 0);
        /* The bead escapes: it stays where it is on the coverslip (or vanishes: variant 1). */
        r.bead_escaped = 1;
        r.bead[0] = beam[0] - r.stage[0];
        r.bead[1] = beam[1] - r.stage[1];
        if (variant == 1) r.bead[0] = 1e6; /* out of any view */
        n = 0;
        while (!has_event(events, n, OTF_EVENT_ESCAPED) && frames < 10) {
            const long before = r.ticks / 33;
            run(&r, 1, events, &n, 256);
            if (r.ticks / 33 != before) ++frames;
        }
        printf("escape (%s): seen after %d frames\n", variant == 0 ? "left behind" : "vanished", frames);
        ck_assert_int_le(frames, 2);
        for (i = 0; i < n; ++i)
            if (events[i].kind == OTF_EVENT_ESCAPED) ck_assert_int_eq(events[i].sphere_id, summary_of(&r).trapped_id);
        rig_tick(&r, 0.001);
        ck_assert(otf_test_norm(r.out.force_N) == 0);
        ck_assert(r.out.flags & OTF_SESSION_ESCAPED);
        ck_assert(r.out.flags & OTF_SESSION_FINISHED);
        ck_assert_int_eq(summary_of(&r).outcome, OTF_OUTCOME_ESCAPED);
        OTF_ASSERT_FAILS(otf_session_engage(r.session), OTF_E_FAULTED, "escaped");
        r.buttons = 1; /* nor the button */
        rig_tick(&r, 0.001);
        ck_assert(otf_test_norm(r.out.force_N) == 0);
        otf_session_free(r.session);
    }
}
END_TEST

/* No false escape: a trapped bead dragged 0.5 um behind the beam by the fluid at v_max, and
 * a camera that misses it in single frames, for 20 s. */
START_TEST(no_false_escape_at_v_max) {
    rig r;
    const otf_session_options o = rig_options();
    otf_session_event events[1024];
    size_t n = 0;
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    rig_start(&r, 1);
    r.miss_bead_every = 7;
    run(&r, 20000, events, &n, 1024);
    ck_assert(!has_event(events, n, OTF_EVENT_ESCAPED));
    ck_assert_int_eq(summary_of(&r).outcome, OTF_OUTCOME_RUNNING);
    otf_session_free(r.session);
}
END_TEST

/* The camera cannot see z, and a hand drifts in it: however far the stylus goes down, the
 * trapped sphere's centre stays at least its radius (1.75 um, from the camera) above the
 * glass, so the stage never takes the beam into the glass under the bead. */
START_TEST(the_trapped_sphere_never_goes_below_its_radius) {
    rig r;
    const otf_session_options o = rig_options();
    int k, floored = 0;
    rig_init(&r, &o);
    rig_start(&r, 1);
    for (k = 0; k < 3000; ++k) {
        r.stylus[2] = -0.01 * k; /* 30 mm down: 18 um at 0.6 um/mm */
        rig_tick(&r, 0.001);
        if (k % 33 == 0) rig_frame(&r, r.stage, r.t);
        ck_assert(r.out.flags & OTF_TELEOP_ENGAGED);
        ck_assert_double_ge(r.out.trapped_um[2], 1.75 - 1e-9);
        ck_assert_double_le(r.out.stage_target_um[2], beam[2] - 1.75 + 1e-9);
        floored |= (r.out.flags & OTF_TELEOP_TRAVEL_CLAMPED) != 0;
    }
    ck_assert(floored);
    ck_assert_double_eq_tol(r.out.trapped_um[2], 1.75, 1e-9);
    /* Up again, the floor lets go at once. */
    for (k = 0; k < 500; ++k) {
        r.stylus[2] = -30 + 0.1 * k;
        rig_tick(&r, 0.001);
    }
    ck_assert_double_gt(r.out.trapped_um[2], 1.75 + 1.0);
    otf_session_free(r.session);
}
END_TEST

/* A late tick at the session: the lost periods are counted (not the wake-up), the force
 * moves by at most 0.05 N, and a tick 60 ms late is a fault of the haptic loop. */
START_TEST(late_ticks_are_counted_and_limited) {
    rig r;
    const otf_session_options o = rig_options();
    otf_session_event events[64];
    otf_session_output before;
    size_t n = 0;
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    rig_start(&r, 1);
    run(&r, 700, NULL, NULL, 0);
    before = r.out;
    rig_frame(&r, r.stage, r.t);
    r.stylus_v[1] = 300; /* the hand jerks during a tick 30 ms late */
    r.t += 0.029;
    rig_tick(&r, 0.001);
    ck_assert_uint_eq(r.out.lost_periods, 29);
    ck_assert(r.out.flags & OTF_SESSION_LATE);
    ck_assert(r.out.flags & OTF_TELEOP_STEP_LIMITED);
    ck_assert(!(r.out.flags & OTF_TELEOP_FAULTED));
    {
        const double d[3] = {r.out.force_N[0] - before.force_N[0], r.out.force_N[1] - before.force_N[1],
                             r.out.force_N[2] - before.force_N[2]};
        ck_assert_double_le(otf_test_norm(d), 0.05 * (1 + 1e-12));
    }
    ck_assert_uint_eq(summary_of(&r).lost_periods, 29);
    ck_assert_uint_eq(summary_of(&r).late_ticks, 1);
    r.t += 0.059;
    rig_tick(&r, 0.001);
    ck_assert(r.out.flags & OTF_TELEOP_FAULTED);
    ck_assert(otf_test_norm(r.out.force_N) == 0);
    while (n == 0 || !has_event(events, n, OTF_EVENT_FAULT)) {
        size_t more = 0;
        OTF_ASSERT_OK(otf_session_events(events + n, 64 - n, &more, r.session, sizeof events[0]));
        if (more == 0) break;
        n += more;
    }
    ck_assert(has_event(events, n, OTF_EVENT_FAULT));
    {
        size_t i;
        int found = 0;
        for (i = 0; i < n; ++i)
            if (events[i].kind == OTF_EVENT_FAULT && events[i].device == OTF_TELEOP_FAULT_LOOP) {
                ck_assert_int_eq(events[i].status, OTF_E_TIMEOUT);
                found = 1;
            }
        ck_assert(found);
    }
    ck_assert_uint_eq(summary_of(&r).lost_periods, 29 + 59);
    otf_session_free(r.session);
}
END_TEST

/* The policy, over 200 sessions (50 under a sanitizer) of random faults (stale devices, late ticks, camera gaps,
 * device failures), random button presses and engage calls: force never follows a fault
 * without an engage after it, and the session engages only when asked. */
START_TEST(a_fault_is_never_followed_by_force_without_an_engage) {
    otf_test_rng rng = {2024};
    int session, engaged_total = 0, faults_total = 0, forced_total = 0;
    for (session = 0; session < POLICY_SESSIONS; ++session) {
        rig r;
        const otf_session_options o = rig_options();
        long last_fault = -1, last_engage = -1, k;
        int haptic_stale = 0, stage_stale = 0, camera_gap = 0;
        rig_init(&r, &o);
        add_anchor_and_neighbours(&r);
        rig_start(&r, 0);
        for (k = 0; k < 3000; ++k) {
            otf_session_event events[64];
            size_t n = 0, i;
            int asked = 0;
            const uint64_t pick = otf_test_next(&rng);
            double dt = 0.001;
            if ((pick & 1023) == 0) dt = otf_test_uniform(&rng, 0.02, 0.09);
            if ((pick >> 10 & 511) == 0) haptic_stale = 1 + (int)(pick >> 20 & 15);
            if ((pick >> 24 & 1023) == 0) stage_stale = 200 + (int)(pick >> 34 & 255);
            if ((pick >> 42 & 2047) == 0) camera_gap = 600;
            if ((pick >> 53 & 4095) == 0) r.statuses[(pick >> 50) % 3] = OTF_E_DISCONNECTED;
            r.haptic_age = haptic_stale-- > 0 ? 0.02 : 0.0;
            r.stage_age = stage_stale-- > 0 ? 0.3 : 0.0;
            r.stylus[0] = 20 * sin(0.003 * k);
            r.stylus[1] = 20 * cos(0.002 * k);
            /* The operator: a button press now and then, an engage call now and then. */
            {
                const int32_t was = r.buttons;
                r.buttons = (otf_test_next(&rng) & 255) == 0 ? 1 : (r.buttons & ((otf_test_next(&rng) & 7) != 0));
                asked = r.buttons & ~was & 1;
            }
            if ((otf_test_next(&rng) & 511) == 0) asked |= otf_session_engage(r.session) == OTF_OK;
            if ((otf_test_next(&rng) & 1023) == 0) OTF_ASSERT_OK(otf_session_disengage(r.session));
            r.t += dt - 0.001;
            rig_tick(&r, 0.001);
            if (camera_gap-- <= 0 && r.ticks % 33 == 0) rig_frame(&r, r.stage, r.t);
            OTF_ASSERT_OK(otf_session_events(events, 64, &n, r.session, sizeof events[0]));
            for (i = 0; i < n; ++i)
                if (events[i].kind == OTF_EVENT_ENGAGED) {
                    OTF_REQUIRE(asked, "session %d tick %ld: engaged without being asked", session, k);
                    last_engage = k;
                    ++engaged_total;
                }
            if (r.out.flags & OTF_TELEOP_FAULTED) last_fault = k, ++faults_total;
            if (otf_test_norm(r.out.force_N) > 0) {
                OTF_REQUIRE(last_engage > last_fault, "session %d tick %ld: force %g N after the fault at tick %ld "
                            "without an engage since", session, k, otf_test_norm(r.out.force_N), last_fault);
                ++forced_total;
            }
        }
        otf_session_free(r.session);
    }
    /* The property was tried: engages, faults and force all happened, many times. */
    printf("fault policy: %d sessions, %d engages, %d faulted ticks, %d ticks with force\n", POLICY_SESSIONS,
           engaged_total, faults_total, forced_total);
    ck_assert_int_gt(engaged_total, 5 * POLICY_SESSIONS);
    ck_assert_int_gt(faults_total, 50 * POLICY_SESSIONS);
    ck_assert_int_gt(forced_total, 300 * POLICY_SESSIONS);
}
END_TEST


static int32_t anchor_id_of(const rig *r) {
    int32_t ids[64], roles[64];
    size_t n = 0, i;
    OTF_ASSERT_OK(otf_session_spheres(ids, roles, NULL, NULL, NULL, 64, &n, r->session));
    for (i = 0; i < n; ++i)
        if (roles[i] == OTF_ROLE_ANCHOR) return ids[i];
    return 0;
}

/* Steered into contact with the anchor at the binding site and held there 50 ms: bound.
 * Bound is final: the bead then leaving the beam is no escape, and the force stays zero. */
START_TEST(binding_is_noticed_and_excludes_an_escape) {
    rig r;
    const otf_session_options o = rig_options();
    const double angle = 90.0;
    otf_session_event events[512];
    size_t n = 0, i;
    int k;
    char text[64];
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    for (k = 0; k < 3; ++k) {
        rig_tick(&r, 0.001);
        rig_frame(&r, r.stage, r.t);
    }
    OTF_ASSERT_OK(otf_session_set_binding(r.session, 0, anchor_id_of(&r), &angle, 1, 0));
    OTF_ASSERT_OK(otf_session_engage(r.session));
    /* The site is (-24, -26.405): 2.405 um down from the bead; aim 0.05 um into contact. */
    for (k = 0; k < 2000 && !(r.out.flags & OTF_SESSION_BOUND); ++k) {
        size_t more = 0;
        r.stylus[1] = fmax(-0.02 * k, -2.455 / 0.6);
        rig_tick(&r, 0.001);
        if (r.ticks % 33 == 0) rig_frame(&r, r.stage, r.t);
        OTF_ASSERT_OK(otf_session_events(events + n, 512 - n, &more, r.session, sizeof events[0]));
        n += more;
    }
    ck_assert(has_event(events, n, OTF_EVENT_BOUND));
    ck_assert_int_eq(summary_of(&r).outcome, OTF_OUTCOME_BOUND);
    ck_assert(summary_of(&r).valid);
    rig_tick(&r, 0.001);
    ck_assert(otf_test_norm(r.out.force_N) == 0);
    ck_assert(r.out.flags & OTF_SESSION_BOUND);
    /* The stage moves on; the bead stays bound to the anchor: no escape. */
    r.bead_escaped = 1;
    r.bead[0] = beam[0] - r.stage[0];
    r.bead[1] = beam[1] - r.stage[1];
    for (k = 0; k < 200; ++k) {
        size_t more = 0;
        rig_tick(&r, 0.001);
        if (r.ticks % 33 == 0) rig_frame(&r, r.stage, r.t);
        OTF_ASSERT_OK(otf_session_events(events, 512, &more, r.session, sizeof events[0]));
        for (i = 0; i < more; ++i) ck_assert_int_ne(events[i].kind, OTF_EVENT_ESCAPED);
    }
    ck_assert_int_eq(summary_of(&r).outcome, OTF_OUTCOME_BOUND);
    ck_assert_int_eq(otf_session_outcome_copy(text, sizeof text, r.session), 5);
    ck_assert_str_eq(text, "bound");
    otf_session_free(r.session);
}
END_TEST

/* The outcome rules of session.h, one by one. */
START_TEST(outcome_rules) {
    const otf_session_options o = rig_options();
    rig r;
    otf_session_summary s;
    char text[128];
    int k;
    /* Never engaged: never ran, whatever the reason given. */
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    rig_start(&r, 0);
    OTF_ASSERT_OK(otf_session_finish(r.session, OTF_FINISH_TIME_LIMIT));
    s = summary_of(&r);
    ck_assert_int_eq(s.outcome, OTF_OUTCOME_NEVER_RAN);
    ck_assert(!s.valid && (s.invalid_reasons & OTF_INVALID_NEVER_RAN));
    OTF_ASSERT_FAILS(otf_session_engage(r.session), OTF_E_FAULTED, "never ran");
    otf_session_free(r.session);
    /* Out of time, cleanly: time limit, valid; a second finish changes nothing. */
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    rig_start(&r, 1);
    run(&r, 1000, NULL, NULL, 0);
    s = summary_of(&r);
    ck_assert_int_eq(s.outcome, OTF_OUTCOME_RUNNING);
    ck_assert(!s.valid && (s.invalid_reasons & OTF_INVALID_RUNNING));
    OTF_ASSERT_OK(otf_session_finish(r.session, OTF_FINISH_TIME_LIMIT));
    OTF_ASSERT_OK(otf_session_finish(r.session, OTF_FINISH_INTERRUPTED));
    s = summary_of(&r);
    ck_assert_int_eq(s.outcome, OTF_OUTCOME_TIME_LIMIT);
    ck_assert(s.valid && s.invalid_reasons == 0);
    ck_assert_uint_eq(s.trial_ticks, 1001);
    ck_assert_double_eq(s.outcome_s, s.last_tick_s);
    rig_tick(&r, 0.001);
    ck_assert(otf_test_norm(r.out.force_N) == 0 && (r.out.flags & OTF_SESSION_FINISHED));
    otf_session_free(r.session);
    /* Interrupted: not a trial. */
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    rig_start(&r, 1);
    run(&r, 100, NULL, NULL, 0);
    OTF_ASSERT_OK(otf_session_finish(r.session, OTF_FINISH_INTERRUPTED));
    s = summary_of(&r);
    ck_assert_int_eq(s.outcome, OTF_OUTCOME_INTERRUPTED);
    ck_assert(!s.valid && s.invalid_reasons == OTF_INVALID_INTERRUPTED);
    otf_session_free(r.session);
    /* A stage unplugged: device failure with the device, its status and its message. */
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    rig_start(&r, 1);
    run(&r, 500, NULL, NULL, 0);
    OTF_ASSERT_OK(otf_session_set_device_message(r.session, OTF_TELEOP_FAULT_STAGE,
                                                 "/dev/ttyUSB0: the device went away"));
    r.statuses[1] = OTF_E_DISCONNECTED;
    rig_tick(&r, 0.001);
    ck_assert(otf_test_norm(r.out.force_N) == 0);
    ck_assert(r.out.flags & OTF_TELEOP_FAULTED);
    r.statuses[1] = OTF_OK; /* reopened: still over */
    r.buttons = 1;
    run(&r, 100, NULL, NULL, 0);
    ck_assert(otf_test_norm(r.out.force_N) == 0);
    OTF_ASSERT_OK(otf_session_finish(r.session, OTF_FINISH_TIME_LIMIT));
    s = summary_of(&r);
    ck_assert_int_eq(s.outcome, OTF_OUTCOME_DEVICE_FAILURE);
    ck_assert_int_eq(s.failed_device, OTF_TELEOP_FAULT_STAGE);
    ck_assert_int_eq(s.failed_status, OTF_E_DISCONNECTED);
    ck_assert(!s.valid && (s.invalid_reasons & OTF_INVALID_DEVICE_LOST));
    otf_session_outcome_copy(text, sizeof text, r.session);
    ck_assert_str_eq(text, "device failure: stage: /dev/ttyUSB0: the device went away");
    otf_session_free(r.session);
    /* 10 % of the ticks faulted (a stale stylus, re-engaged each time): out of time, but
     * not a valid trial. */
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    rig_start(&r, 1);
    for (k = 0; k < 2000; ++k) {
        r.haptic_age = k % 100 < 10 ? 0.02 : 0.0;
        if (k % 100 == 10) OTF_ASSERT_OK(otf_session_engage(r.session));
        run(&r, 1, NULL, NULL, 0);
    }
    OTF_ASSERT_OK(otf_session_finish(r.session, OTF_FINISH_TIME_LIMIT));
    s = summary_of(&r);
    ck_assert_int_eq(s.outcome, OTF_OUTCOME_TIME_LIMIT);
    ck_assert(!s.valid && s.invalid_reasons == OTF_INVALID_FAULTED_SHARE);
    ck_assert_double_eq_tol(s.faulted_share, 0.1, 0.002);
    {
        double flat[OTF_SUMMARY_FLAT_COUNT];
        OTF_ASSERT_OK(otf_session_get_summary_flat(flat, OTF_SUMMARY_FLAT_COUNT, r.session));
        ck_assert_double_eq(flat[OTF_SUMMARY_FLAT_OUTCOME], OTF_OUTCOME_TIME_LIMIT);
        ck_assert_double_eq(flat[OTF_SUMMARY_FLAT_VALID], 0);
        ck_assert_double_eq(flat[OTF_SUMMARY_FLAT_FAULTED_TICKS], (double)s.faulted_ticks);
        ck_assert_double_eq(flat[OTF_SUMMARY_FLAT_FAULTED_SHARE], s.faulted_share);
        ck_assert_double_eq(flat[OTF_SUMMARY_FLAT_MAX_TICK_GAP], s.max_tick_gap_s);
        OTF_ASSERT_FAILS(otf_session_get_summary_flat(flat, OTF_SUMMARY_FLAT_COUNT - 1, r.session),
                         OTF_E_CAPACITY, "OTF_SUMMARY_FLAT_COUNT");
    }
    otf_session_free(r.session);
}
END_TEST

/* Bad calls are refused with a message, and change nothing. */
START_TEST(bad_session_calls_are_refused) {
    const otf_session_options o = rig_options();
    rig r;
    const double far_goal[3] = {1000, 0, 1.925}, angle = 0;
    otf_sphere one;
    size_t n = 0;
    otf_session_output out;
    otf_session_input in;
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    OTF_ASSERT_FAILS(otf_session_engage(r.session), OTF_E_INVALID_ARG, "no task");
    OTF_ASSERT_FAILS(otf_session_set_goal(r.session, 0, far_goal), OTF_E_DOMAIN, "goal_um[0]");
    /* No frame yet: nothing is held at the beam. */
    OTF_ASSERT_FAILS(otf_session_set_binding(r.session, 0, 1, &angle, 1, 0), OTF_E_INVALID_ARG, "beam");
    {
        int k;
        for (k = 0; k < 3; ++k) {
            rig_tick(&r, 0.001);
            rig_frame(&r, r.stage, r.t);
        }
    }
    OTF_ASSERT_FAILS(otf_session_set_binding(r.session, 0, 999, &angle, 1, 0), OTF_E_INVALID_ARG, "999");
    OTF_ASSERT_FAILS(otf_session_set_binding(r.session, 3, anchor_id_of(&r), &angle, 1, 0), OTF_E_INVALID_ARG,
                     "not the sphere the beam holds");
    OTF_ASSERT_FAILS(otf_session_set_binding(r.session, 0, 3, &angle, 1, 0), OTF_E_INVALID_ARG,
                     "not an anchor");
    OTF_ASSERT_FAILS(otf_session_set_binding(r.session, 0, anchor_id_of(&r), &angle, 1, 1), OTF_E_INVALID_ARG,
                     "site 1");
    OTF_ASSERT_FAILS(otf_session_finish(r.session, 7), OTF_E_INVALID_ARG, "reason");
    OTF_ASSERT_FAILS(otf_session_set_device_message(r.session, 3, "x"), OTF_E_INVALID_ARG, "device");
    /* A frame exposed 2 s before the newest tick, or 2 s after it, is refused. */
    memset(&one, 0, sizeof one);
    one.struct_size = sizeof one;
    one.x_px = 50;
    one.y_px = 50;
    one.radius_px = 8;
    OTF_ASSERT_FAILS(otf_session_detections(&n, r.session, &one, 1, sizeof one, FRAME_W, FRAME_H, r.t - 2.0, NULL),
                     OTF_E_DOMAIN, "max_latency_s");
    OTF_ASSERT_FAILS(otf_session_detections(&n, r.session, &one, 1, sizeof one, FRAME_W, FRAME_H, r.t + 2.0, NULL),
                     OTF_E_DOMAIN, "CLOCK_MONOTONIC");
    OTF_ASSERT_FAILS(otf_session_detections(&n, r.session, &one, 1, sizeof one, FRAME_W, FRAME_H, NAN, NULL),
                     OTF_E_INVALID_ARG, "exposure_time_s");
    ck_assert_uint_eq(summary_of(&r).frames_refused, 3);
    /* A bad tick: zero force, the stage held. */
    memset(&in, 0, sizeof in);
    in.struct_size = sizeof in;
    in.time_s = NAN;
    out.struct_size = sizeof out;
    out.force_N[0] = 3;
    OTF_ASSERT_FAILS(otf_session_tick(&out, r.session, &in), OTF_E_INVALID_ARG, "time_s");
    ck_assert(out.force_N[0] == 0 && out.stage_target_um[0] == 40);
    OTF_ASSERT_FAILS(otf_session_tick(&out, r.session, NULL), OTF_E_NULL, "in");
    OTF_ASSERT_FAILS(otf_session_tick(NULL, r.session, &in), OTF_E_NULL, "out");
    OTF_ASSERT_FAILS(otf_session_tick(&out, NULL, &in), OTF_E_NULL, "session");
    otf_session_free(r.session);
}
END_TEST

/* A full queue drops events and counts them, never blocking the tick; the sequence
 * numbers show where. */
START_TEST(a_full_event_queue_drops_and_counts) {
    const otf_session_options o = rig_options();
    rig r;
    otf_session_event events[2048];
    size_t n = 0, i;
    int k;
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    rig_start(&r, 1);
    OTF_ASSERT_OK(otf_session_events(events, 2048, &n, r.session, sizeof events[0]));
    for (k = 0; k < 3000; ++k) { /* a stylus stale every other tick: a fault and a clearing */
        r.haptic_age = k % 2 ? 0.02 : 0.0;
        rig_tick(&r, 0.001);
        if (r.ticks % 33 == 0) rig_frame(&r, r.stage, r.t);
    }
    OTF_ASSERT_OK(otf_session_events(events, 2048, &n, r.session, sizeof events[0]));
    ck_assert_uint_eq(n, 1024);
    for (i = 1; i < n; ++i) ck_assert_uint_gt(events[i].sequence, events[i - 1].sequence);
    ck_assert_uint_ge(summary_of(&r).events_dropped, 3000 - 2 - 1024);
    ck_assert_uint_eq(events[n - 1].sequence - events[0].sequence + 1, n); /* the first 1024 kept */
    otf_session_free(r.session);
}
END_TEST

/* Ownership (common.h): the scene handed out outlives the session. */
START_TEST(the_scene_outlives_the_session) {
    const otf_session_options o = rig_options();
    rig r;
    otf_scene *scene = NULL;
    double sites[3 * 2];
    size_t n = 0;
    const double angles[2] = {90, 180};
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    rig_start(&r, 0);
    otf_session_free(r.session);
    rig_init(&r, &o);
    add_anchor_and_neighbours(&r);
    {
        int k;
        for (k = 0; k < 3; ++k) {
            rig_tick(&r, 0.001);
            rig_frame(&r, r.stage, r.t);
        }
    }
    OTF_ASSERT_OK(otf_session_set_binding(r.session, 0, anchor_id_of(&r), angles, 2, 0));
    OTF_ASSERT_OK(otf_session_scene(&scene, r.session));
    otf_session_free(r.session);
    OTF_ASSERT_OK(otf_scene_binding_sites(sites, 2, &n, scene));
    ck_assert_uint_eq(n, 2);
    ck_assert_double_eq_tol(sites[0], -24, 1e-9);
    ck_assert_double_eq_tol(sites[1], -30 + 1.845 + 1.75, 1e-9);
    otf_scene_free(scene);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("session");
    TCase *tc = tcase_create("session");
    /* The work is fixed; under a sanitizer on a loaded 2-core machine it takes minutes. */
    tcase_set_timeout(tc, 400);
    tcase_add_test(tc, session_without_a_beam_is_refused);
    tcase_add_test(tc, frames_late_by_0_to_300_ms_keep_the_scene_right);
    tcase_add_test(tc, ids_stay_stable_over_ten_thousand_frames);
    tcase_add_test(tc, an_escape_is_seen_within_two_frames);
    tcase_add_test(tc, no_false_escape_at_v_max);
    tcase_add_test(tc, the_trapped_sphere_never_goes_below_its_radius);
    tcase_add_test(tc, late_ticks_are_counted_and_limited);
    tcase_add_test(tc, a_fault_is_never_followed_by_force_without_an_engage);
    tcase_add_test(tc, binding_is_noticed_and_excludes_an_escape);
    tcase_add_test(tc, outcome_rules);
    tcase_add_test(tc, bad_session_calls_are_refused);
    tcase_add_test(tc, a_full_event_queue_drops_and_counts);
    tcase_add_test(tc, the_scene_outlives_the_session);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
