// The segmentation's screen (vision/detect.cpp): on a frame it leaves out every tile whose
// bound keeps it within the threshold, which must change no detection. Frames of faint
// small beads (radius 2 px, down to the threshold's SNR) beside brighter large ones, with
// known truth, are detected with the screen and with every tile segmented
// (Detector::set_screen(false)); the spheres must be the same to the last bit.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "otforce/otforce.h"
#include "vision/detect.hpp"
// Check's macros clash with the C++ headers above, so it (and the test helpers) come last.
#include <check.h>

#include "otf_test.h"

namespace {

constexpr int side = 512;

struct Frame {
    std::vector<std::uint16_t> pixels = std::vector<std::uint16_t>(side * side);
    std::vector<otf_sphere> truth;
};

// Beads of radius 2 px (mobile) on a grid, shifted by up to a pixel, and radius-8 anchors
// (twice as bright) between them; `model` a bright or dark disc.
Frame faint_beads(double snr, std::uint64_t seed, int model) {
    Frame f;
    otf_test_rng rng{seed};
    for (int j = 0; j < 6; ++j)
        for (int i = 0; i < 6; ++i) {
            otf_sphere s{};
            s.struct_size = sizeof s;
            const bool anchor = (i + j) % 5 == 0;
            s.x_px = 40 + 85 * i + otf_test_uniform(&rng, -1, 1);
            s.y_px = 40 + 85 * j + otf_test_uniform(&rng, -1, 1);
            s.radius_px = anchor ? 8.0 : 2.0;
            s.kind = anchor ? OTF_SPHERE_ANCHOR : OTF_SPHERE_MOBILE;
            f.truth.push_back(s);
        }
    otf_render_options o;
    OTF_ASSERT_OK(otf_render_options_init(&o, sizeof o));
    o.snr = snr;
    o.seed = seed;
    o.model = model;
    if (model == OTF_MODEL_DARK_DISC) o.background_e = 4000;
    OTF_ASSERT_OK(otf_vision_render(f.pixels.data(), f.pixels.size() * 2, side, side, side * 2, &o, f.truth.data(),
                                    f.truth.size(), sizeof(otf_sphere)));
    return f;
}

std::vector<otf_sphere> detect(const Frame& f, const otf_vision_options& options, bool screen) {
    otf::vision::Detector detector(options);
    detector.set_screen(screen);
    detector.detect({f.pixels.data(), side, side, side * 2, OTF_PIXEL_GRAY16});
    return detector.spheres();
}

// The faint beads found within a pixel of the truth, and the detections that are none.
struct Score {
    int faint_found = 0, spurious = 0;
};
Score score(const std::vector<otf_sphere>& found, const std::vector<otf_sphere>& truth) {
    Score s;
    for (const otf_sphere& d : found) {
        bool near = false;
        for (const otf_sphere& t : truth) {
            if (std::hypot(d.x_px - t.x_px, d.y_px - t.y_px) >= 1.0) continue;
            near = true;
            s.faint_found += t.radius_px < 3.0;
        }
        s.spurious += !near;
    }
    return s;
}

// With the defaults (from 2 px: segmentation at full resolution).
void same_with_and_without_screen(int model) {
    const otf_vision_options options = otf::vision::Detector::defaults();
    int faint_found = 0, faint = 0;
    for (double snr : {3.0, 4.0, 6.0, 10.0})
        for (std::uint64_t seed = 1; seed <= 2; ++seed) {
            const Frame f = faint_beads(snr, seed, model);
            const std::vector<otf_sphere> screened = detect(f, options, true), whole = detect(f, options, false);
            ck_assert_uint_eq(screened.size(), whole.size());
            for (std::size_t i = 0; i < screened.size(); ++i)
                OTF_REQUIRE(std::memcmp(&screened[i], &whole[i], sizeof(otf_sphere)) == 0,
                            "SNR %g, seed %d: sphere %zu differs: (%.4f, %.4f) r %.3f screened, "
                            "(%.4f, %.4f) r %.3f whole",
                            snr, static_cast<int>(seed), i, screened[i].x_px, screened[i].y_px,
                            screened[i].radius_px, whole[i].x_px, whole[i].y_px, whole[i].radius_px);
            const Score s = score(screened, f.truth);
            ck_assert_int_eq(s.spurious, 0);
            faint_found += s.faint_found;
            faint += 29;  // 36 beads, 7 of them anchors
        }
    // The frames reach down to beads the threshold only just keeps: some found, not all.
    ck_assert_int_gt(faint_found, faint / 2);
    ck_assert_int_lt(faint_found, faint);
}

}  // namespace

START_TEST(screen_keeps_faint_small_bright_beads) { same_with_and_without_screen(OTF_MODEL_BRIGHT_DISC); }
END_TEST

START_TEST(screen_keeps_faint_small_dark_beads) { same_with_and_without_screen(OTF_MODEL_DARK_DISC); }
END_TEST

int main() {
    Suite* suite = suite_create("vision_screen");
    TCase* tc = tcase_create("screen");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, screen_keeps_faint_small_bright_beads);
    tcase_add_test(tc, screen_keeps_faint_small_dark_beads);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
