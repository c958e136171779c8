/* Vision benchmark (issue 5's targets): frames of 1024 x 1024 with 40 spheres of radius
 * 8-10 px, 8 of them in touching pairs, rendered by the library's synthetic camera at a
 * given SNR; detection timed on one thread, and scored against the truth. Prints one JSON
 * object. With --write DIR it also writes each frame as a 16-bit PGM and its truth as CSV,
 * for tests/bench/compare_peers.py to run the reference localisers on the same frames.
 * usage: bench_vision [--snr S] [--frames N] [--repeat N] [--seed N] [--size PX] [--write DIR]
 *                     [--hot-pixels F]
 *   --repeat N times each frame's detection N times (the first result is scored).
 *   --hot-pixels F saturates a fraction F of the pixels (a camera's hot pixels and cosmic
 *   rays), to compare the time and the scores with the clean frames of the same seed. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "otf_scene.h"

#define MAX_SPHERES 64

/* CPU time of this thread: the cost on one core, whatever else the machine runs. */
static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void write_frame(const char *dir, int index, const uint16_t *pixels, int32_t size,
                        const otf_sphere *truth, size_t n) {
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
                (int)truth[i].kind, i < 8 ? 1 : 0);
    fclose(f);
}

int main(int argc, char **argv) {
    double snr = 20.0, total_s = 0.0, hot_fraction = 0.0;
    int frames = 5, seed = 1, repeat = 1, i, f, rep;
    int32_t size = 1024;
    const char *dir = NULL;
    double se_iso = 0, se_touch = 0, se_r = 0, sigma_sum = 0;
    size_t n_iso = 0, n_touch = 0, n_truth = 0, n_found = 0, n_matched = 0, n_class_ok = 0;
    otf_render_options ro;
    otf_vision *vision = NULL;
    uint16_t *pixels;
    for (i = 1; i + 1 < argc; i += 2) {
        if (strcmp(argv[i], "--snr") == 0) snr = atof(argv[i + 1]);
        else if (strcmp(argv[i], "--frames") == 0) frames = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--seed") == 0) seed = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--size") == 0) size = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--write") == 0) dir = argv[i + 1];
        else if (strcmp(argv[i], "--repeat") == 0) repeat = atoi(argv[i + 1]);
        else if (strcmp(argv[i], "--hot-pixels") == 0) hot_fraction = atof(argv[i + 1]);
        else { fprintf(stderr, "bench_vision: unknown option %s\n", argv[i]); return 2; }
    }
    pixels = malloc((size_t)size * (size_t)size * sizeof *pixels);
    if (pixels == NULL || otf_vision_new(&vision, NULL) != OTF_OK) return 1;
    otf_render_options_init(&ro, sizeof ro);
    ro.snr = snr;
    for (f = 0; f < frames; ++f) {
        otf_test_rng rng = {(uint64_t)seed * 1000 + (uint64_t)f};
        otf_sphere truth[MAX_SPHERES], found[MAX_SPHERES * 2];
        int match[MAX_SPHERES];
        size_t n = otf_scene_make(truth, &rng, size, size, 32, 4), count = 0, k;
        double t0;
        ro.seed = (uint64_t)seed * 1000 + (uint64_t)f;
        if (otf_vision_render(pixels, (size_t)size * (size_t)size * 2, size, size,
                              (size_t)size * 2, &ro, truth, n, sizeof(otf_sphere)) != OTF_OK) {
            fprintf(stderr, "bench_vision: %s\n", otf_last_error());
            return 1;
        }
        for (k = 0; k < (size_t)size * (size_t)size; ++k)
            if (otf_test_uniform(&rng, 0.0, 1.0) < hot_fraction) pixels[k] = 65535;
        if (dir != NULL) write_frame(dir, f, pixels, size, truth, n);
        t0 = now_s();
        for (rep = 1; rep < repeat; ++rep)
            otf_vision_detect(&count, vision, pixels, size, size, (size_t)size * 2,
                              OTF_PIXEL_GRAY16);
        if (otf_vision_detect(&count, vision, pixels, size, size, (size_t)size * 2,
                              OTF_PIXEL_GRAY16) != OTF_OK ||
            count > MAX_SPHERES * 2 ||
            otf_vision_spheres(found, MAX_SPHERES * 2, vision, sizeof(otf_sphere)) != OTF_OK) {
            fprintf(stderr, "bench_vision: %s\n", otf_last_error());
            return 1;
        }
        total_s += now_s() - t0;
        otf_scene_match(match, truth, n, found, count);
        n_truth += n;
        n_found += count;
        for (k = 0; k < n; ++k) {
            const otf_sphere *d;
            double e2;
            if (match[k] < 0) {
                if (getenv("OTF_BENCH_VERBOSE"))
                    fprintf(stderr, "missed %zu: %.2f %.2f r %.2f\n", k, truth[k].x_px,
                            truth[k].y_px, truth[k].radius_px);
                continue;
            }
            d = &found[match[k]];
            e2 = pow(d->x_px - truth[k].x_px, 2) + pow(d->y_px - truth[k].y_px, 2);
            ++n_matched;
            if (k < 8) { se_touch += e2; ++n_touch; } else { se_iso += e2; ++n_iso; }
            se_r += pow(d->radius_px - truth[k].radius_px, 2);
            sigma_sum += d->sigma_px;
            n_class_ok += d->kind == truth[k].kind;
        }
    }
    /* RMS centre error is per coordinate (x and y pooled), as trackpy reports it. */
    printf("{\"snr\": %g, \"hot_pixels\": %g, \"frames\": %d, \"size_px\": %d, \"spheres\": %zu, "
           "\"recall\": %.4f, \"precision\": %.4f, "
           "\"centre_rms_isolated_px\": %.4f, \"centre_rms_touching_px\": %.4f, "
           "\"radius_rms_px\": %.4f, \"mean_sigma_px\": %.4f, \"classification\": %.4f, "
           "\"ms_per_frame\": %.2f}\n",
           snr, hot_fraction, frames, (int)size, n_truth, (double)n_matched / (double)n_truth,
           n_found ? (double)n_matched / (double)n_found : 0.0,
           sqrt(se_iso / (2.0 * (double)(n_iso ? n_iso : 1))),
           sqrt(se_touch / (2.0 * (double)(n_touch ? n_touch : 1))),
           sqrt(se_r / (double)(n_matched ? n_matched : 1)),
           sigma_sum / (double)(n_matched ? n_matched : 1),
           (double)n_class_ok / (double)(n_matched ? n_matched : 1),
           1000.0 * total_s / (frames * repeat));
    otf_vision_free(vision);
    free(pixels);
    return 0;
}
