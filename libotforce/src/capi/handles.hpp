// What one capi file needs of another's handle: the internal object behind it.
#pragma once

#include <Eigen/Core>
#include <memory>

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

// The objects behind handles are shared (common.h, "Ownership"): a handle that takes
// another keeps a reference to what it uses.
Scene& scene_of(const otf_scene* scene);
const Frames& frames_of(const otf_frames* frames);
const std::shared_ptr<Guidance>& guidance_of(otf_guidance* guidance);
const std::shared_ptr<Governor>& governor_of(otf_governor* governor);
// A new scene handle on an existing scene (the caller frees it; the scene lives on).
otf_scene* scene_handle(std::shared_ptr<Scene> scene);

}  // namespace otf::capi
