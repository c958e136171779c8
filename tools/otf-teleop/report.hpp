// otf-teleop's session report: the outcome and whether the trial counts, the haptic loop's
// timing, the camera, the log, and the paper's measures - as JSON (nlohmann) or a table.
#pragma once

#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "otforce/otforce.h"

namespace otf::teleop {

struct SessionReport {
    otf_session_summary summary{};
    std::string outcome;         // otf_session_outcome_copy: "device failure: stage: ..."
    std::string condition;       // V+H or V
    std::string feedback;        // guidance, trap or both (--feedback)
    double feedback_gain_N_per_pN = 0;
    // A camera detector (roi+): its frames without the bead and those it dropped.
    std::optional<std::pair<std::uint64_t, std::uint64_t>> roi_undetected_dropped;
    bool realtime = false;       // SCHED_FIFO was granted to the haptic thread
    double period_s = 0.001;
    std::vector<double> periods_s, baseline_periods_s;
    std::uint64_t camera_frames = 0, camera_failures = 0;
    std::vector<double> vision_s;
    std::uint64_t log_rows = 0, log_dropped = 0;
    std::optional<otf_trial_metrics> measures;
};

nlohmann::json report_json(const SessionReport& r);
// "stage" for OTF_TELEOP_FAULT_STAGE...; NULL for anything else.
const char* device_name(std::int32_t device);
void print_table(std::FILE* out, const SessionReport& r);

}  // namespace otf::teleop
