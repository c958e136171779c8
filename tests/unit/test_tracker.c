/* Tracking (otforce/vision.h otf_tracker): stable ids through a trajectory rendered and
 * detected frame by frame, short losses, the trapped sphere tied to the beam, optimal
 * rather than greedy matching, and every bad-input path. */
#include <math.h>

#include "otf_scene.h"

#define MAX_TRACKS 32

static otf_sphere detection(double x, double y) {
    return otf_scene_sphere(x, y, 9, OTF_SPHERE_MOBILE);
}

static size_t tracks_of(otf_track *tracks, const otf_tracker *tracker) {
    otf_track probe[MAX_TRACKS];
    size_t i;
    memset(probe, 0, sizeof probe);
    OTF_ASSERT_OK(otf_tracker_tracks(probe, MAX_TRACKS, tracker, sizeof(otf_track)));
    for (i = 0; i < MAX_TRACKS && probe[i].struct_size == sizeof(otf_track) && probe[i].id > 0; ++i)
        tracks[i] = probe[i];
    return i;
}

static const otf_track *track_with_detection(const otf_track *tracks, size_t n, int32_t index) {
    size_t i;
    for (i = 0; i < n; ++i)
        if (tracks[i].detection == index) return &tracks[i];
    return NULL;
}

/* End to end: five spheres drift with the stage while the trapped one stays at the beam;
 * every frame is rendered, detected and tracked. One sphere is hidden for three frames.
 * Each sphere keeps one id throughout, and the trapped id never changes. */
START_TEST(ids_are_stable_through_a_rendered_trajectory) {
    static uint16_t frame[256 * 256];
    otf_render_options ro;
    otf_vision *vision = NULL;
    otf_tracker *tracker = NULL;
    const double start[5][2] = {{40, 50}, {120, 40}, {200, 60}, {60, 180}, {190, 200}};
    const double beam_x = 128, beam_y = 128;
    int32_t ids[5] = {0}, trapped_id = 0, id;
    int f, k;
    OTF_ASSERT_OK(otf_render_options_init(&ro, sizeof ro));
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    OTF_ASSERT_OK(otf_tracker_new(&tracker, NULL));
    for (f = 0; f < 20; ++f) {
        otf_sphere scene[6], found[16];
        otf_track tracks[MAX_TRACKS];
        size_t n = 0, count, n_tracks;
        /* the stage moves the sample 1.5 px per frame along x and 0.5 along y */
        for (k = 0; k < 5; ++k) {
            if (k == 2 && f >= 8 && f < 11) continue; /* out of focus for three frames */
            scene[n++] = detection(start[k][0] + 1.5 * f, start[k][1] + 0.5 * f);
        }
        scene[n++] = detection(beam_x + 0.3 * sin(f), beam_y + 0.3 * cos(f)); /* Brownian */
        ro.seed = 40 + (uint64_t)f;
        OTF_ASSERT_OK(otf_vision_render(frame, sizeof frame, 256, 256, 512, &ro, scene, n,
                                        sizeof(otf_sphere)));
        OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame, 256, 256, 512, OTF_PIXEL_GRAY16));
        ck_assert_uint_eq(count, n);
        OTF_ASSERT_OK(otf_vision_spheres(found, 16, vision, sizeof(otf_sphere)));
        OTF_ASSERT_OK(otf_tracker_update(&n_tracks, tracker, found, count, sizeof(otf_sphere), 1,
                                         beam_x, beam_y));
        ck_assert_uint_eq(n_tracks, 6); /* the hidden sphere's track coasts */
        ck_assert_uint_eq(tracks_of(tracks, tracker), 6);
        for (k = 0; k < 5; ++k) {
            /* the track nearest this sphere's true place */
            size_t i, best = 0;
            double x = start[k][0] + 1.5 * f, y = start[k][1] + 0.5 * f;
            for (i = 1; i < n_tracks; ++i)
                if (hypot(tracks[i].x_px - x, tracks[i].y_px - y) <
                    hypot(tracks[best].x_px - x, tracks[best].y_px - y))
                    best = i;
            ck_assert_double_le(hypot(tracks[best].x_px - x, tracks[best].y_px - y), 1.0);
            ck_assert_int_eq(tracks[best].trapped, 0);
            if (f == 0) ids[k] = tracks[best].id;
            ck_assert_int_eq(tracks[best].id, ids[k]);
            if (k == 2 && f >= 8 && f < 11) {
                ck_assert_int_eq(tracks[best].detection, -1);
                ck_assert_int_eq(tracks[best].frames_missed, f - 7);
            }
        }
        OTF_ASSERT_OK(otf_tracker_trapped_id(&id, tracker));
        if (f == 0) trapped_id = id;
        ck_assert_int_ne(id, 0);
        ck_assert_int_eq(id, trapped_id);
    }
    otf_vision_free(vision);
    otf_tracker_free(tracker);
}
END_TEST

