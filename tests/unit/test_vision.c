/* Vision (otforce/vision.h): the synthetic camera, detection accuracy on frames with known
 * truth (isolated and touching spheres), classification, and every bad-input path. The
 * frames are small (256 x 256) so the suite stays quick under the sanitizers; the full-size
 * figures come from tests/bench/bench_vision. */
#include <math.h>
#include <stdlib.h>

#include "otf_models.h"
#include "synthetic.h"

#define SIDE 256
#define MAX_FOUND 64

static otf_render_options render_options(double snr, uint64_t seed) {
    otf_render_options o;
    OTF_ASSERT_OK(otf_render_options_init(&o, sizeof o));
    o.snr = snr;
    o.seed = seed;
    return o;
}

static void render(uint16_t *frame, const otf_render_options *o, const otf_sphere *scene,
                   size_t n) {
    OTF_ASSERT_OK(otf_vision_render(frame, SIDE * SIDE * 2, SIDE, SIDE, SIDE * 2, o, scene, n,
                                    sizeof(otf_sphere)));
}

static size_t detect16(otf_sphere *found, otf_vision *vision, const uint16_t *frame) {
    size_t count = 0;
    OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame, SIDE, SIDE, SIDE * 2, OTF_PIXEL_GRAY16));
    ck_assert_uint_le(count, MAX_FOUND);
    OTF_ASSERT_OK(otf_vision_spheres(found, MAX_FOUND, vision, sizeof(otf_sphere)));
    return count;
}

/* The renderer integrates the blurred disc over each pixel: with no noise, the frame's sum
 * above the background is the plateau times pi R^2, and its centroid is the centre. */
START_TEST(noiseless_render_conserves_the_disc) {
    static uint16_t frame[SIDE * SIDE];
    otf_render_options o = render_options(100, 1);
    otf_sphere s = otf_scene_sphere(100.3, 120.7, 9.2, OTF_SPHERE_MOBILE);
    double sum = 0, sx = 0, sy = 0, plateau;
    int x, y;
    o.noise = 0;
    o.gain_adu_per_e = 1.0;
    o.read_noise_e = 0.0;
    render(frame, &o, &s, 1);
    plateau = 100.0 * sqrt(o.background_e);
    for (y = 0; y < SIDE; ++y)
        for (x = 0; x < SIDE; ++x) {
            double v = frame[y * SIDE + x] - o.background_e;
            sum += v;
            sx += v * x;
            sy += v * y;
        }
    ck_assert_double_eq_tol(sum / (plateau * M_PI * 9.2 * 9.2), 1.0, 2e-3);
    ck_assert_double_eq_tol(sx / sum, 100.3, 2e-3);
    ck_assert_double_eq_tol(sy / sum, 120.7, 2e-3);
    ck_assert_double_eq_tol(frame[120 * SIDE + 100], o.background_e + plateau, 1.0);
}
END_TEST

/* The noise is seeded: one seed, one frame; another seed, another frame with the same
 * mean; the noise s.d. on the background matches background + read noise. */
START_TEST(noise_is_seeded_and_has_the_asked_level) {
    static uint16_t a[SIDE * SIDE], b[SIDE * SIDE], c[SIDE * SIDE];
    otf_render_options o = render_options(20, 7);
    double mean = 0, var = 0;
    size_t i, differ = 0;
    o.gain_adu_per_e = 1.0;
    render(a, &o, NULL, 0);
    render(b, &o, NULL, 0);
    o.seed = 8;
    render(c, &o, NULL, 0);
    ck_assert_int_eq(memcmp(a, b, sizeof a), 0);
    for (i = 0; i < SIDE * SIDE; ++i) {
        differ += a[i] != c[i];
        mean += a[i];
    }
    mean /= SIDE * SIDE;
    for (i = 0; i < SIDE * SIDE; ++i) var += (a[i] - mean) * (a[i] - mean);
    var /= SIDE * SIDE - 1;
    ck_assert_uint_gt(differ, SIDE * SIDE / 2);
    ck_assert_double_eq_tol(mean, 100.0, 0.2);
    /* Poisson(100) + N(0, 5^2) + rounding (1/12): 125.08 */
    ck_assert_double_eq_tol(var, 125.08, 3.0);
}
END_TEST

/* Without noise the fit recovers the truth almost exactly: the fitted model (the
 * straight-edge profile with its curvature correction) matches the exact blurred disc. */
START_TEST(noiseless_fit_is_exact) {
    static uint16_t frame[SIDE * SIDE];
    otf_sphere found[MAX_FOUND], scene[2];
    otf_vision *vision = NULL;
    otf_render_options o = render_options(100, 1);
    size_t count, k;
    o.noise = 0;
    scene[0] = otf_scene_sphere(80.25, 90.6, 8.3, OTF_SPHERE_MOBILE);
    scene[1] = otf_scene_sphere(170.9, 160.1, 9.9, OTF_SPHERE_MOBILE);
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    render(frame, &o, scene, 2);
    count = detect16(found, vision, frame);
    ck_assert_uint_eq(count, 2);
    for (k = 0; k < 2; ++k) {
        ck_assert_double_eq_tol(found[k].x_px, scene[k].x_px, 0.005);
        ck_assert_double_eq_tol(found[k].y_px, scene[k].y_px, 0.005);
        ck_assert_double_eq_tol(found[k].radius_px, scene[k].radius_px, 0.03);
        ck_assert_double_eq_tol(found[k].psf_sigma_px, 1.0, 0.1);
        ck_assert_double_eq_tol(found[k].x_um, 0.2 * found[k].x_px, 1e-12);
        ck_assert_double_eq_tol(found[k].radius_um, 0.2 * found[k].radius_px, 1e-12);
        ck_assert_double_eq_tol(found[k].intensity,
                                found[k].amplitude * M_PI * pow(found[k].radius_px, 2), 1e-6);
        ck_assert_int_eq(found[k].id, (int)k + 1);
        ck_assert_int_eq(found[k].neighbours, 0);
    }
    otf_vision_free(vision);
}
END_TEST

/* Issue 5's targets at SNR 20, over many frames with touching pairs: every sphere found
 * and nothing else, centre RMS <= 0.04 px (isolated and touching alike), radius RMS
 * <= 0.1 px, and a reported uncertainty that matches the real scatter. */
START_TEST(accuracy_at_snr_20_isolated_and_touching) {
    static uint16_t frame[SIDE * SIDE];
    otf_vision *vision = NULL;
    double se_iso = 0, se_touch = 0, se_r = 0, sigma = 0;
    size_t n_iso = 0, n_touch = 0, n_total = 0, n_found = 0, f, k;
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    for (f = 0; f < 12; ++f) {
        otf_test_rng rng = {100 + f};
        otf_sphere scene[16], found[MAX_FOUND];
        int match[16];
        otf_render_options o = render_options(20, 100 + f);
        size_t n = otf_scene_make(scene, &rng, SIDE, SIDE, 3, 2), count;
        ck_assert_uint_ge(n, 6);
        render(frame, &o, scene, n);
        count = detect16(found, vision, frame);
        otf_scene_match(match, scene, n, found, count);
        n_total += n;
        n_found += count;
        for (k = 0; k < n; ++k) {
            double e2;
            ck_assert_msg(match[k] >= 0, "frame %zu: sphere %zu at (%.2f, %.2f) not found", f, k,
                          scene[k].x_px, scene[k].y_px);
            e2 = pow(found[match[k]].x_px - scene[k].x_px, 2) +
                 pow(found[match[k]].y_px - scene[k].y_px, 2);
            if (k < 4) {
                se_touch += e2;
                ++n_touch;
                ck_assert_int_ge(found[match[k]].neighbours, 1);
            } else {
                se_iso += e2;
                ++n_iso;
            }
            se_r += pow(found[match[k]].radius_px - scene[k].radius_px, 2);
            sigma += found[match[k]].sigma_px;
        }
    }
    ck_assert_uint_eq(n_found, n_total); /* precision 1: nothing but the spheres */
    ck_assert_double_le(sqrt(se_iso / (2.0 * n_iso)), 0.04);
    ck_assert_double_le(sqrt(se_touch / (2.0 * n_touch)), 0.04);
    ck_assert_double_le(sqrt(se_r / n_total), 0.1);
    /* The fit's s.d. is within a factor 1.5 of the scatter it describes. */
    ck_assert_double_ge(sigma / n_total, sqrt((se_iso + se_touch) / (2.0 * n_total)) / 1.5);
    ck_assert_double_le(sigma / n_total, sqrt((se_iso + se_touch) / (2.0 * n_total)) * 1.5);
    otf_vision_free(vision);
}
END_TEST

