// The simulated rig (otforce/sim.h): one world - the specimen and trap (sim/world.hpp), the
// stage that carries it, the operator's hand, the cameras' exposures and the event queue -
// run on one clock, and the registry of worlds by name that the sim: devices share.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/operator.hpp"
#include "sim/stage_model.hpp"
#include "sim/world.hpp"
#include "stage/pi_mutex.hpp"

namespace otf::drivers {

class Uri;

struct RigOptions {
    bool manual_clock = false;
    std::uint64_t seed = 1;
    int sensor_width_px = 384, sensor_height_px = 384;
    double pixel_size_um = 0.2;
    Eigen::Vector3d beam_camera_um{50, 50, 41.925};
    Eigen::Vector3d stage_start_um{38, 20, 40};  // the default specimen's sphere 2 under the beam
    otf::sim::WorldPhysics physics;
    double operator_um_per_mm = 0.6;  // physics.md section 2
};

// A camera's frame: the world averaged over its exposure (time_s is its middle), as a
// camera integrates a moving scene; a zero exposure is the instant.
struct Exposure {
    std::uint64_t index = 0;
    double time_s = 0;
    Eigen::Vector3d stage_um = Eigen::Vector3d::Zero();
    std::vector<otf::sim::WorldSphere> spheres;
};

struct RigEvent {
    std::int32_t kind = 0;  // otf_sim_event_kind
    std::int32_t sphere_id = 0, anchor_id = 0;
    double time_s = 0;
    Eigen::Vector3d position_um = Eigen::Vector3d::Zero();
};

struct StylusSample {
    Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity_mm_s = Eigen::Vector3d::Zero();
    int buttons = 0;
};

class Rig {
public:
    Rig(std::string name, std::vector<otf::sim::WorldSphere> spheres, const RigOptions& options);
    Rig(const Rig&) = delete;
    Rig& operator=(const Rig&) = delete;

    const std::string& name() const { return name_; }
    const RigOptions& options() const { return options_; }

    // The world's clock, without moving the world: CLOCK_MONOTONIC, or the manual time.
    double now() const;
    // Moves the world to now() and returns it.
    double time();
    void advance(double dt_s);  // manual clock only

    // The stage device (one per world).
    void attach_stage(const StageParams& params);
    void detach_stage();
    std::array<double, 3> stage_position();  // exact at now()
    void stage_command(const std::array<double, 3>& setpoint_um, int axes);

    // The operator's hand on the haptic device (one per world).
    void attach_operator(bool presses_to_engage);
    void detach_operator();
    StylusSample stylus();
    void feel(const Eigen::Vector3d& force_N);

    // Cameras: attach returns the camera's slot. next_exposure returns the newest finished
    // exposure after index `after` (any, without one): in real time it sleeps for it, at
    // most until the CLOCK_MONOTONIC deadline (then OTF_E_TIMEOUT); a manual world is moved
    // on to the end of the exposure instead.
    int attach_camera(double fps, double exposure_s);
    void detach_camera(int slot);
    Exposure next_exposure(int slot, std::optional<std::uint64_t> after, double deadline_s);

    // otforce/sim.h
    void add_sphere(const otf::sim::WorldSphere& sphere);
    void place_sphere(std::int32_t id, const Eigen::Vector3d& position_um);
    std::int32_t trap();
    void release();
    void set_goal(const Eigen::Vector3d& goal_um);
    void show(std::uint32_t screen);
    std::optional<std::pair<std::int32_t, Eigen::Vector3d>> bead();
    // The trapped bead's offset from the beam's focus (sample frame, um) at the physics'
    // newest step, and that step's time: what a position detector sees (none untrapped).
    struct BeadOffset {
        double time_s = 0;
        std::optional<Eigen::Vector3d> offset_um;
    };
    BeadOffset bead_offset();
    otf::sim::WorldSphere sphere(std::int32_t id);
    std::size_t take_events(RigEvent* out, std::size_t capacity, std::uint64_t* dropped);

private:
    struct Camera {
        bool attached = false;
        double period_s = 0, exposure_s = 0, first_s = 0;  // first_s: frame 0's mid-exposure
        std::uint64_t next_index = 0;                       // the next exposure to record
        std::deque<Exposure> recorded;                      // the newest few
        // The open exposure's time-weighted sums of the stage and each sphere's centre,
        // over the physics' time up to covered_s (each step's state counted once).
        double covered_s = 0, weight_s = 0;
        Eigen::Vector3d stage_sum = Eigen::Vector3d::Zero();
        std::vector<Eigen::Vector3d> centre_sums;
    };
    struct Hand {
        otf::sim::Operator model;
        bool presses = true;
        bool engaged = false;  // what the operator believes
        bool pressing = false;
        double press_end_s = 0, last_press_s = -1e300;
        double healthy_since_s = 0;  // NaN while the screen shows a fault
        Eigen::Vector3d reach_mm = Eigen::Vector3d::Zero();
        Eigen::Vector3d felt_N = Eigen::Vector3d::Zero();
    };

    double now_locked() const;    // now(), with mutex_ held
    void step_to(double time_s);  // with mutex_ held
    void step_hand(double time_s);
    void record_exposures();
    void push_event(double time_s, std::int32_t kind, std::int32_t sphere, std::int32_t anchor,
                    const Eigen::Vector3d& at);
    Eigen::Vector3d stage_at(double time_s) const;
    Eigen::Vector3d held_position() const;  // the trapped bead, else where the beam is
    void aim_hand();

    const std::string name_;
    const RigOptions options_;
    mutable PiMutex mutex_;  // everything below; the haptic thread takes it every tick
    otf::sim::World world_;
    double time_s_;          // the physics' time: a whole number of steps
    double manual_now_s_;    // a manual world's clock
    StageModel stage_;
    bool stage_attached_ = false;
    std::optional<Hand> hand_;
    std::optional<Eigen::Vector3d> goal_um_;
    std::vector<Camera> cameras_;
    std::deque<RigEvent> events_;
    std::uint64_t events_dropped_ = 0;
};

// The registry. A world lives while someone holds its shared_ptr; names are free again
// once it is gone.
std::shared_ptr<Rig> create_world(const std::string& name, std::vector<otf::sim::WorldSphere> spheres,
                                  const RigOptions& options);
std::shared_ptr<Rig> find_world(const std::string& name);  // nullptr if none
// The world a device URI names (world=, else "default"), made with the default specimen
// if no world has the name.
std::shared_ptr<Rig> open_world(const Uri& uri);
// The world name of a URI: world= or "default", checked (letters, digits, '-', '_', '.';
// 1 to 64 of them).
std::string world_name(const Uri& uri);
std::string checked_world_name(const std::string& name);

}  // namespace otf::drivers
