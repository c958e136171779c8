/* Vision benchmark (issues 5 and 17): frames of 1024 x 1024 with 40 spheres of radius
 * 8-10 px, 8 of them in touching pairs (or, with --crowd N, N spheres in touching clusters),
 * rendered by the library's synthetic camera in a given image model at a given SNR;
 * detection timed on one thread, and scored against the truth and the Cramer-Rao bound.
 * Prints one JSON object: ms_per_frame is the calling thread's CPU time per detection,
 * ms_per_frame_all_threads the whole process's (OpenCV's worker threads included). With --write DIR it also writes each frame as a 16-bit PGM and
 * its truth as CSV, for tests/bench/compare_peers.py to run the reference localisers on
 * the same frames.
 * usage: bench_vision [--snr S] [--frames N] [--repeat N] [--seed N] [--size PX] [--write DIR]
 *                     [--hot-pixels F] [--model M] [--bits 8|16] [--crowd N --cluster K]
 *                     [--radius R] [--refine profile|radial]
 *   --repeat N times each frame's detection N times (the first result is scored).
 *   --hot-pixels F saturates a fraction F of the pixels (a camera's hot pixels and cosmic
 *   rays), to compare the time and the scores with the clean frames of the same seed.
 *   --model: bright-disc (default), dark-disc, dark-ring, bright-ring or dome.
 *   --radius R: spheres of radius R +- 10 % instead of 8-10 px (crowds).
 *   --refine radial: no profile fit (OTF_REFINE_RADIAL).
 * bench_vision --render times the synthetic camera on the simulated rig's frame (384 x 384,
 * the default specimen); bench_vision --roi times one trapped bead in a 64 x 64 region of
 * interest, detected afresh and followed (otf_vision_detect_roi). */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "otf_models.h"
#include "synthetic.h"

#define MAX_SPHERES 2048

/* CPU time of this thread: the cost on one core, whatever else the machine runs. */
static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU time of every thread of the process: OpenCV runs some passes (the connected
 * components) on its worker threads too, which the thread's time leaves out. */
static double process_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void write_frame(const char *dir, int index, const uint16_t *pixels, int32_t size,
                        const otf_sphere *truth, size_t n, int all_touching) {
    char path[1024];
    FILE *f;
    size_t i;
    snprintf(path, sizeof path, "%s/frame%03d.pgm", dir, index);
    f = fopen(path, "wb");
    if (f == NULL) { perror(path); exit(1); }
    fprintf(f, "P5\n%d %d\n65535\n", (int)size, (int)size);
    for (i = 0; i < (size_t)size * (size_t)size; ++i) { /* PGM is big-endian */
        unsigned char b[2] = {(unsigned char)(pixels[i] >> 8), (unsigned char)(pixels[i] & 255)};
        fwrite(b, 1, 2, f);
    }
    fclose(f);
    snprintf(path, sizeof path, "%s/frame%03d.csv", dir, index);
    f = fopen(path, "w");
    if (f == NULL) { perror(path); exit(1); }
    fprintf(f, "x_px,y_px,r_px,kind,touching\n");
    for (i = 0; i < n; ++i)
        fprintf(f, "%.6f,%.6f,%.6f,%d,%d\n", truth[i].x_px, truth[i].y_px, truth[i].radius_px,
                (int)truth[i].kind, all_touching || i < 8 ? 1 : 0);
    fclose(f);
}

static int model_of(const char *name) {
    static const char *names[] = {"bright-disc", "dark-disc", "dark-ring", "bright-ring", "dome"};
    int m;
    for (m = 0; m < 5; ++m)
        if (strcmp(name, names[m]) == 0) return m;
    fprintf(stderr, "bench_vision: unknown model %s\n", name);
    exit(2);
}

/* The simulated rig's frame (tools/otf-teleop: 384 x 384 px, 0.2 um/px) with the default
 * specimen's spheres (3.5 um: 8.75 px in radius; one anchor), rendered repeatedly. */
static int bench_render(int frames) {
    static uint16_t frame[384 * 384];
    otf_sphere s[8];
    otf_render_options o;
    double t0, first, total;
    int i;
    for (i = 0; i < 8; ++i)
        s[i] = otf_scene_sphere(40 + 40 * i, 100 + 60 * (i % 4), 8.75, i == 0 ? OTF_SPHERE_ANCHOR : OTF_SPHERE_MOBILE);
    otf_render_options_init(&o, sizeof o);
    t0 = now_s();
    if (otf_vision_render(frame, sizeof frame, 384, 384, 768, &o, s, 8, sizeof s[0]) != OTF_OK) return 1;
    first = now_s() - t0;
    t0 = now_s();
    for (i = 0; i < frames; ++i) {
        o.seed = (uint64_t)i + 2;
        otf_vision_render(frame, sizeof frame, 384, 384, 768, &o, s, 8, sizeof s[0]);
    }
    total = now_s() - t0;
    printf("{\"render\": {\"size_px\": 384, \"spheres\": 8, \"frames\": %d, \"ms_first_frame\": %.3f, "
           "\"ms_per_frame\": %.3f, \"target_ms\": 5}}\n", frames, 1e3 * first, 1e3 * total / frames);
    return 0;
}