/* A touching pair is never merged, whatever its angle and its radii, and the contact
 * pulls neither centre toward the other (the Crocker-Grier failure, physics.md section 9). */
START_TEST(touching_pairs_are_split_without_bias) {
    static uint16_t frame[SIDE * SIDE];
    otf_vision *vision = NULL;
    otf_test_rng rng = {77};
    double bias = 0;
    int trial;
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    for (trial = 0; trial < 16; ++trial) {
        otf_sphere scene[2], found[MAX_FOUND];
        int match[2];
        double a = otf_test_uniform(&rng, 0, 2 * M_PI);
        double r1 = otf_test_uniform(&rng, 7.5, 10), r2 = otf_test_uniform(&rng, 7.5, 10);
        otf_render_options o = render_options(20, 500 + (uint64_t)trial);
        size_t count, k;
        scene[0] = otf_scene_sphere(128 + otf_test_uniform(&rng, -1, 1), 128, r1, OTF_SPHERE_MOBILE);
        scene[1] = otf_scene_sphere(scene[0].x_px + (r1 + r2) * cos(a), 128 + (r1 + r2) * sin(a), r2,
                             OTF_SPHERE_MOBILE);
        render(frame, &o, scene, 2);
        count = detect16(found, vision, frame);
        ck_assert_uint_eq(count, 2);
        otf_scene_match(match, scene, 2, found, count);
        for (k = 0; k < 2; ++k) {
            const otf_sphere *d = &found[match[k]];
            const otf_sphere *other = &scene[1 - k];
            double ux = other->x_px - scene[k].x_px, uy = other->y_px - scene[k].y_px;
            double norm = hypot(ux, uy);
            ck_assert_int_ge(match[k], 0);
            ck_assert_int_eq(d->neighbours, 1);
            /* the error along the line to the neighbour: positive means pulled toward it */
            bias += ((d->x_px - scene[k].x_px) * ux + (d->y_px - scene[k].y_px) * uy) / norm;
        }
    }
    ck_assert_double_le(fabs(bias / 32.0), 0.02);
    otf_vision_free(vision);
}
END_TEST

/* The same frame in 8 bits, and in a buffer with padded rows, gives the same spheres. */
START_TEST(eight_bit_and_padded_frames) {
    static uint16_t frame16[SIDE * SIDE];
    static unsigned char frame8[SIDE * (SIDE + 13)];
    otf_sphere scene[2], a[MAX_FOUND], b[MAX_FOUND];
    otf_vision *vision = NULL;
    otf_render_options o = render_options(30, 3);
    size_t ca, cb, k;
    int x, y;
    scene[0] = otf_scene_sphere(60.4, 70.2, 9, OTF_SPHERE_MOBILE);
    scene[1] = otf_scene_sphere(150.7, 180.9, 8.5, OTF_SPHERE_MOBILE);
    o.gain_adu_per_e = 0.25; /* keeps the frame within 8 bits */
    render(frame16, &o, scene, 2);
    for (y = 0; y < SIDE; ++y)
        for (x = 0; x < SIDE + 13; ++x)
            frame8[y * (SIDE + 13) + x] = x < SIDE ? (unsigned char)frame16[y * SIDE + x] : 255;
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    ca = detect16(a, vision, frame16);
    OTF_ASSERT_OK(otf_vision_detect(&cb, vision, frame8, SIDE, SIDE, SIDE + 13, OTF_PIXEL_GRAY8));
    OTF_ASSERT_OK(otf_vision_spheres(b, MAX_FOUND, vision, sizeof(otf_sphere)));
    ck_assert_uint_eq(ca, 2);
    ck_assert_uint_eq(cb, 2);
    for (k = 0; k < 2; ++k) {
        ck_assert_double_eq_tol(a[k].x_px, b[k].x_px, 1e-9);
        ck_assert_double_eq_tol(a[k].radius_px, b[k].radius_px, 1e-9);
        ck_assert_double_eq_tol(a[k].x_px, scene[k].x_px, 0.1);
    }
    otf_vision_free(vision);
}
END_TEST

/* A flat frame, pure noise and a frame of one pixel hold no sphere. */
START_TEST(empty_frames_give_no_spheres) {
    static uint16_t frame[SIDE * SIDE];
    otf_vision *vision = NULL;
    otf_render_options o = render_options(20, 11);
    uint16_t one = 1000;
    size_t count = 99;
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    memset(frame, 0, sizeof frame);
    OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame, SIDE, SIDE, SIDE * 2, OTF_PIXEL_GRAY16));
    ck_assert_uint_eq(count, 0);
    OTF_ASSERT_OK(otf_vision_spheres(NULL, 0, vision, sizeof(otf_sphere)));
    render(frame, &o, NULL, 0);
    count = 99;
    OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame, SIDE, SIDE, SIDE * 2, OTF_PIXEL_GRAY16));
    ck_assert_uint_eq(count, 0);
    count = 99;
    OTF_ASSERT_OK(otf_vision_detect(&count, vision, &one, 1, 1, 2, OTF_PIXEL_GRAY16));
    ck_assert_uint_eq(count, 0);
    /* a bright smear far larger than any sphere in range is no sphere */
    {
        int x, y;
        render(frame, &o, NULL, 0);
        for (y = 40; y < 200; ++y)
            for (x = 30; x < 220; ++x) frame[y * SIDE + x] += 800;
        count = 99;
        OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame, SIDE, SIDE, SIDE * 2, OTF_PIXEL_GRAY16));
        ck_assert_uint_eq(count, 0);
    }
    otf_vision_free(vision);
}
END_TEST

/* A camera's hot and dead pixels (1 % of them, on and off the spheres) change nothing
 * found: the same spheres, centres within 0.05 px of the clean frame's; and a frame of hot
 * pixels alone holds no sphere. */
START_TEST(hot_and_dead_pixels_change_nothing) {
    static uint16_t clean[SIDE * SIDE], spoilt[SIDE * SIDE];
    otf_vision *vision = NULL;
    otf_test_rng rng = {31};
    otf_sphere scene[16], a[MAX_FOUND], b[MAX_FOUND];
    int match[16];
    otf_render_options o = render_options(20, 31);
    size_t n = otf_scene_make(scene, &rng, SIDE, SIDE, 3, 2), ca, cb, i, k;
    render(clean, &o, scene, n);
    for (i = 0; i < SIDE * SIDE; ++i) {
        const double u = otf_test_uniform(&rng, 0, 1);
        spoilt[i] = u < 0.008 ? 65535 : u < 0.01 ? 0 : clean[i];
    }
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    ca = detect16(a, vision, clean);
    cb = detect16(b, vision, spoilt);
    ck_assert_uint_eq(ca, n);
    ck_assert_uint_eq(cb, n);
    otf_scene_match(match, a, ca, b, cb);
    for (k = 0; k < ca; ++k) {
        ck_assert_int_ge(match[k], 0);
        ck_assert_double_le(hypot(b[match[k]].x_px - a[k].x_px, b[match[k]].y_px - a[k].y_px), 0.05);
    }
    for (i = 0; i < SIDE * SIDE; ++i) spoilt[i] = otf_test_uniform(&rng, 0, 1) < 0.01 ? 65535 : 100;
    cb = detect16(b, vision, spoilt);
    ck_assert_uint_eq(cb, 0);
    otf_vision_free(vision);
}
END_TEST

/* Anchors (twice as bright under the laser) and mobile spheres are told apart from one
 * frame's intensities; a frame of one kind only cannot say which kind, so it says unknown. */
