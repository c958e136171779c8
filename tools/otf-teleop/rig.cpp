#include "otf-teleop/rig.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>

#include "cli/cli.hpp"
#include "cli/device_cli.hpp"

namespace otf::teleop {

using Eigen::Vector3d;
using otf::cli::check_device;

namespace {

bool is_sim(const std::string& uri) { return uri.rfind("sim:", 0) == 0; }

// The world a sim: URI names (its world= key, "default" without one).
std::string world_of(const std::string& uri) {
    char name[80];
    const int length = otf_sim_world_name(name, sizeof name, uri.c_str());
    if (length < 0) check_device(length);
    return name;
}

template <class Copy, class Handle>
std::string copied(Copy copy, Handle* handle) {
    if (handle == nullptr) return "";
    char text[512];
    return copy(text, sizeof text, handle) >= 0 ? text : "";
}

}  // namespace

double monotonic_s() {
    timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Rig::Rig(const std::string& haptic_uri, const std::string& stage_uri, const std::string& camera_uri,
         std::uint64_t seed) {
    try {
        open(haptic_uri, stage_uri, camera_uri, seed);
    } catch (...) {
        release();  // a destructor does not run for a constructor that throws
        throw;
    }
}

void Rig::open(const std::string& haptic_uri, const std::string& stage_uri, const std::string& camera_uri,
               std::uint64_t seed) {
    // The sim: devices' world, made first so that it has this run's seed: the default
    // specimen, real time, the bead under the beam trapped (the paper's W key).
    std::optional<std::string> world;
    for (const std::string* uri : {&haptic_uri, &stage_uri, &camera_uri}) {
        if (!is_sim(*uri) || uri->find("script=") != std::string::npos || uri->find("replay=") != std::string::npos)
            continue;
        const std::string name = world_of(*uri);
        if (world && *world != name) throw otf::cli::UsageError("the sim: devices must name one world");
        world = name;
    }
    if (world) {
        check_device(otf_sim_world_options_init(&world_options_, sizeof world_options_));
        world_options_.seed = seed;
        check_device(otf_sim_world_new(&world_, world->c_str(), nullptr, &world_options_));
        world_name_ = *world;
    }
    check_device(otf_stage_open(&stage_, stage_uri.c_str(), nullptr));
    check_device(otf_stage_position(stage_start_um_.data(), 1, stage_));
    check_device(otf_camera_open(&camera_, camera_uri.c_str(), nullptr));
    check_device(otf_haptic_open(&haptic_, haptic_uri.c_str(), nullptr));
    if (world_ != nullptr) {
        std::int32_t bead = 0;
        check_device(otf_sim_world_trap(&bead, world_));
    }
}

Rig::~Rig() { release(); }

void Rig::release() {
    otf_detector_free(detector_);
    otf_haptic_free(haptic_);
    otf_camera_free(camera_);
    otf_stage_free(stage_);
    otf_sim_world_free(world_);
    detector_ = nullptr;
    haptic_ = nullptr;
    camera_ = nullptr;
    stage_ = nullptr;
    world_ = nullptr;
}

std::optional<Vector3d> Rig::beam_camera_um() const {
    if (world_ == nullptr) return std::nullopt;
    return Vector3d(Eigen::Map<const Vector3d>(world_options_.beam_camera_um));
}

std::optional<double> Rig::pixel_size_um() const {
    if (world_ == nullptr) return std::nullopt;
    return world_options_.pixel_size_um;
}

void Rig::travel(double min_um[3], double max_um[3]) const {
    double t[6];
    check_device(otf_stage_travel(t, 2, stage_));
    for (int i = 0; i < 3; ++i) min_um[i] = t[i], max_um[i] = t[3 + i];
}

double Rig::haptic_damping_limit() const {
    double force = 0, damping = 0, stiffness = 0;
    check_device(otf_haptic_limits(&force, &damping, &stiffness, haptic_));
    return damping;
}

void Rig::set_goal(const Vector3d& goal_um) {
    if (world_ != nullptr) check_device(otf_sim_world_set_goal(world_, goal_um.data()));
}

StylusReading Rig::read_stylus() {
    StylusReading r;
    r.status = otf_haptic_read(r.position_mm.data(), r.velocity_mm_s.data(), 1, &r.buttons, haptic_);
    return r;
}

std::int32_t Rig::display(const otf_session_output& out, const double force_N[3]) {
    if (world_ != nullptr) {
        // What the screen shows the simulated operator, who engages again a while after a
        // fault has cleared, as a person would (otforce/sim.h).
        std::uint32_t screen = 0;
        if (out.flags & OTF_TELEOP_ENGAGED) screen |= OTF_SIM_SCREEN_ENGAGED;
        if (out.flags & OTF_TELEOP_FAULTED) screen |= OTF_SIM_SCREEN_FAULT;
        otf_sim_world_show(world_, screen);
    }
    return otf_haptic_set_force(nullptr, 0, haptic_, force_N);
}

StageReading Rig::read_stage() const {
    StageReading r;
    otf_stage_fault(&r.status, stage_);
    otf_stage_stream_status s{};
    s.struct_size = sizeof s;
    if (otf_stage_stream_status_get(&s, stage_) != OTF_OK) return r;
    r.command_age_s = s.command_age_s;
    r.measured = s.measured == 1;
    r.measured_um = Eigen::Map<const Vector3d>(s.measured_xyz_um);
    r.measured_age_s = s.measured_age_s;
    return r;
}

void Rig::command_stage(const double target_um[3]) {
    otf_stage_stream_target(stage_, target_um);  // a faulted stage refuses, and holds
}

Vector3d Rig::bead_um(const double trapped_um[3]) const {
    Vector3d bead = Eigen::Map<const Vector3d>(trapped_um);
    std::int32_t id = 0;
    if (world_ != nullptr) otf_sim_world_bead(bead.data(), 1, &id, world_);
    return bead;
}

// The sim: detector's defaults (otforce/detector.h): Rd 0.5 um/V and 2 mV of noise.
constexpr double sim_detector_rd_um_per_V = 0.5, sim_detector_noise_V = 0.002;

// The sim: rig's region of interest: 64 x 64 px around the beam's pixel, at 1 kHz.
constexpr int roi_px = 64;
constexpr double roi_fps = 1000;

std::optional<double> Rig::open_detector(const std::string& uri, std::vector<double> rd_um_per_V,
                                         const double beam_camera_um[3], double pixel_size_um) {
    std::string chosen = uri;
    if (chosen.empty() || chosen == "roi") {
        if (world_ == nullptr)
            throw otf::cli::UsageError("--feedback trap|both needs --detector URI on a real rig: the bead's "
                                       "position detector (comedi:..., replay:FILE, roi+CAMERA)");
        if (chosen.empty()) {
            chosen = "sim:?world=" + world_name_;
        } else {
            const long x = std::lround(beam_camera_um[0] / pixel_size_um) - roi_px / 2;
            const long y = std::lround(beam_camera_um[1] / pixel_size_um) - roi_px / 2;
            chosen = "roi+sim:?world=" + world_name_ + "&fps=" + std::to_string(static_cast<int>(roi_fps)) +
                     "&roi=" + std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(roi_px) + "," +
                     std::to_string(roi_px);
        }
    }
    otf_detector_options options;
    check_device(otf_detector_options_init(&options, sizeof options));
    std::copy(beam_camera_um, beam_camera_um + 3, options.beam_camera_um);
    options.pixel_size_um = pixel_size_um;
    check_device(otf_detector_open(&detector_, chosen.c_str(), &options));
    std::int32_t channels = 0, unit = OTF_DETECTOR_UNIT_VOLTS;
    check_device(otf_detector_channel_count(&channels, detector_));
    check_device(otf_detector_unit(&unit, detector_));
    if (channels < 2 || channels > 3)
        throw otf::cli::InputError("detector '" + chosen + "' has " + std::to_string(channels) +
                                   " channels; the bead's offset takes x, y (and z)");
    if (unit == OTF_DETECTOR_UNIT_UM) {
        if (!rd_um_per_V.empty())
            throw otf::cli::UsageError("--rd-um-per-v goes with a detector in volts; '" + chosen +
                                       "' measures the offset in um");
        detector_counts_.camera = true;
        return std::nullopt;
    }
    if (rd_um_per_V.empty()) {
        if (!is_sim(chosen))
            throw otf::cli::UsageError("--rd-um-per-v RX,RY[,RZ] is needed with a real detector: its "
                                       "displacement sensitivity from a calibration (otf-calibrate psd/active)");
        rd_um_per_V.assign(static_cast<std::size_t>(channels), sim_detector_rd_um_per_V);
    }
    if (rd_um_per_V.size() == 1) rd_um_per_V.resize(static_cast<std::size_t>(channels), rd_um_per_V[0]);
    if (rd_um_per_V.size() != static_cast<std::size_t>(channels))
        throw otf::cli::UsageError("--rd-um-per-v takes one value or one per detector channel (" +
                                   std::to_string(channels) + ")");
    rd_um_per_V_ = std::move(rd_um_per_V);
    // Only the simulated world's own detector has a noise this program knows.
    if (uri.empty()) return sim_detector_noise_V * sim_detector_rd_um_per_V;
    return std::nullopt;
}

std::optional<std::pair<Vector3d, double>> Rig::bead_offset_um() {
    if (detector_ == nullptr) return std::nullopt;
    double values[OTF_DETECTOR_MAX_CHANNELS];
    otf_detector_sample sample{};
    sample.struct_size = sizeof sample;
    if (otf_detector_read(values, OTF_DETECTOR_MAX_CHANNELS, &sample, detector_) != OTF_OK) return std::nullopt;
    detector_counts_.undetected = sample.undetected;
    detector_counts_.dropped = sample.dropped;
    // The same sample again (a read before the source's next one) is no new measurement.
    if (have_sample_ && sample.index == last_index_) return std::nullopt;
    have_sample_ = true;
    last_index_ = sample.index;
    Vector3d offset = Vector3d::Zero();
    if (rd_um_per_V_.empty()) {
        for (int i = 0; i < std::min(sample.channel_count, 3); ++i) offset[i] = values[i];
    } else if (otf_detector_offset_um(offset.data(), 3, values, nullptr, rd_um_per_V_.data(), rd_um_per_V_.size()) !=
               OTF_OK) {
        return std::nullopt;
    }
    return std::make_pair(offset, sample.time_s);
}

void Rig::trap_calibration(otf_session_options* o) const {
    std::copy(world_options_.stiffness_pN_per_um, world_options_.stiffness_pN_per_um + 3, o->trap_stiffness_pN_per_um);
    o->trap_escape_force_pN = world_options_.escape_force_pN;
    o->trap_temperature_c = world_options_.temperature_c;
    // The bead hangs in the focus, the beam's height above the glass.
    const double height_um = world_options_.beam_camera_um[2] - stage_start_um_.z();
    if (height_um > o->trap_radius_um) o->trap_height_um = height_um;
}

void Rig::grab(Frame* f) {
    std::int32_t width = 0, height = 0;
    check_device(otf_camera_frame_size(&width, &height, camera_));
    f->width = width;
    f->height = height;
    f->pixels.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
    otf_camera_frame info{};
    info.struct_size = sizeof info;
    check_device(otf_camera_grab_frame(f->pixels.data(), f->pixels.size() * sizeof(std::uint16_t), OTF_PIXEL_GRAY16,
                                       &info, camera_));
    f->exposure_s = info.exposure_time_s;
}

std::int32_t Rig::camera_status() const {
    std::int32_t status = OTF_OK;
    otf_camera_fault(&status, camera_);
    return status;
}

void Rig::start_stream() { check_device(otf_stage_stream_start(stage_)); }

void Rig::stop() {
    const double zero[3] = {0, 0, 0};
    otf_haptic_set_force(nullptr, 0, haptic_, zero);
    otf_stage_stream_stop(stage_);
}

std::string Rig::message(std::int32_t device) const {
    switch (device) {
        case OTF_TELEOP_FAULT_HAPTIC: return copied(otf_haptic_last_error_copy, haptic_);
        case OTF_TELEOP_FAULT_STAGE: return copied(otf_stage_last_error_copy, stage_);
        case OTF_TELEOP_FAULT_CAMERA: return copied(otf_camera_last_error_copy, camera_);
        default: return "";
    }
}

}  // namespace otf::teleop
