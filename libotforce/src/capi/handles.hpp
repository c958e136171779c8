// What one capi file needs of another's handle: the internal object behind it.
#pragma once

#include <Eigen/Core>

#include "frames/frames.hpp"
#include "guidance/governor.hpp"
#include "guidance/guidance.hpp"
#include "otforce/frames.h"
#include "otforce/governor.h"
#include "otforce/guidance.h"
#include "otforce/scene.h"
#include "scene/scene.hpp"

namespace otf::capi {

// Writes a vector to a caller's xyz array.
inline void put_xyz(double* out, const Eigen::Vector3d& v) {
    out[0] = v.x();
    out[1] = v.y();
    out[2] = v.z();
}

Scene& scene_of(const otf_scene* scene);
const Frames& frames_of(const otf_frames* frames);
Guidance& guidance_of(otf_guidance* guidance);
Governor& governor_of(otf_governor* governor);

}  // namespace otf::capi