START_TEST(classification_from_intensity) {
    static uint16_t frame[SIDE * SIDE];
    otf_vision *vision = NULL;
    size_t f, k, right = 0, total = 0;
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    for (f = 0; f < 6; ++f) {
        otf_test_rng rng = {300 + f};
        otf_sphere scene[16], found[MAX_FOUND];
        int match[16];
        otf_render_options o = render_options(20, 300 + f);
        size_t n = otf_scene_make(scene, &rng, SIDE, SIDE, 4, 1), count;
        scene[0].kind = OTF_SPHERE_ANCHOR; /* at least one of each */
        scene[1].kind = OTF_SPHERE_MOBILE;
        render(frame, &o, scene, n);
        count = detect16(found, vision, frame);
        otf_scene_match(match, scene, n, found, count);
        for (k = 0; k < n; ++k) {
            ck_assert_int_ge(match[k], 0);
            right += found[match[k]].kind == scene[k].kind;
            ++total;
        }
    }
    ck_assert_uint_eq(right, total);
    {
        otf_sphere scene[3], found[MAX_FOUND];
        otf_render_options o = render_options(20, 9);
        size_t count;
        scene[0] = otf_scene_sphere(50, 50, 9, OTF_SPHERE_MOBILE);
        scene[1] = otf_scene_sphere(150, 60, 8, OTF_SPHERE_MOBILE);
        scene[2] = otf_scene_sphere(100, 180, 9.5, OTF_SPHERE_MOBILE);
        render(frame, &o, scene, 3);
        count = detect16(found, vision, frame);
        ck_assert_uint_eq(count, 3);
        for (k = 0; k < count; ++k) ck_assert_int_eq(found[k].kind, OTF_SPHERE_UNKNOWN);
    }
    otf_vision_free(vision);
}
END_TEST

/* With the fluorescence channel, detection leaves the kind open and a fluorescence frame
 * (anchors glow, mobile spheres are dark) decides it. */
START_TEST(classification_from_a_fluorescence_frame) {
    static uint16_t bright[SIDE * SIDE], glow[SIDE * SIDE];
    otf_vision_options vo;
    otf_vision *vision = NULL;
    otf_sphere scene[4], found[MAX_FOUND], anchors[2];
    otf_render_options o = render_options(20, 5);
    int match[4];
    size_t count, k;
    scene[0] = otf_scene_sphere(60, 60, 9, OTF_SPHERE_MOBILE);
    scene[1] = otf_scene_sphere(78, 60, 9, OTF_SPHERE_ANCHOR); /* touching its mobile partner */
    scene[2] = otf_scene_sphere(180, 170, 8.5, OTF_SPHERE_MOBILE);
    scene[3] = otf_scene_sphere(90, 190, 9.5, OTF_SPHERE_ANCHOR);
    OTF_ASSERT_OK(otf_vision_options_init(&vo, sizeof vo));
    vo.classify_channel = OTF_CLASSIFY_FLUORESCENCE;
    OTF_ASSERT_OK(otf_vision_new(&vision, &vo));
    o.anchor_brightness = 1.0; /* in bright field the kinds look alike */
    render(bright, &o, scene, 4);
    anchors[0] = scene[1];
    anchors[1] = scene[3];
    o.seed = 6;
    render(glow, &o, anchors, 2);
    count = detect16(found, vision, bright);
    ck_assert_uint_eq(count, 4);
    for (k = 0; k < count; ++k) ck_assert_int_eq(found[k].kind, OTF_SPHERE_UNKNOWN);
    OTF_ASSERT_OK(otf_vision_classify(vision, glow, SIDE, SIDE, SIDE * 2, OTF_PIXEL_GRAY16));
    OTF_ASSERT_OK(otf_vision_spheres(found, MAX_FOUND, vision, sizeof(otf_sphere)));
    otf_scene_match(match, scene, 4, found, count);
    for (k = 0; k < 4; ++k) ck_assert_int_eq(found[match[k]].kind, scene[k].kind);
    otf_vision_free(vision);
}
END_TEST

/* An older, shorter otf_sphere record gets the fields it has; nothing past it is touched. */
START_TEST(older_records_get_their_prefix) {
    typedef struct older_sphere {
        uint32_t struct_size;
        int32_t id, kind, neighbours;
        double x_px, y_px, radius_px;
    } older_sphere;
    static uint16_t frame[SIDE * SIDE];
    older_sphere old[3];
    otf_sphere scene[2];
    otf_vision *vision = NULL;
    otf_render_options o = render_options(20, 2);
    size_t count;
    scene[0] = otf_scene_sphere(60, 60, 9, OTF_SPHERE_MOBILE);
    scene[1] = otf_scene_sphere(160, 170, 9, OTF_SPHERE_MOBILE);
    /* the renderer reads the older records too */
    memset(old, 0xA5, sizeof old);
    memcpy(&old[0], &scene[0], sizeof old[0]);
    memcpy(&old[1], &scene[1], sizeof old[1]);
    OTF_ASSERT_OK(otf_vision_render(frame, sizeof frame, SIDE, SIDE, SIDE * 2, &o,
                                    (const otf_sphere *)old, 2, sizeof(older_sphere)));
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame, SIDE, SIDE, SIDE * 2, OTF_PIXEL_GRAY16));
    ck_assert_uint_eq(count, 2);
    OTF_ASSERT_OK(otf_vision_spheres((otf_sphere *)old, 2, vision, sizeof(older_sphere)));
    ck_assert_uint_eq(old[0].struct_size, sizeof(older_sphere));
    ck_assert_double_eq_tol(old[1].x_px, 160, 0.1);
    ck_assert_uint_eq(((unsigned char *)&old[2])[0], 0xA5);
    otf_vision_free(vision);
}
END_TEST

START_TEST(bad_frames_are_refused) {
    static uint16_t frame[SIDE * SIDE];
    otf_vision *vision = NULL;
    otf_sphere out[1];
    size_t count = 42;
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    OTF_ASSERT_FAILS(otf_vision_classify(vision, frame, SIDE, SIDE, SIDE * 2, 16), OTF_E_INVALID_ARG, "otf_vision_detect");
    OTF_ASSERT_FAILS(otf_vision_detect(NULL, vision, frame, SIDE, SIDE, SIDE * 2, 16), OTF_E_NULL, "out_count");
    OTF_ASSERT_FAILS(otf_vision_detect(&count, NULL, frame, SIDE, SIDE, SIDE * 2, 16), OTF_E_NULL, "vision");
    OTF_ASSERT_FAILS(otf_vision_detect(&count, vision, NULL, SIDE, SIDE, SIDE * 2, 16), OTF_E_NULL, "pixels");
    OTF_ASSERT_FAILS(otf_vision_detect(&count, vision, frame, 0, SIDE, SIDE * 2, 16), OTF_E_INVALID_ARG, "1 to 65536");
    OTF_ASSERT_FAILS(otf_vision_detect(&count, vision, frame, SIDE, -3, SIDE * 2, 16), OTF_E_INVALID_ARG, "1 to 65536");
    OTF_ASSERT_FAILS(otf_vision_detect(&count, vision, frame, 70000, 1, 140000, 16), OTF_E_INVALID_ARG, "1 to 65536");
    OTF_ASSERT_FAILS(otf_vision_detect(&count, vision, frame, SIDE, SIDE, SIDE, 16), OTF_E_INVALID_ARG, "stride_bytes");
    OTF_ASSERT_FAILS(otf_vision_detect(&count, vision, frame, SIDE, SIDE, SIDE * 2 + 1, 16), OTF_E_INVALID_ARG, "multiple");
    OTF_ASSERT_FAILS(otf_vision_detect(&count, vision, frame, SIDE, SIDE, SIDE * 2, 12), OTF_E_INVALID_ARG, "pixel_format");
    ck_assert_uint_eq(count, 42);
    /* the handle keeps its own copy of the message */
    ck_assert_int_gt(otf_vision_last_error_copy(NULL, 0, vision), 0);
    ck_assert_int_eq(otf_vision_last_error_copy(NULL, 0, NULL), OTF_E_NULL);
    /* classification needs a frame of the detection's size */
    memset(frame, 0, sizeof frame);
    OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame, SIDE, SIDE, SIDE * 2, 16));
    OTF_ASSERT_FAILS(otf_vision_classify(vision, frame, SIDE / 2, SIDE, SIDE * 2, 16), OTF_E_INVALID_ARG, "detection frame");
    OTF_ASSERT_FAILS(otf_vision_classify(NULL, frame, SIDE, SIDE, SIDE * 2, 16), OTF_E_NULL, "vision");
    /* copies: record size and capacity */
    {
        otf_sphere scene[1];
        otf_render_options o = render_options(20, 1);
        scene[0] = otf_scene_sphere(100, 100, 9, OTF_SPHERE_MOBILE);
        render(frame, &o, scene, 1);
        OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame, SIDE, SIDE, SIDE * 2, 16));
        ck_assert_uint_eq(count, 1);
        OTF_ASSERT_FAILS(otf_vision_spheres(out, 0, vision, sizeof(otf_sphere)), OTF_E_CAPACITY, "out_capacity");
        OTF_ASSERT_FAILS(otf_vision_spheres(NULL, 1, vision, sizeof(otf_sphere)), OTF_E_NULL, "out");
        OTF_ASSERT_FAILS(otf_vision_spheres(out, 1, vision, 2), OTF_E_STRUCT_SIZE, "struct_size");
        OTF_ASSERT_FAILS(otf_vision_spheres(out, 1, vision, 10), OTF_E_STRUCT_SIZE, "inside a field");
        OTF_ASSERT_FAILS(otf_vision_spheres(out, 1, NULL, sizeof(otf_sphere)), OTF_E_NULL, "vision");
    }
    otf_vision_free(vision);
    otf_vision_free(NULL);
}
END_TEST

