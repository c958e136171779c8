// otf-calibrate: trap physics and calibration from the command line.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "cli/cli.hpp"
#include "cli/modules.hpp"
#include "otf-calibrate/fits.hpp"
#include "otforce/otforce.h"
#ifdef OTF_CALIBRATE_RIG
#include "otf-calibrate/run.hpp"
#endif

namespace {

using otf::cli::Args;
using otf::cli::check;
using otf::cli::Row;

const char* const usage_text =
    "usage: otf-calibrate COMMAND [OPTIONS] [--json]\n"
    "\n"
    "Trap physics and calibration for optical tweezers (physics.md section 6).\n"
    "\n"
    "commands:\n"
    "  viscosity --temperature-c T\n"
    "      water viscosity (Huber et al. 2009)           -> viscosity_pa_s\n"
    "  faxen --radius-um R --height-um H\n"
    "      wall corrections at centre height H           -> faxen_parallel,\n"
    "                                                       brenner_perpendicular\n"
    "  limits [--radius-um R] [--height-um H] [--temperature-c T]\n"
    "         [--escape-velocity-um-s V] [--pixel-size-um P] [--px-per-mm S]\n"
    "      the rig's operating limits from the bulk escape speed V: escape force, the\n"
    "      safe stage speed at height H and the matching stylus speed. Defaults are the\n"
    "      paper's rig: R 1.75, H 1.925 (h/r = 1.1), T 20, V 100, P 0.2, S 3.\n"
    "  escape RAMPS.csv --radius-um R --temperature-c T --height-um H\n"
    "         [--ramp-height-um HR] [--threshold-um X] [--linear-fraction L]\n"
    "         [--distribution normal|logistic] [--safety-margin M]\n"
    "         [--governor-probability P] [--plot OUT.png]\n"
    "      escape-force calibration from stage ramps. Columns: ramp, t_s,\n"
    "      stage_velocity_um_s, offset_x_um, offset_y_um (an empty offset marks a lost\n"
    "      bead). H is the working height; ramps are taken in bulk unless HR is given.\n"
    "      -> escape_velocity_um_s, escape_velocity_spread_um_s, escape_force_pN,\n"
    "         stiffness_pN_per_um, drag_pN_s_per_um, faxen_factor,\n"
    "         max_velocity_um_s, governor_velocity_um_s, haptic_damping_Ns_per_mm\n"
    "         (and errors)\n"
    "  heights ESCAPES.csv --radius-um R [--plot OUT.png]\n"
    "      bulk escape speed and focus height offset from escape speeds at several\n"
    "      heights. Columns: nominal_height_um, escape_velocity_um_s.\n"
    "      -> bulk_escape_velocity_um_s, height_offset_um, rms_residual_um_s\n"
    "  psd TRACE --sample-rate-hz F --radius-um R --temperature-c T [--units um|nm|V]\n"
    "         [--detector diode|none|camera] [--diode-frequency-hz FD] [--diode-alpha A]\n"
    "         [--camera-exposure-s E] [--noise-floor fit|none] [--viscosity-pa-s ETA]\n"
    "         [--height-um H]\n"
    "         [--fit-min-hz A] [--fit-max-hz B] [--block-length N]\n"
    "         [--hydrodynamic [--bead-density-kg-m3 RHO]] [--plot OUT.png]\n"
    "      power-spectrum (passive) and equipartition calibration of a detector trace.\n"
    "      Columns: x_um (x_nm, x_V with --units) and optionally y_um, whose keys start\n"
    "      with y_. The detector is the photodiode's filter (fitted, or fixed by FD and A)\n"
    "      for volts, the camera's exposure blur when E is given, none otherwise.\n"
    "      --noise-floor fit adds a fitted white floor (a camera's localisation noise;\n"
    "      the default with a camera, none otherwise).\n"
    "      ETA defaults to water at T. --hydrodynamic fits the frequency-dependent drag\n"
    "      and inertia of a bead in bulk (RHO default 1050). --plot draws the spectrum,\n"
    "      the fit, the fitted band and the normalised residuals.\n"
    "      -> stiffness_pN_per_um, corner_frequency_hz; in V displacement_sensitivity_um_\n"
    "         per_V, force_sensitivity_pN_per_V, diffusion_V2_per_s; in um/nm\n"
    "         diffusion_um2_per_s, diffusion_expected_um2_per_s; (each with _err)\n"
    "         equipartition_stiffness_pN_per_um, diode_frequency_hz, diode_alpha,\n"
    "         noise_floor_um2_per_hz (V2 in volts),\n"
    "         chi2_per_dof, backing_percent, blocks, points_fitted, fit_min_hz,\n"
    "         fit_max_hz, detector, units, viscosity_pa_s, warnings\n"
    "  active TRACE --sample-rate-hz F --radius-um R --temperature-c T [psd's options]\n"
    "         [--drive-frequency-hz FD --drive-amplitude-um A]\n"
    "      active calibration (Tolic-Norrelykke et al. 2006): the stage oscillates at FD\n"
    "      with amplitude A along x while the detector records; the spike at FD gives\n"
    "      Rd, D and the drag without assuming R or the viscosity. Columns: psd's x, and\n"
    "      stage_um (the stage's x) unless FD and A are both given.\n"
    "      -> psd's keys with the measured drag_pN_s_per_um, and drive_frequency_hz,\n"
    "         drive_amplitude_um, drive_power (W_ex), drive_power_expected_um2 (W_th)\n"
    "  run [--stage sim:] [--camera sim:] --radius-um R --temperature-c T --height-um H\n"
    "      [--ramps N] [--ramp-height-um Z] [--start-velocity-um-s V0]\n"
    "      [--step-velocity-um-s DV] [--max-velocity-um-s VMAX] [--leg-um L]\n"
    "      [--frame-rate-hz F] [--seed S] [--csv RAMPS.csv] [escape's fit options]\n"
    "      a whole escape calibration on the simulated rig: N ramps (default 10) move the\n"
    "      stage back and forth across L um (40) at speeds rising by DV (5) from V0 (10)\n"
    "      um/s, Z um (20 R) above the glass; vision follows the bead at F frames/s (50)\n"
    "      until it is lost; the samples (written to RAMPS.csv) are fitted as by escape,\n"
    "      with the drag Z um above the glass.\n"
    "      -> the keys of escape\n"
    "  run-active [--stage sim:] [--camera sim:] --radius-um R --temperature-c T\n"
    "      [--height-um H] [--drive-frequency-hz FD] [--drive-amplitude-um A]\n"
    "      [--max-velocity-um-s VMAX] [--seconds S] [--frame-rate-hz F] [--seed N]\n"
    "      [--csv TRACE.csv] [--fit-min-hz A] [--fit-max-hz B] [--block-length N]\n"
    "      [--viscosity-pa-s ETA] [--noise-floor fit|none] [--plot OUT.png]\n"
    "      an active calibration on the simulated rig: the stage oscillates along x at FD\n"
    "      (8) Hz with amplitude A (0.5) um, its peak speed within VMAX (50) um/s, with\n"
    "      the bead H um (20 R) above the glass; vision follows it at F frames/s (250) for\n"
    "      S (40) s; the trace and the stage's position (written to TRACE.csv, columns\n"
    "      x_um, stage_um) are fitted as by active, with the camera's exposure. The\n"
    "      trap's Gaussian well is softer off its centre: the bead's 84 nm swing at the\n"
    "      default drive reads its 10 pN/um 4 % low (the effect grows as A^2).\n"
    "      -> the keys of active\n"
    "\n"
    "TRACE, RAMPS.csv, ESCAPES.csv: delimited text (comma, tab, semicolon or spaces; a\n"
    "header, matched without case, or none: then --column N picks the trace's column),\n"
    "or FILE.h5:/DATASET (HDF5), FILE.npy, FILE.npz:ARRAY, FILE.mat:VARIABLE (v5, v7.3).\n"
    "--column N|NAME takes the first column from column N or the header's NAME;\n"
    "--max-input-mb M (default 1024) bounds what is read.\n"
    "\n"
    "A fit that does not converge, or a PSD fit whose corner frequency is outside the\n"
    "fitted band or undetermined, whose chi^2 per degree of freedom is above 3 or whose D\n"
    "(um, nm) is outside 1/2 to 2 x Einstein's, is no calibration: its best estimate goes\n"
    "to stderr only, with the reason, and the exit code is 1. A backing below 1 % or a D\n"
    "more than 20 % from Einstein's is a warning (stderr, and \"warnings\" in the JSON).\n"
    "\n"
    "options:\n"
    "  --json       one JSON object with the keys named above, instead of a table\n"
    "  --help       this text\n"
    "  --version    the tool and library versions\n"
    "\n"
    "exit codes: 0 ok, 1 failure, 2 usage error, 3 bad input\n";

std::vector<Row> viscosity(const Args& args) {
    const double temperature_c = args.number("temperature-c", "viscosity");
    double viscosity_pa_s = 0;
    check(otf_physics_water_viscosity(&viscosity_pa_s, temperature_c));
    return {{"viscosity_pa_s", "water viscosity", "Pa s", viscosity_pa_s}};
}

std::vector<Row> faxen(const Args& args) {
    const double radius_um = args.number("radius-um", "faxen");
    const double height_um = args.number("height-um", "faxen");
    double parallel = 0, perpendicular = 0;
    check(otf_physics_wall_factor(&parallel, OTF_WALL_PARALLEL, radius_um, height_um));
    check(otf_physics_wall_factor(&perpendicular, OTF_WALL_PERPENDICULAR, radius_um, height_um));
    return {{"faxen_parallel", "wall factor, parallel (Faxen)", "", parallel},
            {"brenner_perpendicular", "wall factor, perpendicular (Brenner)", "", perpendicular}};
}

std::vector<Row> limits(const Args& args) {
    const double radius_um = args.number("radius-um", 1.75);
    const double height_um = args.number("height-um", 1.925);
    const double temperature_c = args.number("temperature-c", 20.0);
    const double escape_um_s = args.number("escape-velocity-um-s", 100.0);

    otf_frames_options options;
    check(otf_frames_options_init(&options, sizeof options));
    options.pixel_size_um = args.number("pixel-size-um", options.pixel_size_um);
    options.image_px_per_haptic_mm = args.number("px-per-mm", options.image_px_per_haptic_mm);
    otf_frames* raw_frames = nullptr;
    check(otf_frames_new(&raw_frames, &options));
    const std::unique_ptr<otf_frames, decltype(&otf_frames_free)> frames(raw_frames,
                                                                         otf_frames_free);
    double viscosity_pa_s = 0, drag = 0, parallel = 0, perpendicular = 0, force_pN = 0;
    double v_max_um_s = 0, um_to_mm = 0, mm_to_um = 0;
    check(otf_physics_water_viscosity(&viscosity_pa_s, temperature_c));
    check(otf_physics_stokes_drag(&drag, radius_um, viscosity_pa_s));
    check(otf_physics_wall_factor(&parallel, OTF_WALL_PARALLEL, radius_um, height_um));
    check(otf_physics_wall_factor(&perpendicular, OTF_WALL_PERPENDICULAR, radius_um, height_um));
    check(otf_physics_escape_force(&force_pN, escape_um_s, radius_um, viscosity_pa_s));
    check(otf_physics_max_safe_speed(&v_max_um_s, escape_um_s, radius_um, height_um));
    check(otf_frames_scale(&um_to_mm, frames.get(), OTF_FRAME_SAMPLE_UM, OTF_FRAME_HAPTIC_MM));
    check(otf_frames_scale(&mm_to_um, frames.get(), OTF_FRAME_HAPTIC_MM, OTF_FRAME_SAMPLE_UM));

    return {
        {"viscosity_pa_s", "water viscosity", "Pa s", viscosity_pa_s},
        {"drag_pN_s_per_um", "Stokes drag coefficient (bulk)", "pN s/um", drag},
        {"faxen_parallel", "wall factor, parallel (Faxen)", "", parallel},
        {"brenner_perpendicular", "wall factor, perpendicular (Brenner)", "", perpendicular},
        {"escape_force_pN", "escape force", "pN", force_pN},
        {"max_velocity_um_s", "safe stage speed at height", "um/s", v_max_um_s},
        {"stylus_speed_limit_mm_s", "matching stylus speed", "mm/s", v_max_um_s * um_to_mm},
        // mm of stylus over um of sample, both as lengths: the paper's factor of 1666.7.
        {"position_scale", "haptic-to-sample position scale", "", 1000.0 / mm_to_um},
    };
}

struct Command {
    const char* name;
    std::vector<std::string> options;
    std::vector<std::string> flags;                                   // besides --json, --help
    std::vector<Row> (*compute)(const Args&);                         // from options alone
    otf::cli::Report (*fit)(const Args&, const std::string& input);  // from an input file
    bool rig = false;                                                // drives devices
};

// Options of every command that reads a data file.
const std::vector<std::string> reader_options = {"column", "max-input-mb"};

std::vector<std::string> with_readers(std::vector<std::string> options) {
    options.insert(options.end(), reader_options.begin(), reader_options.end());
    return options;
}

const std::vector<std::string> psd_options = with_readers(
    {"sample-rate-hz", "radius-um", "temperature-c", "height-um", "camera-exposure-s", "fit-min-hz",
     "fit-max-hz", "block-length", "bead-density-kg-m3", "plot", "units", "detector",
     "diode-frequency-hz", "diode-alpha", "viscosity-pa-s", "noise-floor"});

std::vector<std::string> active_options() {
    std::vector<std::string> options = psd_options;
    options.insert(options.end(), {"drive-frequency-hz", "drive-amplitude-um"});
    return options;
}

const Command commands[] = {
    {"viscosity", {"temperature-c"}, {}, viscosity, nullptr},
    {"faxen", {"radius-um", "height-um"}, {}, faxen, nullptr},
    {"limits",
     {"radius-um", "height-um", "temperature-c", "escape-velocity-um-s", "pixel-size-um",
      "px-per-mm"},
     {},
     limits, nullptr},
    {"escape",
     with_readers({"radius-um", "temperature-c", "height-um", "ramp-height-um", "threshold-um",
                   "linear-fraction", "distribution", "safety-margin", "governor-probability", "plot"}),
     {},
     nullptr, otf::calibrate::escape},
    {"heights", with_readers({"radius-um", "plot"}), {}, nullptr, otf::calibrate::heights},
    {"psd", psd_options, {"hydrodynamic"}, nullptr, otf::calibrate::psd},
    {"active", active_options(), {"hydrodynamic"}, nullptr, otf::calibrate::active},
    {"run",
     {"stage", "camera", "radius-um", "temperature-c", "height-um", "ramp-height-um", "ramps",
      "start-velocity-um-s", "step-velocity-um-s", "max-velocity-um-s", "leg-um", "frame-rate-hz",
      "seed", "csv", "threshold-um", "linear-fraction", "distribution", "safety-margin",
      "governor-probability", "plot"},
     {},
     nullptr, nullptr, true},
    {"run-active",
     {"stage", "camera", "radius-um", "temperature-c", "height-um", "drive-frequency-hz", "drive-amplitude-um",
      "max-velocity-um-s", "seconds", "frame-rate-hz", "seed", "csv", "fit-min-hz", "fit-max-hz", "block-length",
      "viscosity-pa-s", "noise-floor", "plot"},
     {},
     nullptr, nullptr, true},
};

#ifdef OTF_CALIBRATE_RIG
otf::cli::Report measure(const std::string& name, const Args& args) {
    if (name == "run") return otf::calibrate::run(args);
    if (name == "run-active") return otf::calibrate::run_active(args);
    throw std::logic_error("no rig command '" + name + "'");
}
#else
// The rig commands live in otf-calibrate-rig, which alone loads the drivers: run it in
// this process's place, with the same arguments.
[[noreturn]] void run_rig(char** argv) {
    std::string tried;
    for (const std::string& path : otf::cli::module_candidates("otf-calibrate-rig")) {
        execv(path.c_str(), argv);
        tried += " " + path + " (" + std::strerror(errno) + ")";
    }
    throw std::runtime_error("cannot run the rig helper otf-calibrate-rig:" + tried);
}
#endif

}  // namespace