/* One trapped bead in a 64 x 64 region of interest (the camera ROI of the measured-force
 * loop, issue 19), moving as a trapped bead does (an AR(1) walk about the beam, 0.3 px
 * per frame), detected two ways in the same run: otf_vision_detect on each frame (the
 * baseline) and otf_vision_detect_roi with single_sphere (followed from frame to frame).
 * Each is scored against the rendered truth. With the default radius range (2-40 px) or
 * the rig's bead's (5-15 px). */
static int bench_roi(int frames, int rig_range) {
    enum { SIZE = 64, MODES = 2 };
    static uint16_t frame[SIZE * SIZE];
    otf_sphere s = otf_scene_sphere(32.2, 31.7, 8.75, OTF_SPHERE_MOBILE), got;
    otf_render_options o;
    otf_vision_options vo;
    otf_vision_roi roi;
    otf_vision *vision[MODES] = {NULL, NULL};
    otf_test_rng rng = {7};
    double total[MODES] = {0, 0}, se[MODES] = {0, 0};
    size_t found[MODES] = {0, 0}, count = 0;
    int i, m;
    otf_render_options_init(&o, sizeof o);
    otf_vision_options_init(&vo, sizeof vo);
    otf_vision_roi_init(&roi, sizeof roi);
    roi.single_sphere = 1;
    if (rig_range) {
        vo.min_radius_px = 5;
        vo.max_radius_px = 15;
    }
    for (m = 0; m < MODES; ++m)
        if (otf_vision_new(&vision[m], &vo) != OTF_OK) return 1;
    for (i = 0; i < frames; ++i) {
        s.x_px = 32.2 + 0.8 * (s.x_px - 32.2) + 0.3 * otf_test_normal(&rng);
        s.y_px = 31.7 + 0.8 * (s.y_px - 31.7) + 0.3 * otf_test_normal(&rng);
        o.seed = (uint64_t)i + 1;
        otf_vision_render(frame, sizeof frame, SIZE, SIZE, 2 * SIZE, &o, &s, 1, sizeof s);
        for (m = 0; m < MODES; ++m) {
            double t0 = now_s();
            int status = m == 0 ? otf_vision_detect(&count, vision[m], frame, SIZE, SIZE, 2 * SIZE, OTF_PIXEL_GRAY16)
                                : otf_vision_detect_roi(&count, vision[m], frame, SIZE, SIZE, 2 * SIZE,
                                                        OTF_PIXEL_GRAY16, &roi);
            total[m] += now_s() - t0;
            if (status != OTF_OK) {
                fprintf(stderr, "bench_vision: %s\n", otf_last_error());
                return 1;
            }
            if (count != 1 || otf_vision_spheres(&got, 1, vision[m], sizeof got) != OTF_OK) continue;
            ++found[m];
            se[m] += pow(got.x_px - s.x_px, 2) + pow(got.y_px - s.y_px, 2);
        }
    }
    {
        otf_render_options one = o;
        printf("{\"roi\": {\"size_px\": %d, \"radius_range_px\": \"%s\", \"frames\": %d, \"target_us\": 200, "
               "\"crb_px\": %.4f, \"detect\": {\"us_per_frame\": %.1f, \"found_share\": %.4f, \"centre_rms_px\": %.4f}, "
               "\"detect_roi_single_sphere\": {\"us_per_frame\": %.1f, \"found_share\": %.4f, \"centre_rms_px\": %.4f}, "
               "\"speedup\": %.2f}}\n",
               SIZE, rig_range ? "5-15" : "2-40", frames, otf_model_crb_px(&one, 8.75), 1e6 * total[0] / frames,
               (double)found[0] / frames, sqrt(se[0] / (2.0 * (double)(found[0] ? found[0] : 1))),
               1e6 * total[1] / frames, (double)found[1] / frames,
               sqrt(se[1] / (2.0 * (double)(found[1] ? found[1] : 1))), total[0] / total[1]);
    }
    for (m = 0; m < MODES; ++m) otf_vision_free(vision[m]);
    return 0;
}

