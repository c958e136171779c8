#include "otf-teleop/report.hpp"

#include <algorithm>
#include <cmath>

namespace otf::teleop {

namespace {

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

double within_share(const std::vector<double>& periods, double period_s) {
    if (periods.empty()) return NAN;
    const auto n = std::count_if(periods.begin(), periods.end(),
                                 [&](double p) { return std::fabs(p - period_s) <= 0.0002; });
    return static_cast<double>(n) / static_cast<double>(periods.size());
}

nlohmann::json periods_json(const std::vector<double>& periods, double period_s) {
    return {{"ticks", periods.size()},
            {"period_median_ms", quantile(periods, 0.5) * 1e3},
            {"period_p99_ms", quantile(periods, 0.99) * 1e3},
            {"period_p999_ms", quantile(periods, 0.999) * 1e3},
            {"period_max_ms", periods.empty() ? NAN : *std::max_element(periods.begin(), periods.end()) * 1e3},
            {"within_0_2_ms_share", within_share(periods, period_s)}};
}

std::vector<std::string> invalid_reasons(std::uint32_t bits) {
    const std::pair<std::uint32_t, const char*> names[] = {
        {OTF_INVALID_FAULTED_SHARE, "more than the allowed share of ticks faulted"},
        {OTF_INVALID_DEVICE_LOST, "a device failed"},
        {OTF_INVALID_INTERRUPTED, "interrupted"},
        {OTF_INVALID_NEVER_RAN, "never engaged"},
        {OTF_INVALID_RUNNING, "not finished"}};
    std::vector<std::string> out;
    for (const auto& [bit, name] : names)
        if (bits & bit) out.push_back(name);
    return out;
}

// The haptic loop kept its rate when it lost at most 1 period in 1000.
bool rate_met(const otf_session_summary& s) {
    return static_cast<double>(s.lost_periods) <= 0.001 * static_cast<double>(s.ticks + s.lost_periods);
}

}  // namespace

const char* device_name(std::int32_t device) {
    switch (device) {
        case OTF_TELEOP_FAULT_HAPTIC: return "haptic device";
        case OTF_TELEOP_FAULT_STAGE: return "stage";
        case OTF_TELEOP_FAULT_CAMERA: return "camera";
        case OTF_TELEOP_FAULT_LOOP: return "haptic loop";
        default: return nullptr;
    }
}

nlohmann::json report_json(const SessionReport& r) {
    const otf_session_summary& s = r.summary;
    nlohmann::json j = {
        {"outcome", r.outcome.substr(0, r.outcome.find(':'))},
        {"outcome_text", r.outcome},
        {"valid", s.valid == 1},
        {"invalid_reasons", invalid_reasons(s.invalid_reasons)},
        {"condition", r.condition},
        {"device", device_name(s.failed_device) ? nlohmann::json(device_name(s.failed_device)) : nlohmann::json()},
        {"trial_s", s.outcome_s - s.first_engage_s},
        {"ticks", s.ticks},
        {"trial_ticks", s.trial_ticks},
        {"faulted_ticks", s.faulted_ticks},
        {"faulted_share", s.faulted_share},
        {"max_faulted_share", s.max_faulted_share},
        {"lost_periods", s.lost_periods},
        {"late_ticks", s.late_ticks},
        {"rate_met", rate_met(s)},
        {"realtime", r.realtime},
        {"step_limited_ticks", s.step_limited_ticks},
        {"max_force_step_N", s.max_force_step_N},
        {"max_tick_gap_ms", s.max_tick_gap_s * 1e3},
        {"haptic", periods_json(r.periods_s, r.period_s)},
        {"camera_frames", r.camera_frames},
        {"camera_failures", r.camera_failures},
        {"frames_refused", s.frames_refused},
        {"vision_median_ms", quantile(r.vision_s, 0.5) * 1e3},
        {"vision_max_ms", r.vision_s.empty() ? NAN : *std::max_element(r.vision_s.begin(), r.vision_s.end()) * 1e3},
        {"log_rows", r.log_rows},
        {"log_rows_dropped", r.log_dropped},
        {"events_dropped", s.events_dropped}};
    if (!r.baseline_periods_s.empty()) j["baseline"] = periods_json(r.baseline_periods_s, r.period_s);
    if (r.feedback != "guidance")
        j["feedback"] = {{"mode", r.feedback},
                         {"gain_N_per_pN", r.feedback_gain_N_per_pN},
                         {"bead_offsets", s.bead_offsets},
                         {"bead_offsets_refused", s.bead_offsets_refused},
                         {"filter_delay_ms", s.filter_delay_s * 1e3},
                         {"filter_noise_pN", s.filter_noise_pN},
                         {"brownian_force_pN", s.brownian_force_pN},
                         {"passivity_ticks", s.passivity_ticks},
                         {"passivity_min_energy_mJ", s.passivity_min_energy_mJ},
                         {"escape_warnings", s.escape_warnings}};
    if (r.feedback != "guidance" && r.roi_undetected_dropped) {
        j["feedback"]["roi_frames_undetected"] = r.roi_undetected_dropped->first;
        j["feedback"]["roi_frames_dropped"] = r.roi_undetected_dropped->second;
    }
    if (r.measures) {
        const otf_trial_metrics& m = *r.measures;
        j["measures"] = {{"valid", s.valid == 1},
                         {"completion_time_s", m.completion_time_s},
                         {"steering_contact_s", m.steering_contact_s},
                         {"steering_max_penetration_um", m.steering_max_penetration_um},
                         {"binding_contact_s", m.binding_contact_s},
                         {"binding_max_penetration_um", m.binding_max_penetration_um},
                         {"binding_max_angle_deg", m.binding_max_angle_deg},
                         {"final_angle_deg", m.final_angle_deg},
                         {"final_elevation_um", m.final_elevation_um},
                         {"in_contact_at_end", m.bound == 1}};
    }
    return j;
}

void print_table(std::FILE* out, const SessionReport& r) {
    const otf_session_summary& s = r.summary;
    const double ms = 1e3;
    if (!r.baseline_periods_s.empty())
        std::fprintf(out, "baseline (the same thread doing nothing, %zu ticks): median %.3f ms, p99 %.3f ms, max %.3f ms\n",
                     r.baseline_periods_s.size(), quantile(r.baseline_periods_s, 0.5) * ms,
                     quantile(r.baseline_periods_s, 0.99) * ms,
                     *std::max_element(r.baseline_periods_s.begin(), r.baseline_periods_s.end()) * ms);
    std::fprintf(out, "\nsession: %s (%s)\n", r.outcome.c_str(), r.condition.c_str());
    if (s.valid == 1) {
        std::fprintf(out, "trial: valid\n");
    } else {
        std::string why;
        for (const std::string& reason : invalid_reasons(s.invalid_reasons)) why += (why.empty() ? "" : ", ") + reason;
        std::fprintf(out, "trial: NOT VALID (%s); its measures must not be used\n", why.c_str());
    }
    std::fprintf(out, "haptic loop: %llu ticks, %llu periods lost (%s), realtime %s\n",
                 static_cast<unsigned long long>(s.ticks), static_cast<unsigned long long>(s.lost_periods),
                 rate_met(s) ? "1 kHz kept" : "1 kHz NOT kept", r.realtime ? "yes" : "no");
    std::fprintf(out, "haptic period: median %.3f ms, p99 %.3f ms, max %.3f ms; largest force step %.4f N\n",
                 quantile(r.periods_s, 0.5) * ms, quantile(r.periods_s, 0.99) * ms, s.max_tick_gap_s * ms,
                 s.max_force_step_N);
    std::fprintf(out, "faulted ticks (zero force, stage held): %llu of %llu in the trial (%.2f %%, at most %.1f %% allowed)\n",
                 static_cast<unsigned long long>(s.faulted_ticks), static_cast<unsigned long long>(s.trial_ticks),
                 100 * s.faulted_share, 100 * s.max_faulted_share);
    std::fprintf(out, "camera: %llu frames, %llu failures, %llu refused; vision median %.1f ms\n",
                 static_cast<unsigned long long>(r.camera_frames), static_cast<unsigned long long>(r.camera_failures),
                 static_cast<unsigned long long>(s.frames_refused), quantile(r.vision_s, 0.5) * ms);
    if (r.feedback != "guidance")
        std::fprintf(out,
                     "trap feedback (%s, %.3g N/pN): %llu bead offsets, %llu refused; filter delay %.1f ms, "
                     "noise %.3f pN of the Brownian %.3f pN; passivity acted in %llu ticks; %llu escape warnings\n",
                     r.feedback.c_str(), r.feedback_gain_N_per_pN, static_cast<unsigned long long>(s.bead_offsets),
                     static_cast<unsigned long long>(s.bead_offsets_refused), s.filter_delay_s * ms, s.filter_noise_pN,
                     s.brownian_force_pN, static_cast<unsigned long long>(s.passivity_ticks),
                     static_cast<unsigned long long>(s.escape_warnings));
    if (r.feedback != "guidance" && r.roi_undetected_dropped)
        std::fprintf(out, "region of interest: %llu frames without the bead, %llu dropped\n",
                     static_cast<unsigned long long>(r.roi_undetected_dropped->first),
                     static_cast<unsigned long long>(r.roi_undetected_dropped->second));
    if (r.log_dropped > 0)
        std::fprintf(out, "trial log: %llu rows dropped (the disk did not keep up)\n",
                     static_cast<unsigned long long>(r.log_dropped));
    if (!r.measures) return;
    const otf_trial_metrics& m = *r.measures;
    std::fprintf(out, "\ntrial measures (paper section 8)%s\n", s.valid == 1 ? "" : "  -- NOT VALID, see above");
    std::fprintf(out, "  completion time                 %8.3f s\n", m.completion_time_s);
    std::fprintf(out, "  steering contact / penetration  %8.3f s  %6.3f um\n", m.steering_contact_s, m.steering_max_penetration_um);
    std::fprintf(out, "  binding contact / penetration   %8.3f s  %6.3f um\n", m.binding_contact_s, m.binding_max_penetration_um);
    std::fprintf(out, "  binding max angular deviation   %8.3f deg\n", m.binding_max_angle_deg);
    std::fprintf(out, "  final angle / elevation         %8.3f deg %6.3f um\n", m.final_angle_deg, m.final_elevation_um);
}

}  // namespace otf::teleop
