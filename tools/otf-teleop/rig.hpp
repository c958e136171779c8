// otf-teleop's devices: the stylus, the stage and the camera through libotforce_drivers,
// real or simulated alike. sim: devices are parts of one simulated world (otforce/sim.h):
// the stage carries its specimen, the camera looks at it, the operator's hand holds the
// stylus; this program only tells that hand where the task is and what the screen shows.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "otforce/drivers.h"
#include "otforce/otforce.h"

namespace otf::teleop {

// One camera frame with its exposure time (CLOCK_MONOTONIC s).
struct Frame {
    std::vector<std::uint16_t> pixels;  // 16 bits whatever the source (vision.h scales)
    int width = 0, height = 0;
    double exposure_s = 0;
};

struct StylusReading {
    Eigen::Vector3d position_mm = Eigen::Vector3d::Zero(), velocity_mm_s = Eigen::Vector3d::Zero();
    std::int32_t buttons = 0;
    std::int32_t status = OTF_OK;
};

// What the stage stream knows (otforce/stage.h, otf_stage_stream_status).
struct StageReading {
    std::int32_t status = OTF_OK;
    double command_age_s = 0;  // how long the stage has owed a command
    bool measured = false;
    Eigen::Vector3d measured_um = Eigen::Vector3d::Zero();
    double measured_age_s = 0;
};

double monotonic_s();

class Rig {
public:
    // Opens the three devices; sim: ones share one simulated world, made here with `seed`.
    Rig(const std::string& haptic_uri, const std::string& stage_uri, const std::string& camera_uri,
        std::uint64_t seed);
    ~Rig();
    Rig(const Rig&) = delete;
    Rig& operator=(const Rig&) = delete;

    bool simulated() const { return world_ != nullptr; }
    const Eigen::Vector3d& stage_start_um() const { return stage_start_um_; }
    // The simulated world's beam position and pixel size; nothing on a real rig.
    std::optional<Eigen::Vector3d> beam_camera_um() const;
    std::optional<double> pixel_size_um() const;
    void travel(double min_um[3], double max_um[3]) const;
    double haptic_damping_limit() const;  // the device's stable damping, N s/mm

    // Where the task wants the trapped sphere: the simulated operator reaches for it.
    void set_goal(const Eigen::Vector3d& goal_um);

    // The haptic thread, each tick.
    StylusReading read_stylus();
    // The force to display; what the screen shows the simulated operator.
    std::int32_t display(const otf_session_output& out, const double force_N[3]);
    StageReading read_stage() const;
    void command_stage(const double target_um[3]);
    Eigen::Vector3d bead_um(const double trapped_um[3]) const;
    // The position detector (otforce/detector.h) for measured trap-force feedback: uri, or
    // on a sim: rig without one the simulated world's (sim:?world=W); "roi" on a sim: rig
    // is the world's camera reading a 64 x 64 px region around the beam at 1 kHz. Volts
    // become um with the displacement sensitivity rd_um_per_V, one value per channel (x,
    // y[, z]), or the simulated detector's default 0.5 um/V on a sim: rig; a camera
    // source (roi+) reads um with the session's geometry (beam_camera_um, pixel_size_um)
    // and takes no Rd.
    // Returns the detector's noise (um) where this program knows it (the world's own).
    std::optional<double> open_detector(const std::string& uri, std::vector<double> rd_um_per_V,
                                        const double beam_camera_um[3], double pixel_size_um);
    // The detector's newest sample as the bead's offset (um; z 0 from a two-channel
    // detector) and its CLOCK_MONOTONIC time; nothing without a detector, while it fails
    // (the session then counts the offset as stale and the trap force fades out), or when
    // it has no sample newer than the last one given (a frame is filtered once).
    std::optional<std::pair<Eigen::Vector3d, double>> bead_offset_um();
    // A camera source's frames without the bead and dropped ones, for the report.
    struct DetectorCounts {
        bool camera = false;
        std::uint64_t undetected = 0, dropped = 0;
    };
    DetectorCounts detector_counts() const { return detector_counts_; }
    // The simulated world's trap into the session's options.
    void trap_calibration(otf_session_options* options) const;

    // The camera thread.
    void grab(Frame* frame);
    std::int32_t camera_status() const;  // OTF_OK, or the status that faulted the camera

    void start_stream();
    // Zero force on the haptic device and the stage stream stopped (it holds its target).
    void stop();
    // The driver's message for a device (an otf_teleop_fault bit), for the outcome.
    std::string message(std::int32_t device) const;

private:
    void open(const std::string& haptic_uri, const std::string& stage_uri, const std::string& camera_uri,
              std::uint64_t seed);
    void release();  // every handle, NULL-safe

    otf_sim_world* world_ = nullptr;
    otf_sim_world_options world_options_{};
    otf_stage* stage_ = nullptr;
    otf_camera* camera_ = nullptr;
    otf_haptic* haptic_ = nullptr;
    otf_detector* detector_ = nullptr;
    std::vector<double> rd_um_per_V_;  // empty for a detector in um
    bool have_sample_ = false;
    std::uint64_t last_index_ = 0;
    DetectorCounts detector_counts_;
    std::string world_name_;
    Eigen::Vector3d stage_start_um_ = Eigen::Vector3d::Zero();
};

}  // namespace otf::teleop