START_TEST(bad_options_make_no_handle) {
    otf_vision_options o;
    otf_vision *vision = NULL;
    OTF_ASSERT_FAILS(otf_vision_options_init(NULL, sizeof o), OTF_E_NULL, "opts");
    OTF_ASSERT_FAILS(otf_vision_options_init(&o, 6), OTF_E_STRUCT_SIZE, "struct_size");
#define REFUSED(field, value, status, fragment)                                  \
    do {                                                                         \
        OTF_ASSERT_OK(otf_vision_options_init(&o, sizeof o));                    \
        o.field = value;                                                         \
        OTF_ASSERT_FAILS(otf_vision_new(&vision, &o), status, fragment);         \
        ck_assert_ptr_null(vision);                                              \
    } while (0)
    REFUSED(pixel_size_um, 0.0, OTF_E_DOMAIN, "pixel_size_um");
    REFUSED(pixel_size_um, NAN, OTF_E_INVALID_ARG, "pixel_size_um");
    REFUSED(min_radius_px, 1.4, OTF_E_DOMAIN, "radius range");
    REFUSED(max_radius_px, 1.9, OTF_E_DOMAIN, "radius range");
    REFUSED(contrast, 4, OTF_E_INVALID_ARG, "contrast");
    REFUSED(refine, 2, OTF_E_INVALID_ARG, "refine");
    REFUSED(refine, -1, OTF_E_INVALID_ARG, "OTF_REFINE_PROFILE");
    REFUSED(max_radius_px, 500.0, OTF_E_DOMAIN, "radius range");
    REFUSED(max_radius_px, INFINITY, OTF_E_INVALID_ARG, "max_radius_px");
    REFUSED(threshold_policy, 7, OTF_E_INVALID_ARG, "threshold_policy");
    REFUSED(threshold, NAN, OTF_E_INVALID_ARG, "threshold");
    REFUSED(classify_channel, -1, OTF_E_INVALID_ARG, "classify_channel");
    REFUSED(class_contrast, 1.0, OTF_E_DOMAIN, "class_contrast");
    REFUSED(reserved0, 1, OTF_E_INVALID_ARG, "reserved0");
#undef REFUSED
    OTF_ASSERT_FAILS(otf_vision_new(NULL, NULL), OTF_E_NULL, "out");
    /* options read back */
    OTF_ASSERT_OK(otf_vision_options_init(&o, sizeof o));
    o.min_radius_px = 6.5;
    OTF_ASSERT_OK(otf_vision_new(&vision, &o));
    o.min_radius_px = 0;
    OTF_ASSERT_OK(otf_vision_get_options(&o, vision));
    ck_assert_double_eq(o.min_radius_px, 6.5);
    ck_assert_double_eq(o.pixel_size_um, 0.2);
    OTF_ASSERT_FAILS(otf_vision_get_options(NULL, vision), OTF_E_NULL, "opts");
    otf_vision_free(vision);
}
END_TEST

START_TEST(bad_render_input_writes_nothing) {
    static uint16_t frame[SIDE * SIDE];
    otf_render_options o;
    otf_sphere s = otf_scene_sphere(100, 100, 9, OTF_SPHERE_MOBILE);
    size_t i;
    memset(frame, 0x5A, sizeof frame);
#define RENDER_FAILS(opts, spheres, n, status, fragment)                                    \
    OTF_ASSERT_FAILS(otf_vision_render(frame, sizeof frame, SIDE, SIDE, SIDE * 2, opts,      \
                                       spheres, n, sizeof(otf_sphere)),                      \
                     status, fragment)
#define OPTION_FAILS(field, value, status, fragment)   \
    do {                                               \
        o = render_options(20, 1);                     \
        o.field = value;                               \
        RENDER_FAILS(&o, &s, 1, status, fragment);     \
    } while (0)
    OPTION_FAILS(snr, 0.0, OTF_E_DOMAIN, "snr");
    OPTION_FAILS(snr, NAN, OTF_E_INVALID_ARG, "snr");
    OPTION_FAILS(background_e, -1.0, OTF_E_DOMAIN, "background_e");
    OPTION_FAILS(read_noise_e, INFINITY, OTF_E_INVALID_ARG, "read_noise_e");
    OPTION_FAILS(gain_adu_per_e, -0.5, OTF_E_DOMAIN, "gain_adu_per_e");
    OPTION_FAILS(psf_sigma_px, 0.01, OTF_E_DOMAIN, "psf_sigma_px");
    OPTION_FAILS(anchor_brightness, 0.0, OTF_E_DOMAIN, "anchor_brightness");
    OPTION_FAILS(noise, 2, OTF_E_INVALID_ARG, "noise");
    OPTION_FAILS(pixel_format, 32, OTF_E_INVALID_ARG, "pixel_format");
    /* bounds that keep a render's time and memory set by the frame (issue 18) */
    OPTION_FAILS(background_e, 1e20, OTF_E_DOMAIN, "at most 1e9");
    OPTION_FAILS(psf_sigma_px, 1e6, OTF_E_DOMAIN, "0.1 to 50");
    OPTION_FAILS(model, 5, OTF_E_INVALID_ARG, "otf_image_model");
    OPTION_FAILS(ring_ratio, 0.0, OTF_E_DOMAIN, "ring_ratio");
    OPTION_FAILS(reserved1, 3, OTF_E_INVALID_ARG, "reserved1");
    /* a dark sphere deeper than the light around it */
    OPTION_FAILS(model, OTF_MODEL_DARK_DISC, OTF_E_DOMAIN, "does not fit in a background");
    {
        /* 1e5 spheres in a small frame: refused at once, not drawn for a minute */
        static otf_sphere many[100000];
        for (i = 0; i < 100000; ++i) many[i] = otf_scene_sphere(100, 100, 9, OTF_SPHERE_MOBILE);
        o = render_options(20, 1);
        RENDER_FAILS(&o, many, 100000, OTF_E_DOMAIN, "64 times the frame");
    }
    o = render_options(20, 1);
    s.x_px = NAN;
    RENDER_FAILS(&o, &s, 1, OTF_E_INVALID_ARG, "x_px (sphere 0)");
    s = otf_scene_sphere(100, 100, -2, OTF_SPHERE_MOBILE);
    RENDER_FAILS(&o, &s, 1, OTF_E_DOMAIN, "radius_px (sphere 0)");
    s = otf_scene_sphere(100, 100, 9, 5);
    RENDER_FAILS(&o, &s, 1, OTF_E_INVALID_ARG, "kind");
    s = otf_scene_sphere(100, 100, 9, OTF_SPHERE_MOBILE);
    RENDER_FAILS(&o, NULL, 1, OTF_E_NULL, "spheres");
    OTF_ASSERT_FAILS(otf_vision_render(frame, sizeof frame - 1, SIDE, SIDE, SIDE * 2, &o, &s, 1,
                                       sizeof(otf_sphere)),
                     OTF_E_CAPACITY, "out_capacity_bytes");
    OTF_ASSERT_FAILS(otf_vision_render(NULL, sizeof frame, SIDE, SIDE, SIDE * 2, &o, &s, 1,
                                       sizeof(otf_sphere)),
                     OTF_E_NULL, "out_pixels");
    OTF_ASSERT_FAILS(otf_vision_render(frame, sizeof frame, SIDE, SIDE, SIDE * 2, &o, &s, 1, 3),
                     OTF_E_STRUCT_SIZE, "struct_size");
    for (i = 0; i < SIDE * SIDE; ++i) ck_assert_uint_eq(frame[i], 0x5A5A);
#undef OPTION_FAILS
#undef RENDER_FAILS
}
END_TEST


/* A frame of one species (kind mobile) in o's model: 4 spheres in touching pairs, then 3
 * isolated ones (otf_scene_make); returns their number. */
