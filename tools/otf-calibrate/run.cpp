#include "otf-calibrate/run.hpp"

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cli/device_cli.hpp"
#include "cli/progress.hpp"
#include "otf-calibrate/fits.hpp"
#include "otforce/drivers.h"
#include "otforce/otforce.h"

namespace otf::calibrate {

namespace {

constexpr double dt_s = 0.001;         // the stage is commanded at 1 kHz
constexpr double pixel_size_um = 0.2;  // physics.md section 2
constexpr int roi_px = 64;             // the camera's region of interest around the beam
constexpr double beam_px = 100;        // the beam's sensor pixel, on both axes

struct Free {
    void operator()(otf_vision* p) const { otf_vision_free(p); }
    void operator()(otf_stage* p) const { otf_stage_free(p); }
    void operator()(otf_camera* p) const { otf_camera_free(p); }
    void operator()(otf_sim_world* p) const { otf_sim_world_free(p); }
};

// The bead's offset from the beam in one frame: the detection nearest the beam's pixel
// (beam_in_frame_px, the frame's own coordinates), within one bead radius. False when the
// bead is not there (lost).
bool bead_offset(otf_vision* vision, const std::vector<std::uint16_t>& frame, int width, int height,
                 const Eigen::Vector2d& beam_in_frame_px, double radius_um, Eigen::Vector2d* offset_um) {
    size_t count = 0;
    cli::check(otf_vision_detect(&count, vision, frame.data(), width, height, static_cast<size_t>(width) * sizeof(std::uint16_t),
                                 OTF_PIXEL_GRAY16));
    if (count == 0) return false;
    std::vector<otf_sphere> found(count);
    for (otf_sphere& s : found) s.struct_size = sizeof s;
    cli::check(otf_vision_spheres(found.data(), count, vision, sizeof(otf_sphere)));
    double best = radius_um / pixel_size_um;
    bool seen = false;
    for (const otf_sphere& s : found) {
        const Eigen::Vector2d d = Eigen::Vector2d(s.x_px, s.y_px) - beam_in_frame_px;
        if (d.norm() < best) best = d.norm(), *offset_um = d * pixel_size_um, seen = true;
    }
    return seen;
}

// The simulated world a sim: URI names.
std::string world_of(const std::string& uri) {
    char name[80];
    const int length = otf_sim_world_name(name, sizeof name, uri.c_str());
    if (length < 0) cli::check_device(length);
    return name;
}

// The simulated world that both URIs name, made here with a manual clock (the ramps run
// faster than real time) and the beam ramp_height_um above the glass with the stage at z 0.
std::unique_ptr<otf_sim_world, Free> make_world(const std::string& stage_uri, const std::string& camera_uri,
                                                double temperature_c, double ramp_height_um, double seed) {
    if (world_of(stage_uri) != world_of(camera_uri))
        throw cli::UsageError("--stage and --camera must be sim: devices of one world");
    otf_sim_world_options o;
    cli::check_device(otf_sim_world_options_init(&o, sizeof o));
    o.clock = OTF_SIM_CLOCK_MANUAL;
    o.specimen = OTF_SIM_SPECIMEN_EMPTY;
    o.seed = static_cast<std::uint64_t>(seed);
    o.temperature_c = temperature_c;
    o.beam_camera_um[0] = o.beam_camera_um[1] = beam_px * pixel_size_um;
    o.beam_camera_um[2] = ramp_height_um;
    o.stage_start_um[0] = o.stage_start_um[1] = o.stage_start_um[2] = 0;
    otf_sim_world* raw = nullptr;
    cli::check_device(otf_sim_world_new(&raw, world_of(stage_uri).c_str(), nullptr, &o));
    return std::unique_ptr<otf_sim_world, Free>(raw);
}

// The simulated rig of run and run-active: its world, the sim: stage and camera, vision
// on the camera's frames, and the bead (sphere 1) of radius_um at bead_height_um.
struct Rig {
    Rig(const std::string& stage_uri, const std::string& camera_uri, double temperature_c, double bead_height_um,
        double seed, double radius)
        : world(make_world(stage_uri, camera_uri, temperature_c, bead_height_um, seed)), radius_um(radius),
          beam_camera_um(beam_px * pixel_size_um, beam_px * pixel_size_um, bead_height_um) {
        otf_stage* raw = nullptr;
        cli::check_device(otf_stage_open(&raw, stage_uri.c_str(), nullptr));
        stage.reset(raw);
        otf_camera* raw_camera = nullptr;
        cli::check_device(otf_camera_open(&raw_camera, camera_uri.c_str(), nullptr));
        camera.reset(raw_camera);
        cli::check_device(otf_stage_travel(travel, 2, stage.get()));
        centre = Eigen::Vector3d(0.5 * (travel[0] + travel[3]), 0.5 * (travel[1] + travel[4]), travel[2]);
        cli::check_device(otf_camera_frame_size(&width, &height, camera.get()));
        frame.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
        otf_vision_options vo;
        cli::check(otf_vision_options_init(&vo, sizeof vo));
        vo.pixel_size_um = pixel_size_um;
        otf_vision* raw_vision = nullptr;
        cli::check(otf_vision_new(&raw_vision, &vo));
        vision.reset(raw_vision);
        cli::check_device(otf_sim_world_add_sphere(world.get(), 1, OTF_SPHERE_MOBILE,
                                                   (beam_camera_um - centre).eval().data(), radius_um));
    }

