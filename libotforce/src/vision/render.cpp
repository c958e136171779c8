#include "vision/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>

#include "core/error.hpp"
#include "vision/model.hpp"

namespace otf::vision {

otf_render_options render_defaults() {
    otf_render_options o{};
    o.struct_size = sizeof o;
    o.pixel_format = OTF_PIXEL_GRAY16;
    o.snr = 20.0;
    o.background_e = 100.0;
    o.read_noise_e = 5.0;
    o.gain_adu_per_e = 0.0;
    o.psf_sigma_px = 1.0;
    o.anchor_brightness = 2.0;
    o.seed = 1;
    o.noise = 1;
    return o;
}

const std::array<FieldSpan, 11>& render_fields() {
    static const std::array<FieldSpan, 11> table = {
        OTF_FIELD(otf_render_options, struct_size),
        OTF_FIELD(otf_render_options, pixel_format),
        OTF_FIELD(otf_render_options, snr),
        OTF_FIELD(otf_render_options, background_e),
        OTF_FIELD(otf_render_options, read_noise_e),
        OTF_FIELD(otf_render_options, gain_adu_per_e),
        OTF_FIELD(otf_render_options, psf_sigma_px),
        OTF_FIELD(otf_render_options, anchor_brightness),
        OTF_FIELD(otf_render_options, seed),
        OTF_FIELD(otf_render_options, noise),
        OTF_FIELD(otf_render_options, reserved0),
    };
    return table;
}

double plateau_for_snr(double snr, double background_e, double read_noise_e) {
    return snr * std::sqrt(background_e + read_noise_e * read_noise_e);
}

namespace {

void check_options(const otf_render_options& o) {
    bytes_per_pixel(o.pixel_format);
    require_positive("snr", o.snr);
    require_non_negative("background_e", o.background_e);
    require_non_negative("read_noise_e", o.read_noise_e);
    require_non_negative("gain_adu_per_e", o.gain_adu_per_e);
    // Below a tenth of a pixel the 4 x 4 sub-pixel sampling no longer resolves the PSF.
    if (require_positive("psf_sigma_px", o.psf_sigma_px) < 0.1)
        throw Error(OTF_E_DOMAIN, "psf_sigma_px is " + std::to_string(o.psf_sigma_px) +
                                      "; it must be at least 0.1");
    require_positive("anchor_brightness", o.anchor_brightness);
    if (o.noise != 0 && o.noise != 1)
        throw Error(OTF_E_INVALID_ARG,
                    "noise is " + std::to_string(o.noise) + "; it must be 0 or 1");
    if (o.reserved0 != 0) throw Error(OTF_E_INVALID_ARG, "reserved0 must be zero");
}

void check_sphere(const SceneSphere& s, std::size_t index) {
    const std::string at = " (sphere " + std::to_string(index) + ")";
    require_finite(("x_px" + at).c_str(), s.x_px);
    require_finite(("y_px" + at).c_str(), s.y_px);
    // A sphere beyond 1e6 px would cost a table of that size; none fits on a sensor.
    if (require_positive(("radius_px" + at).c_str(), s.radius_px) > 1e4 ||
        std::fabs(s.x_px) > 1e6 || std::fabs(s.y_px) > 1e6)
        throw Error(OTF_E_DOMAIN, "sphere " + std::to_string(index) +
                                      " is larger than 1e4 px or farther than 1e6 px out");
    if (s.kind != OTF_SPHERE_UNKNOWN && s.kind != OTF_SPHERE_ANCHOR && s.kind != OTF_SPHERE_MOBILE)
        throw Error(OTF_E_INVALID_ARG, "kind" + at + " is " + std::to_string(s.kind) +
                                           "; it must be an otf_sphere_kind");
}

// Adds one blurred disc of plateau `plateau_e` to the expected electrons. Each pixel is the
// mean of 4 x 4 sub-pixel samples of the exact profile, so it integrates over its area.
void add_sphere(std::vector<double>& expected, int width, int height, const SceneSphere& s,
                double sigma, double plateau_e) {
    const double reach = s.radius_px + 9.0 * sigma + 1.0;
    const int x0 = std::max(0, static_cast<int>(std::floor(s.x_px - reach)));
    const int x1 = std::min(width - 1, static_cast<int>(std::ceil(s.x_px + reach)));
    const int y0 = std::max(0, static_cast<int>(std::floor(s.y_px - reach)));
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil(s.y_px + reach)));
    if (x0 > x1 || y0 > y1) return;
    // The profile on a 0.02 px grid of rho, linearly interpolated (error < 2e-5).
    const double step = 0.02;
    const double rho_max = s.radius_px + 9.0 * sigma;
    std::vector<double> profile(static_cast<std::size_t>(rho_max / step) + 2);
    for (std::size_t i = 0; i < profile.size(); ++i)
        profile[i] = disc_coverage_exact(static_cast<double>(i) * step, s.radius_px, sigma);
    constexpr int sub = 4;
    for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
            double sum = 0.0;
            for (int j = 0; j < sub; ++j) {
                const double dy = y + (j + 0.5) / sub - 0.5 - s.y_px;
                for (int i = 0; i < sub; ++i) {
                    const double dx = x + (i + 0.5) / sub - 0.5 - s.x_px;
                    const double position = std::sqrt(dx * dx + dy * dy) / step;
                    const std::size_t k = static_cast<std::size_t>(position);
                    if (k + 1 >= profile.size()) continue;
                    const double f = position - static_cast<double>(k);
                    sum += profile[k] + f * (profile[k + 1] - profile[k]);
                }
            }
            expected[static_cast<std::size_t>(y) * width + x] += plateau_e * sum / (sub * sub);
        }
    }
}

}  // namespace