/* A sphere lost for longer than max_missed_frames is dropped; when it comes back it is a
 * new track with a new id (ids are never reused). */
START_TEST(long_losses_end_a_track) {
    otf_tracker_options o;
    otf_tracker *tracker = NULL;
    otf_sphere d = detection(50, 50);
    otf_track tracks[MAX_TRACKS];
    size_t n;
    int f;
    OTF_ASSERT_OK(otf_tracker_options_init(&o, sizeof o));
    o.max_missed_frames = 2;
    OTF_ASSERT_OK(otf_tracker_new(&tracker, &o));
    OTF_ASSERT_OK(otf_tracker_update(&n, tracker, &d, 1, sizeof d, 0, 0, 0));
    for (f = 0; f < 2; ++f) {
        OTF_ASSERT_OK(otf_tracker_update(&n, tracker, NULL, 0, sizeof d, 0, 0, 0));
        ck_assert_uint_eq(n, 1);
    }
    OTF_ASSERT_OK(otf_tracker_update(&n, tracker, NULL, 0, sizeof d, 0, 0, 0));
    ck_assert_uint_eq(n, 0);
    OTF_ASSERT_OK(otf_tracker_tracks(NULL, 0, tracker, sizeof(otf_track)));
    OTF_ASSERT_OK(otf_tracker_update(&n, tracker, &d, 1, sizeof d, 0, 0, 0));
    ck_assert_uint_eq(tracks_of(tracks, tracker), 1);
    ck_assert_int_eq(tracks[0].id, 2);
    otf_tracker_free(tracker);
}
END_TEST

/* Matching is optimal over the frame, not nearest-first: a greedy tracker would give the
 * nearer detection to B and leave A unmatched; the optimum moves both by 3 px. */
START_TEST(matching_is_optimal_not_greedy) {
    otf_tracker *tracker = NULL;
    otf_sphere first[2], second[2];
    otf_track tracks[MAX_TRACKS];
    size_t n;
    first[0] = detection(100, 100); /* A */
    first[1] = detection(105, 100); /* B */
    second[0] = detection(103, 100);
    second[1] = detection(108, 100);
    OTF_ASSERT_OK(otf_tracker_new(&tracker, NULL));
    OTF_ASSERT_OK(otf_tracker_update(&n, tracker, first, 2, sizeof(otf_sphere), 0, 0, 0));
    OTF_ASSERT_OK(otf_tracker_update(&n, tracker, second, 2, sizeof(otf_sphere), 0, 0, 0));
    ck_assert_uint_eq(n, 2);
    ck_assert_uint_eq(tracks_of(tracks, tracker), 2);
    ck_assert_int_eq(track_with_detection(tracks, n, 0)->id, 1);
    ck_assert_int_eq(track_with_detection(tracks, n, 1)->id, 2);
    otf_tracker_free(tracker);
}
END_TEST

/* The trapped sphere: caught when the beam comes within capture, kept at the beam while
 * briefly undetected, let go when it is seen away from the beam (an escape) or the beam is
 * off. */
