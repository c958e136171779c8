// otf-calibrate psd and active: passive and active power-spectrum calibration of detector
// traces (physics.md section 6), with the fit's quality, its gates and a residual plot.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "cli/plot.hpp"
#include "cli/table.hpp"
#include "otf-calibrate/fits.hpp"
#include "otforce/otforce.h"

namespace otf::calibrate {

namespace {

using cli::Row;
using cli::UsageError;

constexpr unsigned data_rgb = 0x1f77b4, fit_rgb = 0xd62728, second_rgb = 0x2ca02c, second_fit_rgb = 0xff7f0e;

struct Units {
    int code;
    const char* suffix;  // of the column names: x_um, x_nm, x_v
    const char* label;   // in the table
};

Units units_of(const cli::Args& args) {
    const std::string name = args.text("units", "um");
    if (name == "um") return {OTF_PSD_UNITS_UM, "um", "um"};
    if (name == "nm") return {OTF_PSD_UNITS_NM, "nm", "nm"};
    if (name == "V") return {OTF_PSD_UNITS_VOLTS, "v", "V"};
    throw UsageError("--units takes um, nm or V, not '" + name + "'");
}

const char* detector_name(int detector) {
    return detector == OTF_PSD_DETECTOR_DIODE ? "diode" : detector == OTF_PSD_DETECTOR_CAMERA ? "camera" : "none";
}

// The options of psd and active: everything but the sample rate.
otf_psd_options options_of(const cli::Args& args, const Units& units, const std::string& command) {
    otf_psd_options o;
    cli::check(otf_psd_options_init(&o, sizeof o));
    const double rate = args.number("sample-rate-hz", command);
    if (!(rate > 0 && std::isfinite(rate))) throw UsageError("--sample-rate-hz takes a positive number");
    o.radius_um = args.number("radius-um", command);
    o.temperature_c = args.number("temperature-c", command);
    o.height_um = args.number("height-um", 0.0);
    o.camera_exposure_s = args.number("camera-exposure-s", 0.0);
    const double nyquist = 0.5 * rate;
    o.fit_min_hz = args.number_in("fit-min-hz", 0.0, 0.0, nyquist * (1 - 1e-12));
    o.fit_max_hz = args.number("fit-max-hz", 0.0);
    if (o.fit_max_hz > nyquist)
        throw UsageError("--fit-max-hz " + args.text("fit-max-hz", "") + " is above the Nyquist frequency of " +
                         cli::format_value("%g", rate) + " Hz sampling: use at most " +
                         cli::format_value("%g", nyquist) + " Hz (or leave it out)");
    if (args.has("fit-max-hz") && !(o.fit_max_hz > o.fit_min_hz))
        throw UsageError("--fit-max-hz must exceed --fit-min-hz");
    const double block = args.number("block-length", 0.0);
    if (args.has("block-length") && !(block >= 64 && block <= 1e9 && block == std::floor(block)))
        throw UsageError("--block-length takes a whole number of samples, at least 64");
    o.block_length = static_cast<std::size_t>(block);
    o.hydrodynamic = args.flag("hydrodynamic") ? 1 : 0;
    o.bead_density_kg_m3 = args.number("bead-density-kg-m3", o.bead_density_kg_m3);
    o.viscosity_pa_s = args.number("viscosity-pa-s", 0.0);
    if (args.has("viscosity-pa-s") && !(o.viscosity_pa_s > 0))
        throw UsageError("--viscosity-pa-s takes a positive number (Pa s; water is about 0.001)");
    o.units = units.code;
    // The detector: as given, else a camera when an exposure is given, a photodiode for
    // volts, and none for positions.
    const std::string detector = args.text("detector", o.camera_exposure_s > 0 ? "camera"
                                                        : units.code == OTF_PSD_UNITS_VOLTS ? "diode" : "none");
    if (detector == "diode") o.detector = OTF_PSD_DETECTOR_DIODE;
    else if (detector == "camera") o.detector = OTF_PSD_DETECTOR_CAMERA;
    else if (detector == "none") o.detector = OTF_PSD_DETECTOR_NONE;
    else throw UsageError("--detector takes diode, none or camera, not '" + detector + "'");
    if (o.detector == OTF_PSD_DETECTOR_CAMERA && !(o.camera_exposure_s > 0))
        throw UsageError("--detector camera needs --camera-exposure-s (the exposure time, s)");
    if (o.detector != OTF_PSD_DETECTOR_CAMERA && o.camera_exposure_s > 0)
        throw UsageError("--camera-exposure-s is a camera's; it does not go with --detector " + detector);
    if ((args.has("diode-frequency-hz") || args.has("diode-alpha")) && o.detector != OTF_PSD_DETECTOR_DIODE)
        throw UsageError("--diode-frequency-hz and --diode-alpha fix the photodiode model: they need --detector diode");
    if (args.has("diode-frequency-hz")) {
        o.diode_frequency_hz = args.number("diode-frequency-hz", 0.0);
        if (!(o.diode_frequency_hz > 0)) throw UsageError("--diode-frequency-hz takes a positive number (Hz)");
    }
    if (args.has("diode-alpha")) {
        o.diode_alpha = args.number_in("diode-alpha", 0.0, 0.0, 1.0);
        o.diode_alpha_fixed = 1;
    }
    // A camera's positions carry the localisation noise of each frame, white: fitted as a
    // floor by default there (physics.md section 6), on request elsewhere.
    const std::string floor = args.text("noise-floor", o.detector == OTF_PSD_DETECTOR_CAMERA ? "fit" : "none");
    if (floor != "fit" && floor != "none") throw UsageError("--noise-floor takes fit or none, not '" + floor + "'");
    o.noise_floor = floor == "fit" ? 1 : 0;
    return o;
}

std::vector<cli::ColumnSpec> trace_columns(const Units& units, bool with_stage) {
    const std::string suffix = units.suffix;
    std::vector<cli::ColumnSpec> columns = {{"x_" + suffix, true, false, {"x"}}};
    if (with_stage) columns.push_back({"stage_um", false, false, {"stage_x_um"}});
    columns.push_back({"y_" + suffix, false, false, {"y"}});
    return columns;
}

// The library's least block count (psd.cpp), as a usage error that names what would work.
void check_blocks(const otf_psd_options& o, std::size_t count) {
    constexpr std::size_t least = 4;
    if (o.block_length != 0 && count / o.block_length < least)
        throw UsageError("--block-length " + std::to_string(o.block_length) + " leaves " +
                         std::to_string(count / o.block_length) + " block" +
                         (count / o.block_length == 1 ? "" : "s") + " of this " + std::to_string(count) +
                         "-sample trace, and the fit averages at least 4: use --block-length " +
                         std::to_string(std::max<std::size_t>(count / least, 64)) + " or less");
}

// The fit quality's plain words: refusals (not a calibration) and warnings.
void judge(const otf_psd_result& r, const std::string& axis, bool volts, cli::Report& report) {
    const std::string on = axis + ": ";
    auto hz = [](double v) { return cli::format_value("%.4g", v) + " Hz"; };
    if (!r.converged) report.converged = false;
    if (r.quality & OTF_PSD_CORNER_OUTSIDE_BAND)
        report.refusals.push_back(on + "the corner frequency " + hz(r.corner_frequency_hz) +
                                  " lies outside the fitted band " + hz(r.fit_min_hz) + " to " + hz(r.fit_max_hz));
    if (r.quality & OTF_PSD_CORNER_UNDETERMINED)
        report.refusals.push_back(on + "the corner frequency is not determined (" + hz(r.corner_frequency_hz) +
                                  " +- " + hz(r.corner_frequency_err_hz) + ")");
    if (r.quality & OTF_PSD_MODEL_MISFIT)
        report.refusals.push_back(on + "chi2 per degree of freedom is " + cli::format_value("%.3g", r.chi2_per_dof) +
                                  " (above 3): the model does not describe this spectrum");
    const double ratio = r.diffusion_um2_per_s / r.diffusion_expected_um2_per_s;
    if (r.quality & OTF_PSD_DIFFUSION_IMPLAUSIBLE)
        report.refusals.push_back(on + "D is " + cli::format_value("%.3g", ratio) +
                                  " x Einstein's, outside 1/2 to 2: not a trapped bead of this radius in this fluid");
    if (r.quality & OTF_PSD_LOW_BACKING)
        report.warnings.push_back(on + "the fit's backing is " + cli::format_value("%.2g", r.backing_percent) +
                                  " % (below 1 %): the model does not describe the spectrum within its noise" +
                                  (r.detector == OTF_PSD_DETECTOR_NONE ? " (a photodiode's filter? --detector diode)" : ""));
    if (!volts && (r.quality & OTF_PSD_DIFFUSION_OFF) && !(r.quality & OTF_PSD_DIFFUSION_IMPLAUSIBLE))
        report.warnings.push_back(on + "D is " + cli::format_value("%+.0f", 100 * (ratio - 1)) +
                                  " % from Einstein's: check the radius, temperature, viscosity, height and unit");
}

std::vector<Row> rows_of(const otf_psd_result& r, const otf_psd_options& o, const std::string& axis) {
    const std::string p = axis == "x" ? "" : axis + "_";
    const std::string on = axis == "x" ? "" : " (" + axis + ")";
    std::vector<Row> rows = {
        {p + "stiffness_pN_per_um", "stiffness" + on, "pN/um", r.stiffness_pN_per_um},
        {p + "stiffness_err_pN_per_um", "  standard error", "pN/um", r.stiffness_err_pN_per_um},
        {p + "corner_frequency_hz", "corner frequency" + on, "Hz", r.corner_frequency_hz},
        {p + "corner_frequency_err_hz", "  standard error", "Hz", r.corner_frequency_err_hz},
    };
    if (r.units == OTF_PSD_UNITS_VOLTS) {
        rows.insert(rows.end(), {
            {p + "displacement_sensitivity_um_per_V", "displacement sensitivity Rd" + on, "um/V",
             r.displacement_sensitivity_um_per_V},
            {p + "displacement_sensitivity_err_um_per_V", "  standard error", "um/V", r.displacement_sensitivity_err_um_per_V},
            {p + "force_sensitivity_pN_per_V", "force sensitivity Rf" + on, "pN/V", r.force_sensitivity_pN_per_V},
            {p + "force_sensitivity_err_pN_per_V", "  standard error", "pN/V", r.force_sensitivity_err_pN_per_V},
            {p + "diffusion_V2_per_s", "diffusion constant" + on, "V^2/s", r.diffusion_V2_per_s},
            {p + "diffusion_err_V2_per_s", "  standard error", "V^2/s", r.diffusion_err_V2_per_s},
        });
    }
    if (r.units != OTF_PSD_UNITS_VOLTS || r.active) {
        rows.insert(rows.end(), {
            {p + "diffusion_um2_per_s", r.units == OTF_PSD_UNITS_VOLTS ? "  as a position (Rd^2 D)" + on : "diffusion constant" + on,
             "um^2/s", r.diffusion_um2_per_s},
            {p + "diffusion_err_um2_per_s", "  standard error", "um^2/s", r.diffusion_err_um2_per_s},
        });
    }
    rows.push_back({p + "diffusion_expected_um2_per_s", "  expected (Einstein)", "um^2/s", r.diffusion_expected_um2_per_s});
    if (r.active) {
        rows.insert(rows.end(), {
            {p + "drag_pN_s_per_um", "drag coefficient (measured)" + on, "pN s/um", r.drag_pN_s_per_um},
            {p + "drive_frequency_hz", "drive frequency" + on, "Hz", r.drive_frequency_hz},
            {p + "drive_amplitude_um", "drive amplitude" + on, "um", r.drive_amplitude_um},
            {p + "drive_power", "drive spike power W_ex" + on, r.units == OTF_PSD_UNITS_VOLTS ? "V^2" : "um^2", r.drive_power},
            {p + "drive_power_expected_um2", "  expected W_th", "um^2", r.drive_power_expected_um2},
        });
    }
    rows.insert(rows.end(), {
        {p + "equipartition_stiffness_pN_per_um", "stiffness by equipartition" + on, "pN/um", r.equipartition_stiffness_pN_per_um},
        {p + "equipartition_stiffness_err_pN_per_um", "  standard error", "pN/um", r.equipartition_stiffness_err_pN_per_um},
    });
    if (r.detector == OTF_PSD_DETECTOR_DIODE) {
        rows.insert(rows.end(), {
            {p + "diode_frequency_hz", "diode filter frequency" + on, "Hz", r.diode_frequency_hz},
            {p + "diode_frequency_err_hz", "  standard error (0: fixed)", "Hz", r.diode_frequency_err_hz},
            {p + "diode_alpha", "diode alpha" + on, "", r.diode_alpha},
            {p + "diode_alpha_err", "  standard error (0: fixed)", "", r.diode_alpha_err},
        });
    }
    if (o.noise_floor == 1) {
        const std::string unit = r.units == OTF_PSD_UNITS_VOLTS ? "V2" : "um2";
        const std::string shown = r.units == OTF_PSD_UNITS_VOLTS ? "V^2/Hz" : "um^2/Hz";
        rows.insert(rows.end(), {
            {p + "noise_floor_" + unit + "_per_hz", "white noise floor" + on, shown, r.noise_floor_per_hz},
            {p + "noise_floor_err_" + unit + "_per_hz", "  standard error", shown, r.noise_floor_err_per_hz},
        });
    }
    rows.insert(rows.end(), {
        {p + "chi2_per_dof", "chi^2 per degree of freedom" + on, "", r.chi2_per_dof},
        {p + "backing_percent", "backing (P of a larger chi^2)" + on, "%", r.backing_percent},
        {p + "blocks", "blocks averaged" + on, "", static_cast<double>(r.block_count)},
        {p + "points_fitted", "spectral points fitted" + on, "", static_cast<double>(r.fit_point_count)},
        {p + "fit_min_hz", "fitted band from" + on, "Hz", r.fit_min_hz},
        {p + "fit_max_hz", "  to", "Hz", r.fit_max_hz},
    });
    return rows;
}

// Log-spaced bins of a dense spectrum, so a plot shows its shape, not its noise: the mean
// power per bin, and the normalised residual sqrt(M n) (mean(P / model) - 1) ~ N(0, 1).
struct Binned {
    std::vector<double> f, power;             // every bin
    std::vector<double> band_f, residual;     // bins inside the fitted band
};

Binned log_bin(const std::vector<double>& f, const std::vector<double>& p, const std::vector<double>& model,
               double blocks, double lo_hz, double hi_hz) {
    const double lo = std::log(f.front()), hi = std::log(f.back());
    const int bins = 80;
    std::vector<double> sf(bins, 0), sp(bins, 0), sr(bins, 0), n(bins, 0), nr(bins, 0);
    for (std::size_t k = 0; k < f.size(); ++k) {
        const int b = std::min(bins - 1, static_cast<int>((std::log(f[k]) - lo) / (hi - lo + 1e-12) * bins));
        sf[b] += f[k];
        sp[b] += p[k];
        n[b] += 1;
        if (f[k] >= lo_hz && f[k] <= hi_hz) sr[b] += p[k] / model[k] - 1, nr[b] += 1;
    }
    Binned out;
    for (int b = 0; b < bins; ++b) {
        if (n[b] == 0) continue;
        out.f.push_back(sf[b] / n[b]);
        out.power.push_back(sp[b] / n[b]);
        if (nr[b] == 0) continue;
        out.band_f.push_back(sf[b] / n[b]);
        out.residual.push_back(sr[b] / nr[b] * std::sqrt(blocks * nr[b]));
    }
    return out;
}

struct Plots {
    cli::Plot spectrum, residuals;
};

void add_to_plot(Plots& plots, const std::string& axis, const otf_psd_options& o, const std::vector<double>& x,
                 double rate, const otf_psd_result& r) {
    otf_psd_options shown = o;
    shown.block_length = static_cast<std::size_t>(r.block_length);
    size_t n = 0;
    cli::check(otf_psd_spectrum(nullptr, nullptr, nullptr, 0, &n, &shown, x.data(), x.size(), rate));
    std::vector<double> f(n), power(n), model(n);
    cli::check(otf_psd_spectrum(f.data(), power.data(), model.data(), n, &n, &shown, x.data(), x.size(), rate));
    const Binned b = log_bin(f, power, model, r.block_count, r.fit_min_hz, r.fit_max_hz);
    const bool first = axis == "x";
    plots.spectrum.series.push_back({axis + " measured", b.f, b.power, cli::Series::Style::points,
                                     first ? data_rgb : second_rgb, {}});
    plots.spectrum.series.push_back({axis + " fit", f, model, cli::Series::Style::line, first ? fit_rgb : second_fit_rgb, {}});
    plots.residuals.series.push_back({axis + " residual", b.band_f, b.residual,
                                      cli::Series::Style::points, first ? data_rgb : second_rgb, {}});
    for (cli::Plot* p : {&plots.spectrum, &plots.residuals}) {
        p->x_markers.push_back(r.fit_min_hz);
        p->x_markers.push_back(r.fit_max_hz);
    }
    plots.spectrum.notes.push_back(axis + ": f_c " + cli::format_value("%.4g", r.corner_frequency_hz) + " Hz, k " +
                                   cli::format_value("%.4g", r.stiffness_pN_per_um) + " pN/um");
    plots.spectrum.notes.push_back(axis + ": chi2/dof " + cli::format_value("%.3f", r.chi2_per_dof) + ", backing " +
                                   cli::format_value("%.3g", r.backing_percent) + " %");
}

void save(Plots& plots, const cli::Args& args, const otf_psd_options& o, const Units& units) {
    const std::string model = o.hydrodynamic ? "hydrodynamic" : "Lorentzian";
    const std::string detector = o.detector == OTF_PSD_DETECTOR_DIODE ? ", photodiode filter"
                                 : o.detector == OTF_PSD_DETECTOR_CAMERA ? ", camera blur" : "";
    plots.spectrum.title = "Power spectrum, aliased " + model + detector + " fit (dashed: band)";
    plots.spectrum.x_label = plots.residuals.x_label = "frequency (Hz)";
    plots.spectrum.y_label = std::string("power spectral density (") + (units.code == OTF_PSD_UNITS_VOLTS ? "V" : "um") + "^2/Hz)";
    plots.spectrum.log_x = plots.spectrum.log_y = plots.residuals.log_x = true;
    plots.residuals.title = "Normalised residuals in the fitted band (N(0, 1) for a good fit)";
    plots.residuals.y_label = "residual (standard deviations)";
    cli::save_plots(args.text("plot", ""), {plots.spectrum, plots.residuals}, 1);
}

// What psd and active take from the command line, checked before any file is read.
struct Setup {
    Units units;
    otf_psd_options options;
    double rate;
    otf_psd_drive drive;
};

Setup setup_of(const cli::Args& args, bool active) {
    const std::string command = active ? "active" : "psd";
    Setup s{units_of(args), {}, 0, {}};
    s.options = options_of(args, s.units, command);
    s.rate = args.number("sample-rate-hz", command);
    cli::check(otf_psd_drive_init(&s.drive, sizeof s.drive));
    if (active) {
        s.drive.frequency_hz = args.number("drive-frequency-hz", 0.0);
        s.drive.amplitude_um = args.number("drive-amplitude-um", 0.0);
        if ((args.has("drive-frequency-hz") && !(s.drive.frequency_hz > 0 && s.drive.frequency_hz < 0.5 * s.rate)) ||
            (args.has("drive-amplitude-um") && !(s.drive.amplitude_um > 0)))
            throw UsageError("--drive-frequency-hz takes a frequency below Nyquist, --drive-amplitude-um a positive amplitude");
    }
    return s;
}

cli::Report fit_table(const cli::Args& args, const Setup& setup, const cli::Table& table, const std::string& input,
                      bool active) {
    const Units& units = setup.units;
    const otf_psd_options& o = setup.options;
    const double rate = setup.rate;
    const otf_psd_drive& drive = setup.drive;
    if (active && !table.has("stage_um") && !(drive.frequency_hz > 0 && drive.amplitude_um > 0))
        throw UsageError("active needs the stage's drive: a stage_um column in " + input +
                         ", or both --drive-frequency-hz and --drive-amplitude-um");
    check_blocks(o, table.rows());
    cli::Report report({{"detector", "detector model", "", 0, detector_name(o.detector)},
                        {"units", "unit of the trace", "", 0, units.label},
                        {"viscosity_pa_s", "viscosity", "Pa s", 0}});
    Plots plots;
    for (const char* axis : {"x", "y"}) {
        const std::string column = std::string(axis) + "_" + units.suffix;
        if (!table.has(column)) continue;
        if (active && axis[0] == 'y') {
            report.warnings.push_back("y: not calibrated: the stage drives one axis, and active calibrates x");
            continue;
        }
        const std::vector<double>& x = table.column(column);
        otf_psd_result r{};
        r.struct_size = sizeof r;
        if (active)
            cli::check(otf_psd_calibrate_active(&r, &o, &drive, x.data(),
                                                table.has("stage_um") ? table.column("stage_um").data() : nullptr,
                                                x.size(), rate));
        else
            cli::check(otf_psd_calibrate(&r, &o, x.data(), x.size(), rate));
        report.rows[2].value = r.viscosity_pa_s;
        const std::vector<Row> rows = rows_of(r, o, axis);
        report.rows.insert(report.rows.end(), rows.begin(), rows.end());
        judge(r, axis, units.code == OTF_PSD_UNITS_VOLTS, report);
        if (args.has("plot")) add_to_plot(plots, axis, o, x, rate, r);
    }
    if (args.has("plot")) save(plots, args, o, units);
    return report;
}

cli::Report calibrate(const cli::Args& args, const std::string& input, bool active) {
    const Setup setup = setup_of(args, active);
    const cli::Table table = cli::Table::read(input, cli::table_request(args, trace_columns(setup.units, active)));
    return fit_table(args, setup, table, input, active);
}

}  // namespace

cli::Report calibrate_table(const cli::Args& args, const cli::Table& table, const std::string& input, bool active) {
    return fit_table(args, setup_of(args, active), table, input, active);
}

cli::Report psd(const cli::Args& args, const std::string& input) { return calibrate(args, input, false); }
cli::Report active(const cli::Args& args, const std::string& input) { return calibrate(args, input, true); }

}  // namespace otf::calibrate