    // The stage to stage_um (read back as it settled) and a fresh bead trapped under the
    // beam; returns the world's time then.
    double fresh_bead(Eigen::Vector3d& stage_um) {
        cli::check_device(otf_stage_move(nullptr, 0, nullptr, stage.get(), stage_um.data()));
        cli::check_device(otf_sim_world_advance(world.get(), 0.2));  // settled: 40 um at the slew limit
        cli::check_device(otf_stage_position(stage_um.data(), 1, stage.get()));
        cli::check_device(otf_sim_world_place_sphere(world.get(), 1, (beam_camera_um - stage_um).eval().data()));
        std::int32_t trapped = 0;
        cli::check_device(otf_sim_world_trap(&trapped, world.get()));
        if (trapped != 1) throw std::logic_error("the bead is not under the beam");
        double now_s = 0;
        cli::check_device(otf_sim_world_time(&now_s, world.get()));
        return now_s;
    }

    // Two frames at rest, exposed after start_s, give the camera's period: then each frame
    // is taken as its exposure ends, so that waiting for it never holds up the stage's
    // commands (a grab waits, in world time, for its frame). info receives the last.
    double frame_period(double start_s, otf_camera_frame* info) {
        otf_camera_frame before{};
        *info = otf_camera_frame{};
        info->struct_size = sizeof *info;
        while (info->exposure_time_s < start_s) grab(info);
        before = *info;
        grab(info);
        return info->exposure_time_s - before.exposure_time_s;
    }

    // One command period: the stage to stage_um, the world dt_s on.
    void step(const Eigen::Vector3d& stage_um) {
        cli::check_device(otf_stage_move(nullptr, 0, nullptr, stage.get(), stage_um.data()));
        cli::check_device(otf_sim_world_advance(world.get(), dt_s));
    }

    void grab(otf_camera_frame* info) {
        cli::check_device(otf_camera_grab_frame(frame.data(), frame.size() * sizeof(std::uint16_t), OTF_PIXEL_GRAY16,
                                                info, camera.get()));
    }

    // The bead's offset from the beam in the last frame grabbed (info's).
    bool bead_offset(const otf_camera_frame& info, Eigen::Vector2d* offset_um) {
        const Eigen::Vector2d beam_in_frame(beam_px - info.origin_x_px, beam_px - info.origin_y_px);
        return calibrate::bead_offset(vision.get(), frame, width, height, beam_in_frame, radius_um, offset_um);
    }