int main(int argc, char **argv) {
    double snr = 20.0, total_s = 0.0, total_process_s = 0.0, hot_fraction = 0.0, radius = 0.0;
    int frames = 5, seed = 1, repeat = 1, i, f, rep, model = OTF_MODEL_BRIGHT_DISC, bits = 16;
    int32_t refine = OTF_REFINE_PROFILE;
    otf_vision_options vo;
    int32_t size = 1024;
    size_t crowd = 0, cluster = 1;
    const char *dir = NULL;
    double se_iso = 0, se_touch = 0, se_r = 0, sigma_sum = 0, crb = 0;
    size_t n_iso = 0, n_touch = 0, n_truth = 0, n_found = 0, n_matched = 0, n_class_ok = 0, n_sigma = 0;
    otf_render_options ro;
    otf_vision *vision = NULL;
    uint16_t *pixels;
    unsigned char *pixels8;
    otf_sphere *truth, *found;
    int *match;
    if (argc == 2 && strcmp(argv[1], "--render") == 0) return bench_render(200);
    if (argc == 2 && strcmp(argv[1], "--roi") == 0) return bench_roi(2000, 0) || bench_roi(2000, 1);
    for (i = 1; i + 1 < argc; i += 2) {
        if (strcmp(argv[i], "--snr") == 0) snr = atof(argv[i + 1]);
        else if (strcmp(argv[i], "--frames") == 0) frames = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--seed") == 0) seed = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--size") == 0) size = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--write") == 0) dir = argv[i + 1];
        else if (strcmp(argv[i], "--repeat") == 0) repeat = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--hot-pixels") == 0) hot_fraction = atof(argv[i + 1]);
        else if (strcmp(argv[i], "--model") == 0) model = model_of(argv[i + 1]);
        else if (strcmp(argv[i], "--bits") == 0) bits = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--crowd") == 0) crowd = (size_t)atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--cluster") == 0) cluster = (size_t)atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--radius") == 0) radius = atof(argv[i + 1]);
        else if (strcmp(argv[i], "--refine") == 0 && strcmp(argv[i + 1], "profile") == 0) refine = OTF_REFINE_PROFILE;
        else if (strcmp(argv[i], "--refine") == 0 && strcmp(argv[i + 1], "radial") == 0) refine = OTF_REFINE_RADIAL;
        else if (strcmp(argv[i], "--refine") == 0) { fprintf(stderr, "bench_vision: --refine takes profile or radial\n"); return 2; }
        else { fprintf(stderr, "bench_vision: unknown option %s\n", argv[i]); return 2; }
    }
    if (crowd > MAX_SPHERES || (bits != 8 && bits != 16)) { fprintf(stderr, "bench_vision: bad options\n"); return 2; }
    pixels = malloc((size_t)size * (size_t)size * sizeof *pixels);
    pixels8 = malloc((size_t)size * (size_t)size);
    truth = malloc(MAX_SPHERES * sizeof *truth);
    found = malloc(2 * MAX_SPHERES * sizeof *found);
    match = malloc(MAX_SPHERES * sizeof *match);
    otf_vision_options_init(&vo, sizeof vo);
    vo.refine = refine;
    if (pixels == NULL || pixels8 == NULL || truth == NULL || found == NULL || match == NULL ||
        otf_vision_new(&vision, &vo) != OTF_OK)
        return 1;
    otf_render_options_init(&ro, sizeof ro);
    ro.snr = snr;
    ro.model = model;
    if (model == OTF_MODEL_DARK_DISC || model == OTF_MODEL_DARK_RING || model == OTF_MODEL_BRIGHT_RING)
        ro.background_e = 4000; /* bright field: the light the spheres take away */
    if (bits == 8) ro.gain_adu_per_e = 200.0 / (ro.background_e + 3.0 * snr * sqrt(ro.background_e + 25.0));
    for (f = 0; f < frames; ++f) {
        otf_test_rng rng = {(uint64_t)seed * 1000 + (uint64_t)f};
        size_t n, count = 0, k;
        double t0, p0;
        if (crowd > 0)
            n = otf_crowd_make(truth, &rng, size, size, crowd, cluster, radius > 0 ? 0.9 * radius : 8,
                               radius > 0 ? 1.1 * radius : 10, 6.0);
        else
            n = otf_scene_make(truth, &rng, size, size, 32, 4);
        if (crowd == 0 && model != OTF_MODEL_BRIGHT_DISC)
            for (k = 0; k < n; ++k) truth[k].kind = OTF_SPHERE_MOBILE; /* one species */
        ro.seed = (uint64_t)seed * 1000 + (uint64_t)f;
        if (otf_vision_render(pixels, (size_t)size * (size_t)size * 2, size, size,
                              (size_t)size * 2, &ro, truth, n, sizeof(otf_sphere)) != OTF_OK) {
            fprintf(stderr, "bench_vision: %s\n", otf_last_error());
            return 1;
        }
        for (k = 0; k < (size_t)size * (size_t)size; ++k) {
            if (otf_test_uniform(&rng, 0.0, 1.0) < hot_fraction) pixels[k] = 65535;
            pixels8[k] = (unsigned char)(pixels[k] > 255 ? 255 : pixels[k]);
        }
        if (dir != NULL) write_frame(dir, f, pixels, size, truth, n, crowd > 0 && cluster > 1);
        t0 = now_s();
        p0 = process_s();
        for (rep = 1; rep < repeat; ++rep)
            otf_vision_detect(&count, vision, bits == 8 ? (const void *)pixels8 : (const void *)pixels, size,
                              size, (size_t)size * (size_t)(bits / 8), bits == 8 ? OTF_PIXEL_GRAY8 : OTF_PIXEL_GRAY16);
        if (otf_vision_detect(&count, vision, bits == 8 ? (const void *)pixels8 : (const void *)pixels, size, size,
                              (size_t)size * (size_t)(bits / 8), bits == 8 ? OTF_PIXEL_GRAY8 : OTF_PIXEL_GRAY16) != OTF_OK ||
            count > 2 * MAX_SPHERES ||
            otf_vision_spheres(found, 2 * MAX_SPHERES, vision, sizeof(otf_sphere)) != OTF_OK) {
            fprintf(stderr, "bench_vision: %s\n", otf_last_error());
            return 1;
        }
        total_s += now_s() - t0;
        total_process_s += process_s() - p0;
        otf_scene_match(match, truth, n, found, count);
        n_truth += n;
        n_found += count;
        for (k = 0; k < n; ++k) {
            const otf_sphere *d;
            double e2;
            int touching = crowd > 0 ? cluster > 1 : k < 8;
            if (match[k] < 0) {
                if (getenv("OTF_BENCH_VERBOSE"))
                    fprintf(stderr, "missed %zu: %.2f %.2f r %.2f\n", k, truth[k].x_px,
                            truth[k].y_px, truth[k].radius_px);
                continue;
            }
            d = &found[match[k]];
            e2 = pow(d->x_px - truth[k].x_px, 2) + pow(d->y_px - truth[k].y_px, 2);
            ++n_matched;
            if (touching) { se_touch += e2; ++n_touch; } else { se_iso += e2; ++n_iso; }
            se_r += pow(d->radius_px - truth[k].radius_px, 2);
            if (isfinite(d->sigma_px)) { sigma_sum += d->sigma_px; ++n_sigma; }
            n_class_ok += d->kind == truth[k].kind || (model != OTF_MODEL_BRIGHT_DISC && d->kind == OTF_SPHERE_UNKNOWN);
        }
    }
    {
        otf_render_options one = ro;
        one.gain_adu_per_e = 0;
        crb = otf_model_crb_px(&one, radius > 0 ? radius : 9.0);
    }
    /* RMS centre error is per coordinate (x and y pooled), as trackpy reports it. */
    printf("{\"model\": %d, \"refine\": %d, \"bits\": %d, \"snr\": %g, \"hot_pixels\": %g, \"frames\": %d, \"size_px\": %d, "
           "\"spheres\": %zu, \"recall\": %.4f, \"precision\": %.4f, "
           "\"centre_rms_isolated_px\": %.4f, \"centre_rms_touching_px\": %.4f, \"crb_isolated_px\": %.4f, "
           "\"radius_rms_px\": %.4f, \"mean_sigma_px\": %.4f, \"classification\": %.4f, "
           "\"ms_per_frame\": %.2f, \"ms_per_frame_all_threads\": %.2f}\n",
           model, (int)refine, bits, snr, hot_fraction, frames, (int)size, n_truth, (double)n_matched / (double)n_truth,
           n_found ? (double)n_matched / (double)n_found : 0.0,
           sqrt(se_iso / (2.0 * (double)(n_iso ? n_iso : 1))),
           sqrt(se_touch / (2.0 * (double)(n_touch ? n_touch : 1))), crb,
           sqrt(se_r / (double)(n_matched ? n_matched : 1)),
           sigma_sum / (double)(n_sigma ? n_sigma : 1),
           (double)n_class_ok / (double)(n_matched ? n_matched : 1),
           1000.0 * total_s / (frames * repeat), 1000.0 * total_process_s / (frames * repeat));
    otf_vision_free(vision);
    free(pixels);
    free(pixels8);
    free(truth);
    free(found);
    free(match);
    return 0;
}