int main(int argc, char** argv) {
    return otf::cli::run("otf-calibrate", [&] {
        const std::vector<std::string> words(argv + 1, argv + argc);
        if (words.empty()) throw otf::cli::UsageError("no command given");
        const std::string& name = words[0];
        if (name == "--help" || name == "-h") {
            std::fputs(usage_text, stdout);
            return otf::cli::exit_ok;
        }
        if (name == "--version") {
            std::printf("otf-calibrate (otforce) %s\n", otf_version_string());
            return otf::cli::exit_ok;
        }
        for (const Command& command : commands) {
            if (name != command.name) continue;
            std::vector<std::string> rest(words.begin() + 1, words.end());
            if (std::find(rest.begin(), rest.end(), "--help") != rest.end()) {
                std::fputs(usage_text, stdout);
                return otf::cli::exit_ok;
            }
#ifndef OTF_CALIBRATE_RIG
            if (command.rig) run_rig(argv);
#endif
            std::vector<std::string> flags = command.flags;
            flags.insert(flags.end(), {"json", "help"});
            const std::string input = command.fit ? otf::cli::take_input(rest, command.options, flags, name) : "";
            const Args args(rest, command.options, flags);
            if (command.fit)
                return otf::cli::emit("otf-calibrate", command.fit(args, input), args.flag("json"));
#ifdef OTF_CALIBRATE_RIG
            if (command.rig) return otf::cli::emit("otf-calibrate", measure(name, args), args.flag("json"));
#endif
            otf::cli::print_report(command.compute(args), args.flag("json"));
            return otf::cli::exit_ok;
        }
        throw otf::cli::UsageError("unknown command '" + name + "'");
    });
}
