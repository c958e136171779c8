#include "otf-calibrate/fits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "cli/plot.hpp"
#include "cli/table.hpp"
#include "otforce/otforce.h"

namespace otf::calibrate {

namespace {

using cli::InputError;
using cli::Table;
using cli::Row;

constexpr unsigned data_rgb = 0x1f77b4, fit_rgb = 0xd62728;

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

// Why an escape fit found no spread, when every ramp that escaped did so at one stage
// speed (one leg of a stepped ramp): the likelihood then narrows the distribution without
// end. Empty when the escapes differ.
std::string one_speed(const std::vector<double>& per_ramp, const std::string& command) {
    std::vector<double> escapes;
    for (double v : per_ramp)
        if (v > 0.0) escapes.push_back(v);
    if (escapes.size() < 2) return "";
    const auto [lo, hi] = std::minmax_element(escapes.begin(), escapes.end());
    if (*hi - *lo > 1e-9 * *hi) return "";
    return "every ramp that escaped (" + std::to_string(escapes.size()) + " of " + std::to_string(per_ramp.size()) +
           ") did so at the same stage speed, " + otf::cli::format_value("%g", *hi) +
           " um/s, so the spread of escape speeds cannot be fitted: " +
           (command == "run" ? "use a smaller --step-velocity-um-s, more --ramps or another --seed"
                             : "record the ramps with a finer speed step, or more of them");
}

}  // namespace

cli::Report escape(const cli::Args& args, const std::string& input) {
    const Table csv = Table::read(input, cli::table_request(args, {{"ramp"}, {"t_s"}, {"stage_velocity_um_s"},
                                                                 {"offset_x_um", true, true},
                                                                 {"offset_y_um", true, true}}));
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
    return escape_fit(args, samples, "escape", args.number("ramp-height-um", 0.0));
}

cli::Report escape_fit(const cli::Args& args, const EscapeSamples& samples, const std::string& command,
                       double ramp_height_um) {
    otf_escape_options o;
    cli::check(otf_escape_options_init(&o, sizeof o));
    o.radius_um = args.number("radius-um", command);
    o.temperature_c = args.number("temperature-c", command);
    o.working_height_um = args.number("height-um", command);
    o.ramp_height_um = ramp_height_um;
    // No sentinel on the command line: the default is the radius, any value given is used.
    o.threshold_um = args.number_in("threshold-um", o.radius_um, 1e-6, 1e3);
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
    cli::Report report{{
                {"escape_velocity_um_s", "escape speed (median)", "um/s", r.escape_velocity_um_s},
                {"escape_velocity_err_um_s", "  standard error", "um/s", r.escape_velocity_err_um_s},
                {"escape_velocity_low_um_s", "  95 % interval, low", "um/s", r.escape_velocity_low_um_s},
                {"escape_velocity_high_um_s", "  95 % interval, high", "um/s", r.escape_velocity_high_um_s},
                {"escape_velocity_spread_um_s", "escape speed spread (sd)", "um/s", r.escape_velocity_spread_um_s},
                {"escape_force_pN", "escape force", "pN", r.escape_force_pN},
                {"escape_force_err_pN", "  standard error", "pN", r.escape_force_err_pN},
                {"stiffness_pN_per_um", "stiffness (drag method)", "pN/um", r.stiffness_pN_per_um},
                {"stiffness_err_pN_per_um", "  standard error", "pN/um", r.stiffness_err_pN_per_um},
                {"drag_pN_s_per_um", "drag at ramp height", "pN s/um", r.drag_pN_s_per_um},
                {"faxen_factor", "wall factor at working height", "", r.faxen_factor},
                {"max_velocity_um_s", "max stage speed at height", "um/s", r.max_velocity_um_s},
                {"governor_velocity_um_s", "recommended governor speed", "um/s", r.governor_velocity_um_s},
                {"haptic_damping_Ns_per_mm", "haptic damping", "N s/mm", r.haptic_damping_Ns_per_mm},
                {"ramps", "ramps", "", static_cast<double>(r.ramp_count)},
                {"escaped_ramps", "ramps that escaped", "", static_cast<double>(r.escaped_count)},
            },
            r.converged == 1};
    if (r.converged != 1) {
        if (const std::string why = one_speed(per_ramp, command); !why.empty()) report.refusals.push_back(why);
    }
    return report;
}

cli::Report heights(const cli::Args& args, const std::string& input) {
    const double radius_um = args.number("radius-um", "heights");
    const Table csv = Table::read(input, cli::table_request(args, {{"nominal_height_um"}, {"escape_velocity_um_s"}}));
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


}  // namespace otf::calibrate