static size_t one_species_frame(uint16_t *frame, otf_sphere *scene, otf_render_options *o, uint64_t seed) {
    otf_test_rng rng = {seed};
    const size_t n = otf_scene_make(scene, &rng, SIDE, SIDE, 3, 2);
    size_t k;
    for (k = 0; k < n; ++k) scene[k].kind = OTF_SPHERE_MOBILE;
    o->seed = seed;
    render(frame, o, scene, n);
    return n;
}

/* Each image model, rendered with its known truth (isolated spheres and touching pairs,
 * one species), is found whole: recall and precision 1, radius RMS <= 0.2 px, and where
 * the profile is fitted (discs, domes) a centre RMS within 1.5 x the Cramer-Rao bound of an
 * isolated sphere; rings (no profile fitted: radial symmetry) within 0.1 px. The automatic
 * contrast picks the model's polarity, and every detection names the model it was fitted
 * with. */
START_TEST(every_image_model_known_truth) {
    static uint16_t frame[SIDE * SIDE];
    static const int models[] = {OTF_MODEL_BRIGHT_DISC, OTF_MODEL_DARK_DISC, OTF_MODEL_DARK_RING,
                                 OTF_MODEL_BRIGHT_RING, OTF_MODEL_DOME};
    const int model = models[_i];
    const int ring = model == OTF_MODEL_DARK_RING || model == OTF_MODEL_BRIGHT_RING;
    otf_vision *vision = NULL;
    double se_iso = 0, se_r = 0, crb;
    size_t n_iso = 0, n_total = 0, n_found = 0, f, k;
    otf_render_options o = render_options(20, 1);
    o.model = model;
    if (model != OTF_MODEL_BRIGHT_DISC && model != OTF_MODEL_DOME) o.background_e = 4000;
    crb = otf_model_crb_px(&o, 9.0);
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    for (f = 0; f < 6; ++f) {
        otf_sphere scene[16], found[MAX_FOUND];
        int match[16];
        const size_t n = one_species_frame(frame, scene, &o, 700 + f);
        const size_t count = detect16(found, vision, frame);
        otf_scene_match(match, scene, n, found, count);
        n_total += n;
        n_found += count;
        for (k = 0; k < n; ++k) {
            const otf_sphere *d;
            ck_assert_msg(match[k] >= 0, "model %d frame %zu: sphere %zu at (%.2f, %.2f) not found", model, f, k,
                          scene[k].x_px, scene[k].y_px);
            d = &found[match[k]];
            ck_assert_int_eq(d->model, model);
            ck_assert_int_eq(d->kind, OTF_SPHERE_UNKNOWN); /* one species: no classes */
            se_r += pow(d->radius_px - scene[k].radius_px, 2);
            if (k >= 4) {
                se_iso += pow(d->x_px - scene[k].x_px, 2) + pow(d->y_px - scene[k].y_px, 2);
                ++n_iso;
            }
        }
    }
    ck_assert_uint_eq(n_found, n_total);
    ck_assert_double_le(sqrt(se_r / n_total), 0.2);
    if (ring)
        ck_assert_double_le(sqrt(se_iso / (2.0 * n_iso)), 0.1);
    else
        ck_assert_msg(sqrt(se_iso / (2.0 * n_iso)) <= 1.5 * crb, "model %d: centre RMS %.4f px, CRB %.4f px", model,
                      sqrt(se_iso / (2.0 * n_iso)), crb);
    otf_vision_free(vision);
}
END_TEST

/* Without a fit (OTF_REFINE_RADIAL: the brightness centre and the half-height edge), on
 * bright and dark discs at SNR 20 and bright discs in 8 bits at SNR 10: recall and
 * precision >= 0.98; every detection flagged OTF_SPHERE_NO_FIT with its disc model; radius
 * RMS <= 0.2 px (0.03-0.07 measured); isolated centres within 2 x the CRB (1.3-1.6 x), their
 * sigma_px within a factor 1.25 of the errors (0.95-1.02; without the plateau's shot noise
 * 1.34 on bright discs); touching pairs within 0.25 px (their neighbour's blur is not
 * modelled: 0.09-0.15 px; 0.37-0.48 if the pixels left were not symmetric). */
START_TEST(without_a_fit_known_truth) {
    static uint16_t frame[SIDE * SIDE];
    static unsigned char frame8[SIDE * SIDE];
    const int model = _i == 1 ? OTF_MODEL_DARK_DISC : OTF_MODEL_BRIGHT_DISC, eight_bit = _i == 2;
    otf_vision *vision = NULL;
    otf_vision_options vo;
    double se_iso = 0, se_touch = 0, se_r = 0, sigma2 = 0, crb;
    size_t n_iso = 0, n_touch = 0, n_total = 0, n_found = 0, n_matched = 0, f, k, i;
    otf_render_options o = render_options(eight_bit ? 10 : 20, 1);
    o.model = model;
    if (model == OTF_MODEL_DARK_DISC) o.background_e = 4000;
    if (eight_bit) o.gain_adu_per_e = 200.0 / (o.background_e + 3.0 * o.snr * sqrt(o.background_e + 25.0));
    crb = otf_model_crb_px(&o, 9.0);
    OTF_ASSERT_OK(otf_vision_options_init(&vo, sizeof vo));
    vo.refine = OTF_REFINE_RADIAL;
    OTF_ASSERT_OK(otf_vision_new(&vision, &vo));
    for (f = 0; f < 12; ++f) {
        otf_sphere scene[16], found[MAX_FOUND];
        int match[16];
        const size_t n = one_species_frame(frame, scene, &o, 1700 + f);
        size_t count;
        if (eight_bit) {
            for (i = 0; i < SIDE * SIDE; ++i) frame8[i] = (unsigned char)(frame[i] > 255 ? 255 : frame[i]);
            OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame8, SIDE, SIDE, SIDE, OTF_PIXEL_GRAY8));
            ck_assert_uint_le(count, MAX_FOUND);
            OTF_ASSERT_OK(otf_vision_spheres(found, MAX_FOUND, vision, sizeof(otf_sphere)));
        } else {
            count = detect16(found, vision, frame);
        }
        otf_scene_match(match, scene, n, found, count);
        n_total += n;
        n_found += count;
        for (k = 0; k < count; ++k) {
            ck_assert_int_eq(found[k].model, model);
            ck_assert(found[k].flags & OTF_SPHERE_NO_FIT);
        }
        for (k = 0; k < n; ++k) {
            const otf_sphere *d;
            double e2;
            if (match[k] < 0) continue;
            d = &found[match[k]];
            ++n_matched;
            e2 = pow(d->x_px - scene[k].x_px, 2) + pow(d->y_px - scene[k].y_px, 2);
            se_r += pow(d->radius_px - scene[k].radius_px, 2);
            if (k < 4) {
                se_touch += e2, ++n_touch;
            } else {
                ck_assert(isfinite(d->sigma_px));
                se_iso += e2, ++n_iso;
                sigma2 += 2.0 * d->sigma_px * d->sigma_px;
            }
        }
    }
    ck_assert_double_ge((double)n_matched / n_total, 0.98);
    ck_assert_double_ge((double)n_matched / n_found, 0.98);
    ck_assert_double_le(sqrt(se_r / n_matched), 0.2);
    ck_assert_msg(sqrt(se_iso / (2.0 * n_iso)) <= 2.0 * crb, "model %d: centre RMS %.4f px, CRB %.4f px", model,
                  sqrt(se_iso / (2.0 * n_iso)), crb);
    ck_assert_double_le(sqrt(se_touch / (2.0 * n_touch)), 0.25);
    /* the standard errors say what the errors are */
    ck_assert_double_le(sqrt(se_iso / sigma2), 1.25);
    ck_assert_double_ge(sqrt(se_iso / sigma2), 1.0 / 1.25);
    otf_vision_free(vision);
}
END_TEST

/* An 8-bit frame with a near-black, low-noise background (median absolute deviation 0 or 1
 * grey level) and clusters of touching beads: every bead found, none invented (issue 17:
 * the threshold sat one level above the background and glow joined the clusters). */
