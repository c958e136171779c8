// Path planning by descent of the guidance field, with an A* detour out of local minima
// (see otforce/planner.h).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/options.hpp"
#include "guidance/guidance.hpp"
#include "otforce/planner.h"

namespace otf {

struct Plan {
    std::vector<Eigen::Vector3d> vertices_um;
    otf_plan_outcome outcome = OTF_PLAN_STALLED;
    std::uint32_t iterations = 0;
};

otf_plan_options plan_defaults();
const std::array<FieldSpan, 8>& plan_option_fields();
const std::array<FieldSpan, 6>& plan_result_fields();

Plan plan_path(Guidance& guidance, const Eigen::Vector3d& start_um, const otf_plan_options& options);

}  // namespace otf
