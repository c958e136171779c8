// The disc fit's internals (vision/model.hpp, vision/fit.cpp): the normal table it reads for
// every pixel of every pass, against the CDF and density computed directly; and the rule
// that a fit consults its caller's `plausible` only once 12 passes have not converged, and
// stops at the first disc that fails it.
#include <cmath>
#include <cstdint>
#include <vector>

#include "otforce/otforce.h"
#include "vision/fit.hpp"
#include "vision/model.hpp"
// Check's macros clash with the C++ headers above, so it (and the test helpers) come last.
#include <check.h>

#include "synthetic.h"

namespace {

namespace table = otf::vision::normal_table;

double phi(double u) { return 0.5 * std::erfc(-u / std::sqrt(2.0)); }
double density(double u) { return std::exp(-0.5 * u * u) / std::sqrt(2.0 * M_PI); }

// A frame of a background with Gaussian noise or, if `radius` > 0, one blurred bright disc
// rendered by the library's camera.
std::vector<std::uint16_t> frame(int side, double radius, double snr, std::uint64_t seed) {
    std::vector<std::uint16_t> pixels(static_cast<std::size_t>(side) * side);
    if (radius > 0) {
        otf_sphere s{};
        s.struct_size = sizeof s;
        s.x_px = side / 2.0 + 0.3;
        s.y_px = side / 2.0 - 0.2;
        s.radius_px = radius;
        otf_render_options o;
        OTF_ASSERT_OK(otf_render_options_init(&o, sizeof o));
        o.snr = snr;
        o.seed = seed;
        OTF_ASSERT_OK(otf_vision_render(pixels.data(), pixels.size() * 2, side, side, side * 2, &o, &s, 1,
                                        sizeof(otf_sphere)));
        return pixels;
    }
    otf_test_rng rng{seed};
    for (std::uint16_t& p : pixels) p = static_cast<std::uint16_t>(std::lround(1000.0 + 20.0 * otf_test_normal(&rng)));
    return pixels;
}

}  // namespace

// The table's interpolants against erfc and exp on a grid 100 times finer than its knots,
// past both ends: within the error the header states, exactly 0 and 1 beyond +-9, and
// continuous at every knot (each interval's cubic ends where the next begins).
START_TEST(normal_table_matches_the_direct_values) {
    double worst_cdf = 0, worst_pdf = 0;
    for (int k = 0; k <= 60800; ++k) {
        const double u = -9.5 + 19.0 * k / 60800.0;
        const otf::vision::NormalAt a = otf::vision::normal_at(u);
        if (std::fabs(u) >= table::limit) {
            ck_assert_double_eq(a.cdf, u < 0 ? 0.0 : 1.0);
            ck_assert_double_eq(a.pdf, 0.0);
            continue;
        }
        worst_cdf = std::fmax(worst_cdf, std::fabs(a.cdf - phi(u)));
        worst_pdf = std::fmax(worst_pdf, std::fabs(a.pdf - density(u)));
    }
    ck_assert_msg(worst_cdf <= 1.5e-9, "CDF error %g", worst_cdf);
    ck_assert_msg(worst_pdf <= 3.5e-9, "density error %g", worst_pdf);
    for (int i = 1; i + 1 < table::size; ++i) {
        const double knot = -table::limit + i * table::step;
        const otf::vision::NormalAt below = otf::vision::normal_at(std::nextafter(knot, -10.0));
        const otf::vision::NormalAt at = otf::vision::normal_at(knot);
        ck_assert_msg(std::fabs(below.cdf - at.cdf) < 1e-13 && std::fabs(below.pdf - at.pdf) < 1e-13,
                      "discontinuous at knot %d", i);
    }
}
END_TEST

// A bead's fit converges before its 12th pass, so a `plausible` that refuses everything is
// never consulted and changes nothing; on a frame of noise, wherever a fit runs past 12
// passes it is consulted once and the fit stops there, not converged. Over many seeds, so
// that both branches are exercised.
START_TEST(plausible_is_consulted_only_after_12_passes) {
    const int side = 48;
    int calls = 0;
    const std::function<bool(const otf::vision::Disc&)> refuse = [&](const otf::vision::Disc&) {
        ++calls;
        return false;
    };
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        const std::vector<std::uint16_t> bead = frame(side, 7.0, 20.0, seed);
        const otf::vision::FrameView view{bead.data(), side, side, side * 2, OTF_PIXEL_GRAY16};
        const otf::vision::Disc start{side / 2.0 + 1.0, side / 2.0 - 1.0, 6.0, 200.0, 1.2};
        calls = 0;
        const otf::vision::GroupFit with = otf::vision::fit_discs(view, {start}, {12.0}, 100.0, {}, {}, refuse);
        const otf::vision::GroupFit without = otf::vision::fit_discs(view, {start}, {12.0}, 100.0);
        ck_assert_int_eq(calls, 0);
        ck_assert(with.converged && without.converged);
        ck_assert_double_eq(with.discs[0].disc.x, without.discs[0].disc.x);
        ck_assert_double_eq(with.discs[0].disc.radius, without.discs[0].disc.radius);
        ck_assert_double_lt(std::fabs(with.discs[0].disc.x - (side / 2.0 + 0.3)), 0.1);
    }
    int consulted = 0;
    for (std::uint64_t seed = 1; seed <= 200; ++seed) {
        const std::vector<std::uint16_t> noise = frame(side, 0.0, 0.0, seed);
        const otf::vision::FrameView view{noise.data(), side, side, side * 2, OTF_PIXEL_GRAY16};
        const otf::vision::Disc start{side / 2.0, side / 2.0, 3.0, 60.0, 1.2};
        calls = 0;
        const otf::vision::GroupFit fit = otf::vision::fit_discs(view, {start}, {8.0}, 1000.0, {}, {}, refuse);
        ck_assert_int_le(calls, 1);
        if (calls == 1) {
            ck_assert(!fit.converged);
            ++consulted;
        }
    }
    ck_assert_msg(consulted > 0, "no fit on noise ran past 12 passes: the test exercised nothing");
}
END_TEST

int main(void) {
    Suite* suite = suite_create("vision_fit");
    TCase* tc = tcase_create("fit");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, normal_table_matches_the_direct_values);
    tcase_add_test(tc, plausible_is_consulted_only_after_12_passes);
    suite_add_tcase(suite, tc);
    return otf_test_run(suite);
}
