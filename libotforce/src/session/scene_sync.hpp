// Camera detections into the guidance scene (otforce/session.h, "Camera frames"): tracking
// on the coverslip, the one policy for spheres that appear, leave the view or vanish, the
// held spheres, and the escape test. Called from the camera thread and the control thread;
// every call takes the one lock (never the haptic thread's business).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "otforce/session.h"
#include "scene/scene.hpp"
#include "vision/track.hpp"

namespace otf::session {

struct SyncOptions {
    double pixel_size_um;
    double trap_capture_um;
    double reacquire_um;
    int confirm_frames;
    int escape_missed_frames;
    int max_missed_frames;
};

// A sphere as the session knows it.
struct KnownSphere {
    std::int32_t id = 0;
    std::int32_t role = OTF_ROLE_MOBILE;  // otf_role
    Eigen::Vector3d position_um = Eigen::Vector3d::Zero();
    double radius_um = 0;
    std::int32_t track_id = 0;  // the tracker's track, 0 while unlinked
    bool in_view = false, seen = false, held = false;
    int unseen_in_view = 0;     // frames in view without a track, while unlinked
    Eigen::Vector3d sum_um = Eigen::Vector3d::Zero();  // an anchor's observations
    int observations = 0;
};

// What one frame changed, for the session's events.
struct FrameChange {
    std::vector<std::int32_t> added, lost;
    bool escaped = false;  // the task's trapped sphere left the beam in this frame
    std::int32_t trapped_id = 0;
};

class SceneSync {
public:
    SceneSync(std::shared_ptr<Scene> scene, const SyncOptions& options);

    // One frame's detections (camera pixels) from a frame of width x height pixels, with
    // the stage at stage_um and the beam at beam_camera_um at the exposure.
    FrameChange apply(const std::vector<otf_sphere>& detections, int width, int height,
                      const Eigen::Vector3d& stage_um, const Eigen::Vector3d& beam_camera_um);

    // The task. trapped_id 0 means the sphere the beam holds; returns the ids used.
    std::int32_t set_binding(std::int32_t trapped_id, std::int32_t anchor_id,
                             std::vector<double> angles_deg, std::size_t site);
    std::int32_t set_goal(std::int32_t trapped_id, const Eigen::Vector3d& goal_um);

    std::vector<KnownSphere> spheres() const;
    std::size_t count() const;

private:
    std::int32_t trapped_sphere(std::int32_t wanted) const;  // with the lock held
    KnownSphere* find(std::int32_t id);
    void add(const otf_track& track, const Eigen::Vector3d& position_um, double radius_um,
             FrameChange* change);
    void remove(std::size_t index, FrameChange* change);
    bool inside_view(const KnownSphere& s) const;
    static std::int32_t role_of(std::int32_t kind);

    std::shared_ptr<Scene> scene_;
    SyncOptions options_;
    mutable std::mutex mutex_;
    vision::Tracker tracker_;
    std::vector<KnownSphere> spheres_;  // sorted by id
    std::int32_t next_id_ = 1;
    std::int32_t task_trapped_ = 0;     // 0 until a task is set
    bool escaped_ = false;
    // The view of the last frame, in coverslip um.
    Eigen::Vector2d view_lo_um_ = Eigen::Vector2d::Zero(), view_hi_um_ = Eigen::Vector2d::Zero();
};

}  // namespace otf::session