void render(const FrameView& out, const otf_render_options& options,
            const std::vector<SceneSphere>& spheres) {
    check_options(options);
    for (std::size_t i = 0; i < spheres.size(); ++i) check_sphere(spheres[i], i);
    const int width = out.width, height = out.height;
    const double mobile_e = plateau_for_snr(options.snr, options.background_e, options.read_noise_e);

    std::vector<double> expected(static_cast<std::size_t>(width) * height, options.background_e);
    for (const SceneSphere& s : spheres)
        add_sphere(expected, width, height, s, options.psf_sigma_px,
                   mobile_e * (s.kind == OTF_SPHERE_ANCHOR ? options.anchor_brightness : 1.0));

    const double full = full_scale(options.pixel_format);
    double gain = options.gain_adu_per_e;
    if (gain == 0.0) {
        const double peak = *std::max_element(expected.begin(), expected.end());
        const double top = peak + 3.0 * std::sqrt(peak) + 3.0 * options.read_noise_e;
        gain = top > 0.0 ? std::min(1.0, 0.8 * full / top) : 1.0;
    }

    std::mt19937_64 rng(options.seed);
    std::normal_distribution<double> read(0.0, 1.0);
    std::poisson_distribution<std::int64_t> shot;
    const bool is8 = bytes_per_pixel(options.pixel_format) == 1;
    unsigned char* base = static_cast<unsigned char*>(const_cast<void*>(out.pixels));
    for (int y = 0; y < height; ++y) {
        unsigned char* row = base + static_cast<std::size_t>(y) * out.stride_bytes;
        for (int x = 0; x < width; ++x) {
            const double lambda = expected[static_cast<std::size_t>(y) * width + x];
            double electrons = lambda;
            if (options.noise != 0) {
                // Shot noise is Poisson in the electrons the pixel collects (mean lambda).
                electrons = 0.0;
                if (lambda > 0.0) {
                    shot.param(std::poisson_distribution<std::int64_t>::param_type(lambda));
                    electrons = static_cast<double>(shot(rng));
                }
                electrons += options.read_noise_e * read(rng);
            }
            const double value = std::clamp(std::round(gain * electrons), 0.0, full);
            if (is8) {
                row[x] = static_cast<unsigned char>(value);
            } else {
                const std::uint16_t v = static_cast<std::uint16_t>(value);
                std::memcpy(row + 2 * static_cast<std::size_t>(x), &v, sizeof v);
            }
        }
    }
}

}  // namespace otf::vision
