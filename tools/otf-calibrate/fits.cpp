#include "otf-calibrate/fits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "cli/csv.hpp"
#include "cli/plot.hpp"
#include "otforce/otforce.h"

namespace otf::calibrate {

namespace {

using cli::Csv;
using cli::InputError;
using cli::Row;

constexpr unsigned data_rgb = 0x1f77b4, fit_rgb = 0xd62728, second_rgb = 0x2ca02c;

int distribution_of(const cli::Args& args) {
    const std::string name = args.text("distribution", "normal");
    if (name == "normal") return OTF_ESCAPE_NORMAL;
    if (name == "logistic") return OTF_ESCAPE_LOGISTIC;
    throw cli::UsageError("--distribution takes 'normal' or 'logistic', not '" + name + "'");
}

double escape_cdf(int distribution, double v, double median, double sd) {
    if (distribution == OTF_ESCAPE_NORMAL) return 0.5 * std::erfc(-(v - median) / (sd * std::sqrt(2.0)));
    const double s = sd * std::sqrt(3.0) / 3.14159265358979323846;
    return 1.0 / (1.0 + std::exp(-(v - median) / s));
}

void plot_escape(const std::string& path, const otf_escape_result& r, int distribution,
                 const std::vector<double>& per_ramp) {
    cli::Plot plot;
    plot.title = "Escape speeds over " + std::to_string(r.ramp_count) + " ramps";
    plot.x_label = "stage speed at escape (um/s)";
    plot.y_label = "fraction of ramps escaped";
    std::vector<double> escaped;
    for (double v : per_ramp)
        if (v > 0) escaped.push_back(v);
    std::sort(escaped.begin(), escaped.end());
    cli::Series data{"ramps (empirical)", {}, {}, cli::Series::Style::steps, data_rgb, {}};
    for (std::size_t i = 0; i < escaped.size(); ++i) {
        data.x.push_back(escaped[i]);
        data.y.push_back(static_cast<double>(i + 1) / per_ramp.size());
    }
    cli::Series fit{distribution == OTF_ESCAPE_NORMAL ? "normal fit" : "logistic fit", {}, {},
                    cli::Series::Style::line, fit_rgb, {}};
    const double lo = r.escape_velocity_um_s - 4 * r.escape_velocity_spread_um_s;
    const double hi = r.escape_velocity_um_s + 4 * r.escape_velocity_spread_um_s;
    for (int i = 0; i <= 200; ++i) {
        const double v = lo + (hi - lo) * i / 200;
        fit.x.push_back(v);
        fit.y.push_back(escape_cdf(distribution, v, r.escape_velocity_um_s, r.escape_velocity_spread_um_s));
    }
    plot.series = {data, fit};
    plot.x_markers = {r.escape_velocity_um_s};
    plot.legend_bottom = true;
    plot.notes = {"median " + otf::cli::format_value("%.1f", r.escape_velocity_um_s) + " +- " +
                      otf::cli::format_value("%.1f", r.escape_velocity_err_um_s) + " um/s",
                  "spread " + otf::cli::format_value("%.1f", r.escape_velocity_spread_um_s) + " um/s",
                  "escape force " + otf::cli::format_value("%.2f", r.escape_force_pN) + " pN",
                  "stiffness " + otf::cli::format_value("%.2f", r.stiffness_pN_per_um) + " pN/um"};
    cli::save_plot(path, plot);
}

}  // namespace

cli::Report escape(const cli::Args& args, const std::string& input) {
    const Csv csv = Csv::read(input, {{"ramp"}, {"t_s"}, {"stage_velocity_um_s"},
                                      {"offset_x_um", true, true}, {"offset_y_um", true, true}});
    EscapeSamples samples;
    for (std::size_t i = 0; i < csv.rows(); ++i) {
        const double id = csv.column("ramp")[i];
        if (id != std::floor(id) || std::fabs(id) > 2147483647.0)
            throw InputError(csv.where(i) + ", column ramp: " + otf::cli::format_value("%g", id) + " is not a whole number");
        samples.ramp.push_back(static_cast<std::int32_t>(id));
    }
    samples.t_s = csv.column("t_s");
    samples.stage_velocity_um_s = csv.column("stage_velocity_um_s");
    samples.offset_x_um = csv.column("offset_x_um");
    samples.offset_y_um = csv.column("offset_y_um");
    return escape_fit(args, samples, "escape");
}

cli::Report escape_fit(const cli::Args& args, const EscapeSamples& samples, const std::string& command) {
    otf_escape_options o;
    cli::check(otf_escape_options_init(&o, sizeof o));
    o.radius_um = args.number("radius-um", command);
    o.temperature_c = args.number("temperature-c", command);
    o.working_height_um = args.number("height-um", command);
    o.ramp_height_um = args.number("ramp-height-um", o.ramp_height_um);
    o.threshold_um = args.number("threshold-um", o.threshold_um);
    o.linear_fraction = args.number("linear-fraction", o.linear_fraction);
    o.safety_margin = args.number("safety-margin", o.safety_margin);
    o.governor_escape_probability = args.number("governor-probability", o.governor_escape_probability);
    o.distribution = distribution_of(args);
    const std::size_t n = samples.ramp.size();
    std::vector<double> per_ramp(n);
    otf_escape_result r{};
    r.struct_size = sizeof r;
    cli::check(otf_escape_calibrate(&r, per_ramp.data(), per_ramp.size(), &o, samples.ramp.data(), samples.t_s.data(),
                                    samples.stage_velocity_um_s.data(), samples.offset_x_um.data(),
                                    samples.offset_y_um.data(), n));
    per_ramp.resize(static_cast<std::size_t>(r.ramp_count));
    if (args.has("plot")) plot_escape(args.text("plot", ""), r, o.distribution, per_ramp);
    return {{
                {"escape_velocity_um_s", "escape speed (median)", "um/s", r.escape_velocity_um_s},
                {"escape_velocity_err_um_s", "  standard error", "um/s", r.escape_velocity_err_um_s},
                {"escape_velocity_low_um_s", "  95 % interval, low", "um/s", r.escape_velocity_low_um_s},
                {"escape_velocity_high_um_s", "  95 % interval, high", "um/s", r.escape_velocity_high_um_s},
                {"escape_velocity_spread_um_s", "escape speed spread (sd)", "um/s", r.escape_velocity_spread_um_s},
                {"escape_force_pN", "escape force", "pN", r.escape_force_pN},
                {"escape_force_err_pN", "  standard error", "pN", r.escape_force_err_pN},
                {"stiffness_pN_per_um", "stiffness (drag method)", "pN/um", r.stiffness_pN_per_um},
                {"stiffness_err_pN_per_um", "  standard error", "pN/um", r.stiffness_err_pN_per_um},
                {"faxen_factor", "wall factor at working height", "", r.faxen_factor},
                {"max_velocity_um_s", "max stage speed at height", "um/s", r.max_velocity_um_s},
                {"governor_velocity_um_s", "recommended governor speed", "um/s", r.governor_velocity_um_s},
                {"haptic_damping_Ns_per_mm", "haptic damping", "N s/mm", r.haptic_damping_Ns_per_mm},
                {"ramps", "ramps", "", static_cast<double>(r.ramp_count)},
                {"escaped_ramps", "ramps that escaped", "", static_cast<double>(r.escaped_count)},
            },
            r.converged == 1};
}

cli::Report heights(const cli::Args& args, const std::string& input) {
    const double radius_um = args.number("radius-um", "heights");
    const Csv csv = Csv::read(input, {{"nominal_height_um"}, {"escape_velocity_um_s"}});
    const std::vector<double>& h = csv.column("nominal_height_um");
    const std::vector<double>& v = csv.column("escape_velocity_um_s");
    for (std::size_t i = 0; i < csv.rows(); ++i)
        if (!(v[i] > 0))
            throw InputError(csv.where(i) + ", column escape_velocity_um_s: " + otf::cli::format_value("%g", v[i]) +
                             " must be positive");
    std::vector<double> residuals(csv.rows());
    otf_height_fit fit{};
    fit.struct_size = sizeof fit;
    cli::check(otf_height_fit_escapes(&fit, residuals.data(), residuals.size(), radius_um, h.data(),
                                      v.data(), csv.rows()));
    if (args.has("plot")) {
        cli::Plot plot;
        plot.title = "Escape speed against height (Faxen fit)";
        plot.x_label = "nominal centre height (um)";
        plot.y_label = "escape speed (um/s)";
        cli::Series model{"v_bulk / faxen(h + offset)", {}, {}, cli::Series::Style::line, fit_rgb, {}};
        const auto [lo, hi] = std::minmax_element(h.begin(), h.end());
        for (int i = 0; i <= 200; ++i) {
            const double x = *lo + (*hi - *lo) * i / 200.0;
            double factor = 0;
            cli::check(otf_physics_wall_factor(&factor, OTF_WALL_PARALLEL, radius_um, x + fit.height_offset_um));
            model.x.push_back(x);
            model.y.push_back(fit.bulk_escape_velocity_um_s / factor);
        }
        plot.series = {{"measured", h, v, cli::Series::Style::points, data_rgb, {}}, model};
        plot.legend_bottom = true;
        plot.notes = {"bulk " + otf::cli::format_value("%.1f", fit.bulk_escape_velocity_um_s) + " +- " +
                          otf::cli::format_value("%.1f", fit.bulk_escape_velocity_err_um_s) + " um/s",
                      "offset " + otf::cli::format_value("%.3f", fit.height_offset_um) + " +- " +
                          otf::cli::format_value("%.3f", fit.height_offset_err_um) + " um",
                      "rms residual " + otf::cli::format_value("%.2f", fit.rms_residual_um_s) + " um/s"};
        cli::save_plot(args.text("plot", ""), plot);
    }
    return {{
                {"bulk_escape_velocity_um_s", "bulk escape speed", "um/s", fit.bulk_escape_velocity_um_s},
                {"bulk_escape_velocity_err_um_s", "  standard error", "um/s", fit.bulk_escape_velocity_err_um_s},
                {"height_offset_um", "height offset of the focus", "um", fit.height_offset_um},
                {"height_offset_err_um", "  standard error", "um", fit.height_offset_err_um},
                {"rms_residual_um_s", "rms residual", "um/s", fit.rms_residual_um_s},
            },
            fit.converged == 1};
}

namespace {

// Log-spaced averages of a dense spectrum, so a plot shows its shape, not its noise.
void log_bin(const std::vector<double>& f, const std::vector<double>& p, std::vector<double>& fx,
             std::vector<double>& px) {
    const double lo = std::log(f.front()), hi = std::log(f.back());
    const int bins = 80;
    std::vector<double> sf(bins, 0), sp(bins, 0), n(bins, 0);
    for (std::size_t k = 0; k < f.size(); ++k) {
        const int b = std::min(bins - 1, static_cast<int>((std::log(f[k]) - lo) / (hi - lo + 1e-12) * bins));
        sf[b] += f[k];
        sp[b] += p[k];
        n[b] += 1;
    }
    for (int b = 0; b < bins; ++b)
        if (n[b] > 0) {
            fx.push_back(sf[b] / n[b]);
            px.push_back(sp[b] / n[b]);
        }
}

}  // namespace

cli::Report psd(const cli::Args& args, const std::string& input) {
    const double rate = args.number("sample-rate-hz", "psd");
    otf_psd_options o;
    cli::check(otf_psd_options_init(&o, sizeof o));
    o.radius_um = args.number("radius-um", "psd");
    o.temperature_c = args.number("temperature-c", "psd");
    o.height_um = args.number("height-um", 0.0);
    o.camera_exposure_s = args.number("camera-exposure-s", 0.0);
    o.fit_min_hz = args.number("fit-min-hz", 0.0);
    o.fit_max_hz = args.number("fit-max-hz", 0.0);
    const double block = args.number("block-length", 0.0);
    if (block < 0 || block != std::floor(block) || block > 1e12)
        throw cli::UsageError("--block-length takes a whole number of samples");
    o.block_length = static_cast<std::size_t>(block);
    o.hydrodynamic = args.flag("hydrodynamic") ? 1 : 0;
    o.bead_density_kg_m3 = args.number("bead-density-kg-m3", o.bead_density_kg_m3);
    const Csv csv = Csv::read(input, {{"x_um"}, {"y_um", false}});
    std::vector<Row> rows;
    bool converged = true;
    cli::Plot plot;
    plot.title = o.hydrodynamic ? "Power spectrum (aliased hydrodynamic fit)"
                                : "Power spectrum (aliased" +
                                      std::string(o.camera_exposure_s > 0 ? ", blurred" : "") +
                                      " Lorentzian fit)";
    plot.x_label = "frequency (Hz)";
    plot.y_label = "power spectral density (um^2/Hz)";
    plot.log_x = plot.log_y = true;
    for (const char* axis : {"x", "y"}) {
        const std::string column = std::string(axis) + "_um";
        if (!csv.has(column)) continue;
        const std::vector<double>& x = csv.column(column);
        otf_psd_result r{};
        r.struct_size = sizeof r;
        cli::check(otf_psd_calibrate(&r, &o, x.data(), x.size(), rate));
        converged = converged && r.converged == 1;
        const std::string p = axis[0] == 'x' ? "" : "y_";
        const std::string on = axis[0] == 'x' ? "" : " (y)";
        rows.insert(rows.end(), {
            {p + "stiffness_pN_per_um", "stiffness" + on, "pN/um", r.stiffness_pN_per_um},
            {p + "stiffness_err_pN_per_um", "  standard error", "pN/um", r.stiffness_err_pN_per_um},
            {p + "corner_frequency_hz", "corner frequency" + on, "Hz", r.corner_frequency_hz},
            {p + "corner_frequency_err_hz", "  standard error", "Hz", r.corner_frequency_err_hz},
            {p + "diffusion_um2_per_s", "diffusion constant" + on, "um^2/s", r.diffusion_um2_per_s},
            {p + "diffusion_err_um2_per_s", "  standard error", "um^2/s", r.diffusion_err_um2_per_s},
            {p + "diffusion_expected_um2_per_s", "  expected (Einstein)", "um^2/s", r.diffusion_expected_um2_per_s},
            {p + "equipartition_stiffness_pN_per_um", "stiffness by equipartition" + on, "pN/um",
             r.equipartition_stiffness_pN_per_um},
            {p + "equipartition_stiffness_err_pN_per_um", "  standard error", "pN/um",
             r.equipartition_stiffness_err_pN_per_um},
        });
        if (args.has("plot")) {
            size_t n = 0;
            cli::check(otf_psd_spectrum(nullptr, nullptr, nullptr, 0, &n, &o, x.data(), x.size(), rate));
            std::vector<double> f(n), power(n), model(n), fb, pb;
            cli::check(otf_psd_spectrum(f.data(), power.data(), model.data(), n, &n, &o, x.data(),
                                        x.size(), rate));
            log_bin(f, power, fb, pb);
            plot.series.push_back({std::string(axis) + " measured", fb, pb, cli::Series::Style::points,
                                   axis[0] == 'x' ? data_rgb : second_rgb, {}});
            plot.series.push_back({std::string(axis) + " fit", f, model, cli::Series::Style::line,
                                   axis[0] == 'x' ? fit_rgb : 0xff7f0e, {}});
            plot.x_markers.push_back(r.corner_frequency_hz);
            plot.notes.push_back(std::string(axis) + ": f_c " + otf::cli::format_value("%.1f", r.corner_frequency_hz) +
                                 " Hz, k " + otf::cli::format_value("%.3g", r.stiffness_pN_per_um) + " pN/um");
        }
    }
    if (args.has("plot")) cli::save_plot(args.text("plot", ""), plot);
    return {rows, converged};
}

}  // namespace otf::calibrate