START_TEST(quantised_eight_bit_clusters) {
    static uint16_t frame16[SIDE * SIDE];
    static unsigned char frame8[SIDE * SIDE];
    otf_vision *vision = NULL;
    otf_test_rng rng = {41};
    otf_sphere scene[64], found[MAX_FOUND];
    int match[64];
    otf_render_options o = render_options(60, 41);
    size_t n = otf_crowd_make(scene, &rng, SIDE, SIDE, 40, 5, 7, 9, 6.0), count, k, i;
    o.background_e = 4;
    o.read_noise_e = 0.5;
    o.gain_adu_per_e = 1.0;
    render(frame16, &o, scene, n);
    for (i = 0; i < SIDE * SIDE; ++i) frame8[i] = (unsigned char)(frame16[i] > 255 ? 255 : frame16[i]);
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame8, SIDE, SIDE, SIDE, OTF_PIXEL_GRAY8));
    ck_assert_uint_le(count, MAX_FOUND);
    OTF_ASSERT_OK(otf_vision_spheres(found, MAX_FOUND, vision, sizeof(otf_sphere)));
    otf_scene_match(match, scene, n, found, count);
    ck_assert_uint_ge(n, 30);
    for (k = 0; k < n; ++k)
        ck_assert_msg(match[k] >= 0, "bead %zu at (%.1f, %.1f) not found", k, scene[k].x_px, scene[k].y_px);
    ck_assert_uint_eq(count, n);
    otf_vision_free(vision);
}
END_TEST

/* A crowded field: 600 beads in clusters of 6 over 1024 x 1024 px (issue 17: a component
 * wider than the largest sphere was skipped whole). Recall and precision >= 0.98, with the
 * profile fit and without one. */
START_TEST(crowded_field_of_600_beads) {
    enum { side = 1024, n_max = 600 };
    static uint16_t frame[side * side];
    static otf_sphere scene[n_max], found[2 * n_max];
    static int match[n_max];
    otf_vision *vision = NULL;
    otf_vision_options vo;
    otf_test_rng rng = {91};
    otf_render_options o = render_options(20, 91);
    size_t n = otf_crowd_make(scene, &rng, side, side, n_max, 6, 8, 10, 6.0), count, k, matched = 0;
    ck_assert_uint_eq(n, n_max);
    OTF_ASSERT_OK(otf_vision_render(frame, sizeof frame, side, side, side * 2, &o, scene, n, sizeof(otf_sphere)));
    OTF_ASSERT_OK(otf_vision_options_init(&vo, sizeof vo));
    /* with the profile fit, then without a fit */
    for (vo.refine = OTF_REFINE_PROFILE; vo.refine <= OTF_REFINE_RADIAL; ++vo.refine) {
        OTF_ASSERT_OK(otf_vision_new(&vision, &vo));
        OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame, side, side, side * 2, OTF_PIXEL_GRAY16));
        ck_assert_uint_le(count, 2 * n_max);
        OTF_ASSERT_OK(otf_vision_spheres(found, 2 * n_max, vision, sizeof(otf_sphere)));
        otf_scene_match(match, scene, n, found, count);
        for (k = 0, matched = 0; k < n; ++k) matched += match[k] >= 0;
        ck_assert_double_ge((double)matched / n, 0.98);
        ck_assert_double_ge((double)matched / count, 0.98);
        otf_vision_free(vision);
    }
}
END_TEST

/* Uncertainties are real standard errors or NaN with OTF_SPHERE_NO_SIGMA, never 0 or
 * larger than the sphere; the quality is in [0, 1]. Over every model, with the profile fit
 * and without one. */
START_TEST(uncertainties_are_honest) {
    static uint16_t frame[SIDE * SIDE];
    int model;
    otf_vision *vision = NULL;
    otf_vision_options vo;
    OTF_ASSERT_OK(otf_vision_options_init(&vo, sizeof vo));
    vo.refine = _i; /* the profile fit, then none */
    OTF_ASSERT_OK(otf_vision_new(&vision, &vo));
    for (model = OTF_MODEL_BRIGHT_DISC; model <= OTF_MODEL_DOME; ++model) {
        otf_test_rng rng = {800 + (uint64_t)model};
        otf_sphere scene[16], found[MAX_FOUND];
        otf_render_options o = render_options(8, 800 + (uint64_t)model);
        size_t n = otf_scene_make(scene, &rng, SIDE, SIDE, 4, 3), count, k;
        o.model = model;
        if (model != OTF_MODEL_BRIGHT_DISC && model != OTF_MODEL_DOME) o.background_e = 4000;
        render(frame, &o, scene, n);
        count = detect16(found, vision, frame);
        ck_assert_uint_gt(count, 0);
        for (k = 0; k < count; ++k) {
            const otf_sphere *d = &found[k];
            if (d->flags & OTF_SPHERE_NO_SIGMA) {
                ck_assert(isnan(d->sigma_px) || isnan(d->sigma_radius_px));
            } else {
                ck_assert_double_gt(d->sigma_px, 0.0);
                ck_assert_double_lt(d->sigma_px, d->radius_px);
                ck_assert_double_gt(d->sigma_radius_px, 0.0);
            }
            ck_assert_double_ge(d->quality, 0.0);
            ck_assert_double_le(d->quality, 1.0);
        }
    }
    otf_vision_free(vision);
}
END_TEST

/* One species whose brightness varies by +-25 % is never split into anchors and mobile
 * spheres (issue 17: 50 anchors / 2 mobile or 1 / 95 on the same image); two species a
 * factor 2 apart are. */
START_TEST(kinds_only_for_separated_classes) {
    enum { side = 512 };
    static uint16_t frame[side * side];
    otf_vision *vision = NULL;
    int trial;
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    for (trial = 0; trial < 4; ++trial) {
        otf_test_rng rng = {900 + (uint64_t)trial};
        static otf_sphere scene[64], found[128];
        otf_render_options o = render_options(30, 900 + (uint64_t)trial);
        size_t n = otf_scene_make(scene, &rng, side, side, 30, 0), count, k;
        static uint16_t one[side * side];
        memset(frame, 0, sizeof frame);
        o.noise = 0;
        o.gain_adu_per_e = 1.0;
        /* each sphere its own brightness: rendered alone, without noise, and summed */
        for (k = 0; k < n; ++k) {
            size_t i;
            otf_render_options b = o;
            b.snr = 30 * otf_test_uniform(&rng, 0.75, 1.25);
            scene[k].kind = OTF_SPHERE_MOBILE;
            OTF_ASSERT_OK(otf_vision_render(one, sizeof one, side, side, side * 2, &b, &scene[k], 1, sizeof(otf_sphere)));
            for (i = 0; i < (size_t)side * side; ++i) frame[i] = (uint16_t)(frame[i] + one[i] - 100);
        }
        {
            /* background and noise on top */
            size_t i;
            otf_render_options noise = render_options(30, 950 + (uint64_t)trial);
            noise.gain_adu_per_e = 1.0;
            OTF_ASSERT_OK(otf_vision_render(one, sizeof one, side, side, side * 2, &noise, NULL, 0, sizeof(otf_sphere)));
            for (i = 0; i < (size_t)side * side; ++i) frame[i] = (uint16_t)(frame[i] + one[i]);
        }
        OTF_ASSERT_OK(otf_vision_detect(&count, vision, frame, side, side, side * 2, OTF_PIXEL_GRAY16));
        ck_assert_uint_eq(count, n);
        OTF_ASSERT_OK(otf_vision_spheres(found, 128, vision, sizeof(otf_sphere)));
        for (k = 0; k < count; ++k) ck_assert_int_eq(found[k].kind, OTF_SPHERE_UNKNOWN);
    }
    otf_vision_free(vision);
}
END_TEST

/* Small beads (radius 2-3 px, trackpy's usual size) are found with the default range. At
 * R ~ 2 PSF s.d. the radius and the blur trade off, so a radius is within 0.3 px for all but
 * one in 18, and within 0.6 px for all. */
START_TEST(small_beads_with_the_defaults) {
    static uint16_t frame[SIDE * SIDE];
    otf_vision *vision = NULL;
    otf_sphere scene[64], found[MAX_FOUND];
    int match[64];
    otf_render_options o = render_options(30, 61);
    size_t n = 0, count, k, off = 0;
    int i, j;
    for (j = 0; j < 6; ++j)
        for (i = 0; i < 6; ++i)
            scene[n++] = otf_scene_sphere(20.3 + 40 * i, 22.7 + 40 * j, 2.0 + 0.2 * ((i + j) % 6), OTF_SPHERE_MOBILE);
    render(frame, &o, scene, n);
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    count = detect16(found, vision, frame);
    otf_scene_match(match, scene, n, found, count);
    for (k = 0; k < n; ++k) {
        ck_assert_msg(match[k] >= 0, "bead %zu (r %.1f) not found", k, scene[k].radius_px);
        off += fabs(found[match[k]].radius_px - scene[k].radius_px) > 0.3;
        ck_assert_double_le(fabs(found[match[k]].radius_px - scene[k].radius_px), 0.6);
    }
    ck_assert_uint_eq(count, n);
    ck_assert_uint_le(off, n / 18);
    otf_vision_free(vision);
}
END_TEST

