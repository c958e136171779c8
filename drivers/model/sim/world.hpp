// The specimen of the simulated rig: spheres on and above the coverslip, the trap holding
// one of them, and what the camera sees of them. The sim: devices run it in time
// (drivers/src/sim/rig.hpp); otf-sim's experiments step it directly, in process.
//
// Frames: the beam and the camera are fixed; the stage at s carries the coverslip, so a
// point x of the sample appears at x + s in the camera frame and the beam sits at
// x_beam = beam_camera_um - s on the sample (physics.md section 2, otforce/teleop.h).
//
// Physics: anchors are fixed to the glass. Free spheres diffuse in the coverslip plane
// (Stokes-Einstein with Faxen's wall factor, physics.md section 6). The trapped bead follows
// the overdamped Langevin dynamics of otforce/trap.h in the moving fluid, stepped by the
// exact Ornstein-Uhlenbeck update (World::trap_step), so it escapes
// when the stage drags it past the trap's escape force. The glass and the other spheres
// are solid; a biotin bead pressed against a streptavidin anchor (within the 10 nm reach
// of the link) for bind_contact_s binds (the paper's "light pushing", section 8.2).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <mutex>
#include <random>
#include <vector>

#include "otforce/otforce.h"

namespace otf::sim {

struct WorldSphere {
    std::int32_t id = 0;
    bool anchor = false;  // streptavidin, fluorescent, fixed; else biotin, mobile
    Eigen::Vector3d position_um = Eigen::Vector3d::Zero();
    double radius_um = 1.75;
    std::int32_t bound_to = 0;  // the anchor it bound to: fixed from then on
};

// The water and the trap; the trap's defaults are otforce/trap.h's.
struct WorldPhysics {
    double temperature_c = 20.0;
    double bind_contact_s = 0.05;
    Eigen::Vector3d stiffness_pN_per_um{10.0, 10.0, 2.5};
    double escape_force_pN = 3.3;
};

enum class WorldEvent { none, bound, escaped };

class World {
public:
    World(std::vector<WorldSphere> spheres, const Eigen::Vector3d& beam_camera_um, std::uint64_t seed,
          const WorldPhysics& physics = WorldPhysics());
    ~World();
    World(const World&) = delete;
    World& operator=(const World&) = delete;

    // The laser filter off (the paper's W key): traps the free mobile sphere nearest the
    // beam within capture_um of it. Returns its id, or 0 if none is near; a bead already
    // trapped stays so (its id is returned).
    std::int32_t trap(const Eigen::Vector3d& stage_um, double capture_um = 1.5);
    // The filter on (E): the bead, if any, is let go where it is; returns its id or 0.
    std::int32_t release();
    // Advances the specimen by dt_s while the stage moved to stage_um.
    WorldEvent step(const Eigen::Vector3d& stage_um, double dt_s);
    // Only the free spheres move, by dt_s of diffusion (exact for any dt_s): time that
    // passed while nobody watched.
    void diffuse_free(double dt_s);

    // A sphere with an id the specimen does not have yet (throws std::invalid_argument).
    void add(const WorldSphere& sphere);
    // Puts free mobile sphere id at position_um, releasing it if trapped.
    void place(std::int32_t id, const Eigen::Vector3d& position_um);

    std::int32_t trapped_id() const;
    Eigen::Vector3d stage_um() const;  // where the last step had the stage
    std::vector<WorldSphere> spheres() const;  // a consistent copy, for the camera thread
    // One sphere, without copying the others (the haptic thread's per-tick read); throws
    // std::invalid_argument for an id the specimen does not have.
    WorldSphere sphere(std::int32_t id) const;
    Eigen::Vector3d position_um(std::int32_t id) const { return sphere(id).position_um; }
    Eigen::Vector3d beam_camera_um() const { return beam_camera_um_; }

    // The camera's frame (16-bit) with the stage at stage_um: pixel_size_um per pixel. The
    // frame's top-left pixel is the camera's pixel origin_px (a region of interest).
    void render(std::vector<std::uint16_t>* frame, int width, int height, double pixel_size_um,
                const Eigen::Vector3d& stage_um, std::uint64_t frame_seed,
                const Eigen::Vector2d& origin_px = Eigen::Vector2d::Zero()) const;

private:
    WorldSphere* find(std::int32_t id);
    const WorldSphere* find(std::int32_t id) const;
    double diffusion_um2_s(const WorldSphere& s) const;
    void diffuse(double dt_s);
    void trap_step(const Eigen::Vector3d& stage_velocity_um_s, double dt_s);

    mutable std::mutex mutex_;  // the camera thread reads while the haptic thread steps
    std::vector<WorldSphere> spheres_;
    std::vector<double> diffusion_um2_s_;  // of each sphere, at its height: set when it moves
    Eigen::Vector3d beam_camera_um_;
    WorldPhysics physics_;
    double viscosity_pa_s_ = 0;  // water at the temperature (Huber et al. 2009)
    double undiffused_s_ = 0;    // time the free spheres have still to diffuse
    std::int32_t trapped_ = 0;
    otf_trap* trap_ = nullptr;
    Eigen::Vector3d trap_drag_pN_s_per_um_ = Eigen::Vector3d::Ones();  // the trap's, per axis
    Eigen::Vector3d offset_um_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d last_stage_um_ = Eigen::Vector3d::Zero();
    bool has_last_stage_ = false;
    double contact_s_ = 0;
    std::mt19937_64 rng_;
    std::normal_distribution<double> normal_{0.0, 1.0};
};

// What a camera with pixel_size_um per pixel and its top-left pixel at sensor pixel
// origin_px sees of spheres with the stage at stage_um: their images, for otf_vision_render
// (physics.md section 2: a sample point x appears at x + s).
std::vector<otf_sphere> camera_view(const std::vector<WorldSphere>& spheres, const Eigen::Vector3d& stage_um,
                                    double pixel_size_um, const Eigen::Vector2d& origin_px);

}  // namespace otf::sim