START_TEST(the_trapped_sphere_follows_the_beam) {
    otf_tracker *tracker = NULL;
    otf_sphere d[2];
    otf_track tracks[MAX_TRACKS];
    int32_t id = -1;
    size_t n;
    int f;
    d[0] = detection(100, 100);
    d[1] = detection(160, 100);
    OTF_ASSERT_OK(otf_tracker_new(&tracker, NULL));
    OTF_ASSERT_OK(otf_tracker_update(&n, tracker, d, 2, sizeof(otf_sphere), 0, 0, 0));
    OTF_ASSERT_OK(otf_tracker_trapped_id(&id, tracker));
    ck_assert_int_eq(id, 0);
    OTF_ASSERT_OK(otf_tracker_update(&n, tracker, d, 2, sizeof(otf_sphere), 1, 101.5, 100));
    OTF_ASSERT_OK(otf_tracker_trapped_id(&id, tracker));
    ck_assert_int_eq(id, 1);
    /* unseen for a few frames: kept, at the beam */
    for (f = 0; f < 4; ++f)
        OTF_ASSERT_OK(otf_tracker_update(&n, tracker, &d[1], 1, sizeof(otf_sphere), 1, 101, 100));
    ck_assert_uint_eq(tracks_of(tracks, tracker), 2);
    ck_assert_int_eq(tracks[0].trapped, 1);
    ck_assert_int_eq(tracks[0].frames_missed, 4);
    ck_assert_double_eq(tracks[0].x_px, 101);
    /* seen again 5 px from the beam: it escaped */
    d[0] = detection(106, 100);
    OTF_ASSERT_OK(otf_tracker_update(&n, tracker, d, 2, sizeof(otf_sphere), 1, 101, 100));
    ck_assert_uint_eq(tracks_of(tracks, tracker), 2);
    ck_assert_int_eq(tracks[0].detection, 0);
    OTF_ASSERT_OK(otf_tracker_trapped_id(&id, tracker));
    ck_assert_int_eq(id, 0);
    /* the beam catches it again */
    OTF_ASSERT_OK(otf_tracker_update(&n, tracker, d, 2, sizeof(otf_sphere), 1, 106, 100.5));
    OTF_ASSERT_OK(otf_tracker_trapped_id(&id, tracker));
    ck_assert_int_eq(id, 1);
    OTF_ASSERT_OK(otf_tracker_update(&n, tracker, d, 2, sizeof(otf_sphere), 0, NAN, NAN));
    OTF_ASSERT_OK(otf_tracker_trapped_id(&id, tracker));
    ck_assert_int_eq(id, 0);
    otf_tracker_free(tracker);
}
END_TEST

/* Over random crowds moving at random: every detection is claimed by exactly one track,
 * ids are unique and sorted, and no track stays unmatched when its sphere is in reach. */
START_TEST(random_crowds_keep_one_track_per_sphere) {
    otf_test_rng rng = {9};
    int trial;
    for (trial = 0; trial < 50; ++trial) {
        otf_tracker *tracker = NULL;
        otf_sphere d[12];
        otf_track tracks[MAX_TRACKS];
        size_t n, i, j;
        int f, k;
        for (k = 0; k < 12; ++k)
            d[k] = detection(30.0 * (k % 4) + otf_test_uniform(&rng, 0, 5),
                             30.0 * (k / 4) + otf_test_uniform(&rng, 0, 5));
        OTF_ASSERT_OK(otf_tracker_new(&tracker, NULL));
        for (f = 0; f < 10; ++f) {
            OTF_ASSERT_OK(otf_tracker_update(&n, tracker, d, 12, sizeof(otf_sphere), 0, 0, 0));
            ck_assert_uint_eq(n, 12);
            ck_assert_uint_eq(tracks_of(tracks, tracker), 12);
            for (i = 0; i < n; ++i) {
                ck_assert_int_eq(tracks[i].id, (int)i + 1);
                ck_assert_int_ge(tracks[i].detection, 0);
                for (j = 0; j < i; ++j) ck_assert_int_ne(tracks[i].detection, tracks[j].detection);
            }
            for (k = 0; k < 12; ++k) {
                d[k].x_px += otf_test_uniform(&rng, -2, 2);
                d[k].y_px += otf_test_uniform(&rng, -2, 2);
            }
        }
        otf_tracker_free(tracker);
    }
}
END_TEST

