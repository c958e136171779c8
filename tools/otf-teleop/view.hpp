// The bird's-eye view (paper section 4): the virtual scene seen from above, with ids,
// binding sites, the trapped sphere and the force the operator feels.
#pragma once

#include <Eigen/Core>
#include <cstdint>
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

// Draws the view centred on the trapped sphere, field_um across, size_px square, and
// writes it as a PNG; a path that does not end in .png is refused.
void save_view(const std::string& path, const ViewState& state, double field_um = 60.0, int size_px = 720);

}  // namespace otf::teleop