/* Every model's renderer conserves its integral: a disc (bright or dark) A pi R^2, a dome
 * A 2/3 pi R^2, and a ring (1 + k) A pi R^2 - k A pi (R + w)^2. */
START_TEST(every_model_renders_its_integral) {
    static uint16_t frame[SIDE * SIDE];
    int model;
    for (model = OTF_MODEL_BRIGHT_DISC; model <= OTF_MODEL_DOME; ++model) {
        otf_render_options o = render_options(10, 1);
        otf_sphere s = otf_scene_sphere(120.4, 130.6, 12.0, OTF_SPHERE_MOBILE);
        const double r = 12.0, w = 3.0, k = 1.0;
        double sum = 0, a, expect;
        size_t i;
        o.model = model;
        o.noise = 0;
        o.gain_adu_per_e = 1.0;
        o.read_noise_e = 0.0;
        o.background_e = 2000;
        a = 10.0 * sqrt(2000.0);
        render(frame, &o, &s, 1);
        for (i = 0; i < SIDE * SIDE; ++i) sum += frame[i] - 2000.0;
        expect = model == OTF_MODEL_BRIGHT_DISC ? a * M_PI * r * r
               : model == OTF_MODEL_DARK_DISC   ? -a * M_PI * r * r
               : model == OTF_MODEL_DOME        ? a * 2.0 / 3.0 * M_PI * r * r
               : model == OTF_MODEL_DARK_RING   ? -a * ((1 + k) * M_PI * r * r - k * M_PI * (r + w) * (r + w))
                                                : a * ((1 + k) * M_PI * r * r - k * M_PI * (r + w) * (r + w));
        ck_assert_msg(fabs(sum - expect) <= 2e-3 * a * M_PI * r * r, "model %d: %.1f, expected %.1f", model, sum, expect);
    }
}
END_TEST

static void region_refused(otf_vision *vision, const uint16_t *frame, const otf_vision_roi *roi, int status,
                           const char *message) {
    size_t count = 42;
    OTF_ASSERT_FAILS(otf_vision_detect_roi(&count, vision, frame, SIDE, SIDE, SIDE * 2, 16, roi), status, message);
    ck_assert_uint_eq(count, 42);
}

/* A region of a frame gives the spheres inside it, in the frame's coordinates; a NULL
 * region is the whole frame. */
START_TEST(regions_of_a_frame) {
    static uint16_t frame[SIDE * SIDE];
    otf_sphere scene[2], whole[MAX_FOUND], part[MAX_FOUND];
    otf_vision *vision = NULL;
    otf_vision_roi roi;
    otf_render_options o = render_options(20, 5);
    size_t cw, cp, k;
    scene[0] = otf_scene_sphere(60.4, 70.2, 9, OTF_SPHERE_MOBILE);
    scene[1] = otf_scene_sphere(180.7, 170.9, 8.5, OTF_SPHERE_MOBILE);
    render(frame, &o, scene, 2);
    OTF_ASSERT_OK(otf_vision_new(&vision, NULL));
    cw = detect16(whole, vision, frame);
    ck_assert_uint_eq(cw, 2);
    OTF_ASSERT_OK(otf_vision_detect_roi(&cp, vision, frame, SIDE, SIDE, SIDE * 2, OTF_PIXEL_GRAY16, NULL));
    OTF_ASSERT_OK(otf_vision_spheres(part, MAX_FOUND, vision, sizeof(otf_sphere)));
    ck_assert_uint_eq(cp, 2);
    for (k = 0; k < 2; ++k) ck_assert_double_eq(part[k].x_px, whole[k].x_px);
    OTF_ASSERT_OK(otf_vision_roi_init(&roi, sizeof roi));
    roi.x = 130;
    roi.y = 120;
    roi.width = 100;
    OTF_ASSERT_OK(otf_vision_detect_roi(&cp, vision, frame, SIDE, SIDE, SIDE * 2, OTF_PIXEL_GRAY16, &roi));
    ck_assert_uint_eq(cp, 1);
    OTF_ASSERT_OK(otf_vision_spheres(part, MAX_FOUND, vision, sizeof(otf_sphere)));
    ck_assert_double_eq_tol(part[0].x_px, scene[1].x_px, 0.1);
    ck_assert_double_eq_tol(part[0].y_px, scene[1].y_px, 0.1);
    ck_assert_double_eq_tol(part[0].x_px, whole[1].x_px, 0.02);
    ck_assert_double_eq_tol(part[0].x_um, 0.2 * part[0].x_px, 1e-12);
    ck_assert_int_eq(part[0].flags & OTF_SPHERE_AT_EDGE, 0);
    /* a region that cuts the sphere says so */
    roi.x = 0;
    roi.y = 0;
    roi.width = 64;
    roi.height = 70;
    OTF_ASSERT_OK(otf_vision_detect_roi(&cp, vision, frame, SIDE, SIDE, SIDE * 2, OTF_PIXEL_GRAY16, &roi));
    OTF_ASSERT_OK(otf_vision_spheres(part, MAX_FOUND, vision, sizeof(otf_sphere)));
    for (k = 0; k < cp; ++k) ck_assert_int_ne(part[k].flags & OTF_SPHERE_AT_EDGE, 0);
    /* bad regions */
    roi.x = 200;
    region_refused(vision, frame, &roi, OTF_E_INVALID_ARG, "inside the 256 x 256 frame");
    roi.x = -1;
    region_refused(vision, frame, &roi, OTF_E_INVALID_ARG, "inside");
    roi.x = 0;
    roi.single_sphere = 2;
    region_refused(vision, frame, &roi, OTF_E_INVALID_ARG, "single_sphere");
    roi.single_sphere = 0;
    roi.reserved0 = 1;
    region_refused(vision, frame, &roi, OTF_E_INVALID_ARG, "reserved0");
    roi.reserved0 = 0;
    roi.struct_size = 6;
    region_refused(vision, frame, &roi, OTF_E_STRUCT_SIZE, "struct_size");
    OTF_ASSERT_FAILS(otf_vision_detect_roi(NULL, vision, frame, SIDE, SIDE, SIDE * 2, 16, NULL), OTF_E_NULL, "out_count");
    OTF_ASSERT_FAILS(otf_vision_roi_init(NULL, sizeof roi), OTF_E_NULL, "roi");
    otf_vision_free(vision);
}
END_TEST

/* A trapped bead followed in a 64 x 64 region of interest from frame to frame is as
 * accurate as a fresh detection of every frame, in every image model; it is found again
 * after a jump, after a frame without it, and in a region of another size. */
