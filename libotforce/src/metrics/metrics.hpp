// The paper's performance measures from a trial (see otforce/metrics.h).
#pragma once

#include <array>
#include <cstddef>

#include "core/options.hpp"
#include "otforce/metrics.h"
#include "scene/scene.hpp"

namespace otf {

const std::array<FieldSpan, 10>& trial_metrics_fields();

otf_trial_metrics trial_metrics(const SceneSnapshot& scene, const double* t_s,
                                const double* trapped_xyz_um, std::size_t count);

}  // namespace otf