    std::unique_ptr<otf_sim_world, Free> world;
    std::unique_ptr<otf_stage, Free> stage;
    std::unique_ptr<otf_camera, Free> camera;
    std::unique_ptr<otf_vision, Free> vision;
    double radius_um, travel[6] = {};
    Eigen::Vector3d beam_camera_um, centre;
    std::int32_t width = 0, height = 0;
    std::vector<std::uint16_t> frame;
};

// The simulated rig's stage and camera URIs from --stage and --camera: the camera by default
// a region of interest around the beam at frame_rate_hz; a real rig is refused with `refusal`.
struct SimRigUris {
    std::string stage, camera;
};

SimRigUris sim_rig_uris(const cli::Args& args, double frame_rate_hz, const char* refusal) {
    char default_camera[96];
    std::snprintf(default_camera, sizeof default_camera, "sim:?fps=%.6g&roi=%d,%d,%d,%d", frame_rate_hz,
                  static_cast<int>(beam_px) - roi_px / 2, static_cast<int>(beam_px) - roi_px / 2, roi_px, roi_px);
    SimRigUris uris{args.text("stage", "sim:"), args.text("camera", default_camera)};
    if (uris.stage.rfind("sim:", 0) != 0 || uris.camera.rfind("sim:", 0) != 0) throw cli::UsageError(refusal);
    return uris;
}

}  // namespace

// The escape-force method on piezo travel (Visscher, Gross and Block 1996; paper section
// 5; physics.md section 6): each ramp moves the stage back and forth across `leg_um` at speeds
// rising by `step_um_s` from leg to leg, while the camera follows the bead's offset from
// the beam; the ramp ends when the bead is lost. The samples go through the same fit as
// `otf-calibrate escape`. It runs on the drivers' simulated rig: the sim: stage moves the
// world's coverslip, the sim: camera images it, and a fresh bead is put under the beam for
// every ramp.
cli::Report run(const cli::Args& args) {
    const double frame_rate_hz = args.number("frame-rate-hz", 50);
    const SimRigUris uris = sim_rig_uris(args, frame_rate_hz,
                                         "run drives the simulated rig (--stage sim: --camera sim:); a real rig's "
                                         "ramps are recorded with otf-stage ramp and fitted with otf-calibrate escape");
    const double radius_um = args.number("radius-um", "run");
    const double temperature_c = args.number("temperature-c", "run");
    args.number("height-um", "run");  // needed by the fit; checked there
    const double ramp_height_um = args.number("ramp-height-um", 20.0 * radius_um);
    const double ramps_value = args.number("ramps", 10);
    if (!(ramps_value >= 1 && ramps_value <= 1000 && ramps_value == std::floor(ramps_value)))
        throw cli::UsageError("--ramps takes a whole number from 1 to 1000");
    const double start_um_s = args.number("start-velocity-um-s", 10), step_um_s = args.number("step-velocity-um-s", 5);
    const double stop_um_s = args.number("max-velocity-um-s", 400), leg_um = args.number("leg-um", 40);
    if (!(start_um_s > 0 && step_um_s > 0 && stop_um_s > start_um_s && leg_um > 0 && leg_um <= 60 &&
          frame_rate_hz >= 1 && frame_rate_hz <= 1000))
        throw cli::UsageError("the ramp needs 0 < start < max velocity, a positive step, 0 < leg <= 60 um and a "
                              "frame rate of 1 to 1000 Hz");
    const double seed = args.number("seed", 1);
    if (!(ramp_height_um > radius_um && ramp_height_um <= 1000))
        throw cli::UsageError("--ramp-height-um must exceed the radius and be at most 1000 um");

    Rig rig(uris.stage, uris.camera, temperature_c, ramp_height_um, seed, radius_um);
    otf_sim_world* const world_handle = rig.world.get();
    const Eigen::Vector3d& centre = rig.centre;

    EscapeSamples samples;
    const int ramps = static_cast<int>(ramps_value);
    cli::Progress progress("ramps", static_cast<std::size_t>(ramps));
    for (int k = 0; k < ramps; ++k) {
        // The stage to the ramp's start, and a fresh bead under the beam, ramp_height_um above the glass.
        Eigen::Vector3d stage_um = centre - Eigen::Vector3d(leg_um / 2, 0, 0);
        const double ramp_start_s = rig.fresh_bead(stage_um);
        otf_camera_frame info{};
        const double period_s = rig.frame_period(ramp_start_s, &info);
        double t = 0, direction = 1;
        cli::check_device(otf_sim_world_time(&t, world_handle));
        double next_frame = info.exposure_time_s + period_s + 0.5 * info.exposure_s;
        int lost_frames = 0;
        for (double v = start_um_s; v <= stop_um_s && lost_frames < 3; v += step_um_s, direction = -direction) {
            const int steps = static_cast<int>(std::ceil(leg_um / v / dt_s));
            const double leg_start_s = t;
            for (int i = 0; i < steps && lost_frames < 3; ++i) {
                stage_um.x() += direction * v * dt_s;
                rig.step(stage_um);
                t += dt_s;
                if (t + 1e-9 < next_frame) continue;
                // The frame just finished: the offset at its exposure, the stage's speed then.
                rig.grab(&info);
                next_frame = info.exposure_time_s + period_s + 0.5 * info.exposure_s;
                if (info.exposure_time_s < leg_start_s) continue;  // exposed in the leg before
                Eigen::Vector2d offset;
                const bool seen = rig.bead_offset(info, &offset);
                lost_frames = seen ? 0 : lost_frames + 1;
                samples.ramp.push_back(k + 1);
                samples.t_s.push_back(info.exposure_time_s - ramp_start_s);
                samples.stage_velocity_um_s.push_back(direction * v);
                samples.offset_x_um.push_back(seen ? offset.x() : NAN);
                samples.offset_y_um.push_back(seen ? offset.y() : NAN);
            }
        }
        cli::check_device(otf_sim_world_release(world_handle));
        progress.update(static_cast<std::size_t>(k + 1));
    }
    if (args.has("csv")) {
        std::FILE* f = std::fopen(args.text("csv", "").c_str(), "w");
        if (f == nullptr) throw std::runtime_error(args.text("csv", "") + ": cannot write the ramps");
        std::fprintf(f, "ramp,t_s,stage_velocity_um_s,offset_x_um,offset_y_um\n");
        for (std::size_t i = 0; i < samples.ramp.size(); ++i) {
            std::fprintf(f, "%d,%.4f,%.4f,", samples.ramp[i], samples.t_s[i], samples.stage_velocity_um_s[i]);
            if (std::isnan(samples.offset_x_um[i])) std::fprintf(f, ",\n");  // empty: the bead is lost
            else std::fprintf(f, "%.5f,%.5f\n", samples.offset_x_um[i], samples.offset_y_um[i]);
        }
        if (std::fclose(f) != 0) throw std::runtime_error(args.text("csv", "") + ": cannot write the ramps");
    }
    // The fit takes the drag where the world held the bead: left in bulk, it read the
    // 2.9 % larger wall drag at the default 20 R as a stiffness 2.9 % low.
    return escape_fit(args, samples, "run", ramp_height_um);
}

// Active calibration (Tolic-Norrelykke et al. 2006; physics.md section 6) on the simulated
// rig: the stage oscillates along x at f_drive with amplitude A about the middle of its
// travel, the camera follows the trapped bead's offset from the beam, and the trace with
// the stage's measured position goes through the fit of `otf-calibrate active`.
cli::Report run_active(const cli::Args& args) {
    const double frame_rate_hz = args.number("frame-rate-hz", 250);
    const SimRigUris uris = sim_rig_uris(args, frame_rate_hz,
                                         "run-active drives the simulated rig (--stage sim: --camera sim:); on a "
                                         "real rig, record the detector and the stage and fit them with "
                                         "otf-calibrate active");
    const double radius_um = args.number("radius-um", "run-active");
    const double temperature_c = args.number("temperature-c", "run-active");
    const double bead_height_um = args.number("height-um", 20.0 * radius_um);
    const double drive_hz = args.number("drive-frequency-hz", 8), amplitude_um = args.number("drive-amplitude-um", 0.5);
    const double seconds = args.number("seconds", 40), max_speed_um_s = args.number("max-velocity-um-s", 50);
    if (!(frame_rate_hz >= 1 && frame_rate_hz <= 1000))
        throw cli::UsageError("--frame-rate-hz takes 1 to 1000 Hz (the sim: camera's range)");
    if (!(bead_height_um > radius_um && bead_height_um <= 1000))
        throw cli::UsageError("--height-um must exceed the radius and be at most 1000 um");
    if (!(drive_hz > 0 && drive_hz < 0.25 * frame_rate_hz))
        throw cli::UsageError("--drive-frequency-hz must lie between 0 and a quarter of the frame rate (" +
                              cli::format_value("%g", 0.25 * frame_rate_hz) + " Hz)");
    if (!(amplitude_um > 0 && max_speed_um_s > 0 && 2 * M_PI * drive_hz * amplitude_um <= max_speed_um_s))
        throw cli::UsageError("the drive's peak speed 2 pi f A must stay within --max-velocity-um-s (" +
                              cli::format_value("%g", max_speed_um_s) + " um/s): at " + cli::format_value("%g", drive_hz) +
                              " Hz, an amplitude of at most " +
                              cli::format_value("%.3g", max_speed_um_s / (2 * M_PI * drive_hz)) + " um");
    if (!(seconds * frame_rate_hz >= 1024 && seconds <= 3600))
        throw cli::UsageError("--seconds must give at least 1024 frames and be at most 3600");
    const double seed = args.number("seed", 1);

    Rig rig(uris.stage, uris.camera, temperature_c, bead_height_um, seed, radius_um);
    for (int axis = 0; axis < 3; ++axis)
        if (!(rig.centre[axis] - amplitude_um >= rig.travel[axis] || axis != 0) ||
            !(rig.centre[axis] + amplitude_um <= rig.travel[axis + 3] || axis != 0))
            throw cli::UsageError("--drive-amplitude-um " + cli::format_value("%g", amplitude_um) +
                                  " does not fit in the stage's travel");
    Eigen::Vector3d stage_um = rig.centre;
    const double start_s = rig.fresh_bead(stage_um);
    const Eigen::Vector3d middle = stage_um;
    otf_camera_frame info{};
    const double period_s = rig.frame_period(start_s, &info);
    double t = 0;
    cli::check_device(otf_sim_world_time(&t, rig.world.get()));
    double next_frame = info.exposure_time_s + period_s + 0.5 * info.exposure_s;
    const std::size_t frames = static_cast<std::size_t>(seconds / period_s);
    std::vector<double> x_um, stage_x_um;
    x_um.reserve(frames);
    stage_x_um.reserve(frames);
    cli::Progress progress("frames", frames);
    const double drive_start_s = t;
    while (x_um.size() < frames) {
        stage_um.x() = middle.x() + amplitude_um * std::sin(2 * M_PI * drive_hz * (t + dt_s - drive_start_s));
        rig.step(stage_um);
        t += dt_s;
        if (t + 1e-9 < next_frame) continue;
        rig.grab(&info);
        next_frame = info.exposure_time_s + period_s + 0.5 * info.exposure_s;
        Eigen::Vector2d offset;
        if (!rig.bead_offset(info, &offset))
            throw std::runtime_error("the bead left the trap " + cli::format_value("%.3g", t - drive_start_s) +
                                     " s into the drive: use a smaller --drive-amplitude-um or --drive-frequency-hz");
        double measured[3];
        cli::check_device(otf_stage_position(measured, 1, rig.stage.get()));
        x_um.push_back(offset.x());
        stage_x_um.push_back(measured[0]);
        if ((x_um.size() & 255) == 0) progress.update(x_um.size());
    }
    cli::check_device(otf_sim_world_release(rig.world.get()));
    progress.update(frames);
    if (args.has("csv")) {
        std::FILE* f = std::fopen(args.text("csv", "").c_str(), "w");
        if (f == nullptr) throw std::runtime_error(args.text("csv", "") + ": cannot write the trace");
        std::fprintf(f, "x_um,stage_um\n");
        for (std::size_t i = 0; i < x_um.size(); ++i) std::fprintf(f, "%.6f,%.6f\n", x_um[i], stage_x_um[i]);
        if (std::fclose(f) != 0) throw std::runtime_error(args.text("csv", "") + ": cannot write the trace");
    }
    // The fit of `active` on this trace: the camera's rate and exposure, the options given.
    std::vector<std::string> fit_argv = {"--sample-rate-hz", cli::format_value("%.17g", 1.0 / period_s),
                                         "--radius-um", args.text("radius-um", ""),
                                         "--temperature-c", args.text("temperature-c", ""), "--units", "um"};
    if (info.exposure_s > 0)
        fit_argv.insert(fit_argv.end(), {"--camera-exposure-s", cli::format_value("%.17g", info.exposure_s)});
    const std::vector<std::string> passed = {"fit-min-hz", "fit-max-hz", "block-length", "viscosity-pa-s", "noise-floor", "plot"};
    for (const std::string& name : passed)
        if (args.has(name)) fit_argv.insert(fit_argv.end(), {"--" + name, args.text(name, "")});
    std::vector<std::string> fit_options = passed;
    fit_options.insert(fit_options.end(), {"sample-rate-hz", "radius-um", "temperature-c", "units", "camera-exposure-s"});
    const cli::Args fit_args(fit_argv, fit_options, {});
    const std::size_t n = x_um.size();
    // Sample i is called "line" i + 1 in messages: one run from row 0.
    const cli::Table table("the recorded trace", {{"x_um", std::move(x_um)}, {"stage_um", std::move(stage_x_um)}}, n,
                           {{0, 1}});
    return calibrate_table(fit_args, table, "the recorded trace", true);
}

}  // namespace otf::calibrate