START_TEST(a_bead_followed_in_its_region) {
    enum { ROI = 64, FRAMES = 120 };
    static const int models[] = {OTF_MODEL_BRIGHT_DISC, OTF_MODEL_DARK_DISC, OTF_MODEL_DARK_RING,
                                 OTF_MODEL_BRIGHT_RING, OTF_MODEL_DOME};
    const int model = models[_i];
    const int ring = model == OTF_MODEL_DARK_RING || model == OTF_MODEL_BRIGHT_RING;
    static uint16_t frame[ROI * ROI];
    otf_sphere s = otf_scene_sphere(32.2, 31.7, 8.75, OTF_SPHERE_MOBILE), got;
    otf_vision *fresh = NULL, *followed = NULL;
    otf_vision_roi roi;
    otf_render_options o = render_options(20, 1);
    otf_test_rng rng = {11};
    double se_fresh = 0, se_followed = 0, crb;
    size_t count;
    int i;
    o.model = model;
    if (model != OTF_MODEL_BRIGHT_DISC && model != OTF_MODEL_DOME) o.background_e = 4000;
    OTF_ASSERT_OK(otf_vision_new(&fresh, NULL));
    OTF_ASSERT_OK(otf_vision_new(&followed, NULL));
    OTF_ASSERT_OK(otf_vision_roi_init(&roi, sizeof roi));
    roi.single_sphere = 1;
    for (i = 0; i < FRAMES; ++i) {
        s.x_px = 32.2 + 0.8 * (s.x_px - 32.2) + 0.3 * otf_test_normal(&rng);
        s.y_px = 31.7 + 0.8 * (s.y_px - 31.7) + 0.3 * otf_test_normal(&rng);
        if (i == 60) s.x_px += 12; /* a jump: the bead is found afresh */
        o.seed = (uint64_t)i + 1;
        OTF_ASSERT_OK(otf_vision_render(frame, sizeof frame, ROI, ROI, 2 * ROI, &o, &s, 1, sizeof s));
        OTF_ASSERT_OK(otf_vision_detect(&count, fresh, frame, ROI, ROI, 2 * ROI, OTF_PIXEL_GRAY16));
        ck_assert_uint_eq(count, 1);
        OTF_ASSERT_OK(otf_vision_spheres(&got, 1, fresh, sizeof got));
        se_fresh += pow(got.x_px - s.x_px, 2) + pow(got.y_px - s.y_px, 2);
        OTF_ASSERT_OK(otf_vision_detect_roi(&count, followed, frame, ROI, ROI, 2 * ROI, OTF_PIXEL_GRAY16, &roi));
        ck_assert_uint_eq(count, 1);
        OTF_ASSERT_OK(otf_vision_spheres(&got, 1, followed, sizeof got));
        ck_assert_double_eq_tol(got.x_px, s.x_px, 0.15);
        ck_assert_double_eq_tol(got.y_px, s.y_px, 0.15);
        ck_assert_int_eq(got.model, model);
        ck_assert_double_eq_tol(got.radius_px, 8.75, ring ? 0.3 : 0.2);
        se_followed += pow(got.x_px - s.x_px, 2) + pow(got.y_px - s.y_px, 2);
        if (i == 60) s.x_px -= 12;
    }
    crb = otf_model_crb_px(&o, 8.75);
    ck_assert_double_le(sqrt(se_followed / (2.0 * FRAMES)), (ring ? 1.6 : 1.5) * crb);
    ck_assert_double_le(sqrt(se_followed / (2.0 * FRAMES)), 1.1 * sqrt(se_fresh / (2.0 * FRAMES)));
    /* a frame without the bead gives none, and the next one finds it */
    o.seed = 999;
    OTF_ASSERT_OK(otf_vision_render(frame, sizeof frame, ROI, ROI, 2 * ROI, &o, &s, 0, sizeof s));
    OTF_ASSERT_OK(otf_vision_detect_roi(&count, followed, frame, ROI, ROI, 2 * ROI, OTF_PIXEL_GRAY16, &roi));
    ck_assert_uint_eq(count, 0);
    OTF_ASSERT_OK(otf_vision_render(frame, sizeof frame, ROI, ROI, 2 * ROI, &o, &s, 1, sizeof s));
    OTF_ASSERT_OK(otf_vision_detect_roi(&count, followed, frame, ROI, ROI, 2 * ROI, OTF_PIXEL_GRAY16, &roi));
    ck_assert_uint_eq(count, 1);
    /* a smaller region of the same frame is a new region */
    roi.x = 8;
    roi.y = 8;
    roi.width = 48;
    roi.height = 48;
    OTF_ASSERT_OK(otf_vision_detect_roi(&count, followed, frame, ROI, ROI, 2 * ROI, OTF_PIXEL_GRAY16, &roi));
    ck_assert_uint_eq(count, 1);
    OTF_ASSERT_OK(otf_vision_spheres(&got, 1, followed, sizeof got));
    ck_assert_double_eq_tol(got.x_px, s.x_px, 0.15);
    otf_vision_free(fresh);
    otf_vision_free(followed);
}
END_TEST

/* Without a fit, a bead is followed in its region as well: found in each of 60 frames
 * within 0.15 px, flagged unfitted, and found afresh after a jump. */
START_TEST(a_bead_followed_without_a_fit) {
    enum { ROI = 64, FRAMES = 60 };
    static uint16_t frame[ROI * ROI];
    otf_sphere s = otf_scene_sphere(32.2, 31.7, 8.75, OTF_SPHERE_MOBILE), got;
    otf_vision *followed = NULL;
    otf_vision_options vo;
    otf_vision_roi roi;
    otf_render_options o = render_options(20, 1);
    otf_test_rng rng = {12};
    size_t count;
    int i;
    OTF_ASSERT_OK(otf_vision_options_init(&vo, sizeof vo));
    vo.refine = OTF_REFINE_RADIAL;
    OTF_ASSERT_OK(otf_vision_new(&followed, &vo));
    OTF_ASSERT_OK(otf_vision_roi_init(&roi, sizeof roi));
    roi.single_sphere = 1;
    for (i = 0; i < FRAMES; ++i) {
        s.x_px = 32.2 + 0.8 * (s.x_px - 32.2) + 0.3 * otf_test_normal(&rng);
        s.y_px = 31.7 + 0.8 * (s.y_px - 31.7) + 0.3 * otf_test_normal(&rng);
        if (i == 30) s.x_px += 12;
        o.seed = (uint64_t)i + 1;
        OTF_ASSERT_OK(otf_vision_render(frame, sizeof frame, ROI, ROI, 2 * ROI, &o, &s, 1, sizeof s));
        OTF_ASSERT_OK(otf_vision_detect_roi(&count, followed, frame, ROI, ROI, 2 * ROI, OTF_PIXEL_GRAY16, &roi));
        ck_assert_uint_eq(count, 1);
        OTF_ASSERT_OK(otf_vision_spheres(&got, 1, followed, sizeof got));
        ck_assert_double_eq_tol(got.x_px, s.x_px, 0.15);
        ck_assert_double_eq_tol(got.y_px, s.y_px, 0.15);
        ck_assert(got.flags & OTF_SPHERE_NO_FIT);
        if (i == 30) s.x_px -= 12;
    }
    otf_vision_free(followed);
}
END_TEST

int main(void) {
    Suite *suite = suite_create("vision");
    TCase *render_case = tcase_create("renderer");
    TCase *accuracy = tcase_create("accuracy");
    TCase *classes = tcase_create("classification");
    TCase *bad = tcase_create("bad input");
    tcase_set_timeout(accuracy, 120);
    tcase_set_timeout(classes, 120);
    tcase_set_timeout(render_case, 60);
    tcase_set_timeout(bad, 60);
    tcase_add_test(render_case, noiseless_render_conserves_the_disc);
    tcase_add_test(render_case, noise_is_seeded_and_has_the_asked_level);
    tcase_add_test(accuracy, noiseless_fit_is_exact);
    tcase_add_test(accuracy, accuracy_at_snr_20_isolated_and_touching);
    tcase_add_test(accuracy, touching_pairs_are_split_without_bias);
    tcase_add_test(accuracy, eight_bit_and_padded_frames);
    tcase_add_test(accuracy, empty_frames_give_no_spheres);
    tcase_add_test(accuracy, hot_and_dead_pixels_change_nothing);
    tcase_add_loop_test(accuracy, every_image_model_known_truth, 0, 5);
    tcase_add_test(accuracy, quantised_eight_bit_clusters);
    tcase_add_test(accuracy, crowded_field_of_600_beads);
    tcase_add_loop_test(accuracy, uncertainties_are_honest, OTF_REFINE_PROFILE, OTF_REFINE_RADIAL + 1);
    tcase_add_loop_test(accuracy, without_a_fit_known_truth, 0, 3);
    tcase_add_test(accuracy, small_beads_with_the_defaults);
    tcase_add_test(accuracy, regions_of_a_frame);
    tcase_add_loop_test(accuracy, a_bead_followed_in_its_region, 0, 5);
    tcase_add_test(accuracy, a_bead_followed_without_a_fit);
    tcase_add_test(classes, kinds_only_for_separated_classes);
    tcase_add_test(render_case, every_model_renders_its_integral);
    tcase_add_test(classes, classification_from_intensity);
    tcase_add_test(classes, classification_from_a_fluorescence_frame);
    tcase_add_test(bad, older_records_get_their_prefix);
    tcase_add_test(bad, bad_frames_are_refused);
    tcase_add_test(bad, bad_options_make_no_handle);
    tcase_add_test(bad, bad_render_input_writes_nothing);
    suite_add_tcase(suite, render_case);
    suite_add_tcase(suite, accuracy);
    suite_add_tcase(suite, classes);
    suite_add_tcase(suite, bad);
    return otf_test_run(suite);
}