START_TEST(bad_tracker_input) {
    otf_tracker_options o;
    otf_tracker *tracker = NULL;
    otf_sphere d = detection(10, 10);
    otf_track t[1];
    size_t n = 77;
    int32_t id;
    OTF_ASSERT_OK(otf_tracker_options_init(&o, sizeof o));
    o.max_step_px = 0;
    OTF_ASSERT_FAILS(otf_tracker_new(&tracker, &o), OTF_E_DOMAIN, "max_step_px");
    OTF_ASSERT_OK(otf_tracker_options_init(&o, sizeof o));
    o.max_missed_frames = -1;
    OTF_ASSERT_FAILS(otf_tracker_new(&tracker, &o), OTF_E_DOMAIN, "max_missed_frames");
    OTF_ASSERT_OK(otf_tracker_options_init(&o, sizeof o));
    o.trap_capture_px = NAN;
    OTF_ASSERT_FAILS(otf_tracker_new(&tracker, &o), OTF_E_INVALID_ARG, "trap_capture_px");
    ck_assert_ptr_null(tracker);
    OTF_ASSERT_FAILS(otf_tracker_options_init(NULL, sizeof o), OTF_E_NULL, "opts");
    OTF_ASSERT_FAILS(otf_tracker_new(NULL, NULL), OTF_E_NULL, "out");
    OTF_ASSERT_OK(otf_tracker_new(&tracker, NULL));
    OTF_ASSERT_FAILS(otf_tracker_update(NULL, tracker, &d, 1, sizeof d, 0, 0, 0), OTF_E_NULL, "out_track_count");
    OTF_ASSERT_FAILS(otf_tracker_update(&n, NULL, &d, 1, sizeof d, 0, 0, 0), OTF_E_NULL, "tracker");
    OTF_ASSERT_FAILS(otf_tracker_update(&n, tracker, NULL, 1, sizeof d, 0, 0, 0), OTF_E_NULL, "spheres");
    OTF_ASSERT_FAILS(otf_tracker_update(&n, tracker, &d, 1, sizeof d, 2, 0, 0), OTF_E_INVALID_ARG, "beam_on");
    OTF_ASSERT_FAILS(otf_tracker_update(&n, tracker, &d, 1, sizeof d, 1, NAN, 0), OTF_E_INVALID_ARG, "beam_x_px");
    OTF_ASSERT_FAILS(otf_tracker_update(&n, tracker, &d, 1, 1, 0, 0, 0), OTF_E_STRUCT_SIZE, "struct_size");
    d.y_px = INFINITY;
    OTF_ASSERT_FAILS(otf_tracker_update(&n, tracker, &d, 1, sizeof d, 0, 0, 0), OTF_E_INVALID_ARG, "y_px (detection 0)");
    d = detection(10, 10);
    d.kind = 9;
    OTF_ASSERT_FAILS(otf_tracker_update(&n, tracker, &d, 1, sizeof d, 0, 0, 0), OTF_E_INVALID_ARG, "kind");
    ck_assert_uint_eq(n, 77);
    ck_assert_int_gt(otf_tracker_last_error_copy(NULL, 0, tracker), 0);
    ck_assert_int_eq(otf_tracker_last_error_copy(NULL, 0, NULL), OTF_E_NULL);
    d = detection(10, 10);
    OTF_ASSERT_OK(otf_tracker_update(&n, tracker, &d, 1, sizeof d, 0, 0, 0));
    OTF_ASSERT_FAILS(otf_tracker_tracks(t, 0, tracker, sizeof t[0]), OTF_E_CAPACITY, "out_capacity");
    OTF_ASSERT_FAILS(otf_tracker_tracks(NULL, 1, tracker, sizeof t[0]), OTF_E_NULL, "out");
    OTF_ASSERT_FAILS(otf_tracker_tracks(t, 1, NULL, sizeof t[0]), OTF_E_NULL, "tracker");
    OTF_ASSERT_FAILS(otf_tracker_trapped_id(NULL, tracker), OTF_E_NULL, "out_id");
    OTF_ASSERT_FAILS(otf_tracker_trapped_id(&id, NULL), OTF_E_NULL, "tracker");
    otf_tracker_free(tracker);
    otf_tracker_free(NULL);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("tracker");
    TCase *tracking = tcase_create("tracking");
    TCase *bad = tcase_create("bad input");
    tcase_set_timeout(tracking, 120);
    tcase_add_test(tracking, ids_are_stable_through_a_rendered_trajectory);
    tcase_add_test(tracking, long_losses_end_a_track);
    tcase_add_test(tracking, matching_is_optimal_not_greedy);
    tcase_add_test(tracking, the_trapped_sphere_follows_the_beam);
    tcase_add_test(tracking, random_crowds_keep_one_track_per_sphere);
    tcase_add_test(bad, bad_tracker_input);
    suite_add_tcase(suite, tracking);
    suite_add_tcase(suite, bad);
    return otf_test_run(suite);
}
