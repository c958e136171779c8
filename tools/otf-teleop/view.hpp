// The bird's-eye view (paper section 4): the virtual scene seen from above, with ids,
// binding sites, the trapped sphere and the force the operator feels.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace otf::teleop {

struct ViewSphere {
    std::int32_t id;
    int role;  // otf_role
    Eigen::Vector3d position_um;
    double radius_um;
};

struct ViewState {
    std::vector<ViewSphere> spheres;
    std::vector<Eigen::Vector3d> sites_um;
    Eigen::Vector3d trapped_um = Eigen::Vector3d::Zero();
    double trapped_radius_um = 0;
    Eigen::Vector3d force_N = Eigen::Vector3d::Zero();
    double time_s = 0;
    std::string status;
};

// Writes the view as a PNG; a path that does not end in .png is refused.
void save_view(const std::string& path, const ViewState& state);

// An OpenCV window where a display exists, and a video of the session.
class ViewOutputs {
public:
    ViewOutputs(bool window, const std::string& video_path);
    ~ViewOutputs();
    ViewOutputs(const ViewOutputs&) = delete;
    ViewOutputs& operator=(const ViewOutputs&) = delete;
    bool any() const { return window_ || video_ != nullptr; }
    // Shows and records one view; returns a key pressed in the window, or 0.
    int show(const ViewState& state);

private:
    bool window_;
    struct Video;
    std::unique_ptr<Video> video_;
};

}  // namespace otf::teleop
