// C entry points of otforce/stage.h.
#include <algorithm>

#include "capi/guard.hpp"
#include "capi/device_args.hpp"
#include "otforce/stage.h"
#include "stage/stage.hpp"

struct otf_stage {
    otf_stage(const char* uri, const otf_stage_options& o) : stage(uri, o.timeout_s, o.measure_period_s) {}
    otf::drivers::Stage stage;
    otf::HandleError error;
};

namespace {

constexpr const char* options_name = "otf_stage_options";

const std::array<otf::FieldSpan, 3>& option_fields() {
    static const std::array<otf::FieldSpan, 3> fields = {OTF_FIELD(otf_stage_options, struct_size),
                                                         OTF_FIELD(otf_stage_options, timeout_s),
                                                         OTF_FIELD(otf_stage_options, measure_period_s)};
    return fields;
}

otf_stage_options option_defaults() {
    otf_stage_options o = otf::drivers::timeout_option_defaults<otf_stage_options>(0.5);
    o.measure_period_s = 0.005;
    return o;
}

// The caller's options (NULL: the defaults), checked.
otf_stage_options read_stage_options(const otf_stage_options* opts) {
    const otf_stage_options o = otf::read_options(options_name, opts, option_defaults(), option_fields());
    otf::drivers::require_timeout(o.timeout_s);
    if (otf::require_non_negative("measure_period_s", o.measure_period_s) > 60.0)
        throw otf::Error(OTF_E_DOMAIN, "measure_period_s is " + std::to_string(o.measure_period_s) +
                                           "; it must be at most 60 s");
    return o;
}

const std::array<otf::FieldSpan, 12>& status_fields() {
    static const std::array<otf::FieldSpan, 12> fields = {
        OTF_FIELD(otf_stage_stream_status, struct_size),    OTF_FIELD(otf_stage_stream_status, measured),
        OTF_FIELD(otf_stage_stream_status, measured_xyz_um), OTF_FIELD(otf_stage_stream_status, measured_time_s),
        OTF_FIELD(otf_stage_stream_status, measured_age_s), OTF_FIELD(otf_stage_stream_status, measurements),
        OTF_FIELD(otf_stage_stream_status, acked_xyz_um),   OTF_FIELD(otf_stage_stream_status, acked_time_s),
        OTF_FIELD(otf_stage_stream_status, command_age_s),  OTF_FIELD(otf_stage_stream_status, busy),
        OTF_FIELD(otf_stage_stream_status, reserved0),      OTF_FIELD(otf_stage_stream_status, now_s)};
    return fields;
}

// What the stream thread knows, as otf_stage_stream_status (one lock, no device I/O).
otf_stage_stream_status stream_status_of(const otf_stage* stage) {
    const otf::drivers::StreamStatus s = stage->stage.stream_status();
    otf_stage_stream_status out{};
    out.struct_size = sizeof out;
    out.measured = s.measured_um ? 1 : 0;
    if (s.measured_um) {
        otf::drivers::write_xyz(out.measured_xyz_um, *s.measured_um);
        out.measured_time_s = s.measured_time_s;
        out.measured_age_s = s.now_s - s.measured_time_s;
    }
    out.measurements = s.measurements;
    otf::drivers::write_xyz(out.acked_xyz_um, s.acked_um);
    out.acked_time_s = s.acked_time_s;
    out.command_age_s = s.command_age_s;
    out.busy = s.busy ? 1 : 0;
    out.now_s = s.now_s;
    return out;
}

}  // namespace

extern "C" {

OTF_API int otf_stage_options_init(otf_stage_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(options_name, otf::capi::require("opts", opts), struct_size, option_defaults(),
                           option_fields());
    });
}

OTF_API int otf_stage_open(otf_stage** out, const char* uri, const otf_stage_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        otf::capi::require("uri", uri);
        *out = new otf_stage(uri, read_stage_options(opts));
    });
}

OTF_API void otf_stage_free(otf_stage* stage) { delete stage; }

OTF_API int otf_stage_travel(double* out_min_max_xyz_um, size_t out_capacity,
                             const otf_stage* stage) {
    return otf::capi::guard(__func__, otf::capi::error_of(stage), [&] {
        otf::capi::require("stage", stage);
        double* out = otf::drivers::require_points("out_min_max_xyz_um", out_min_max_xyz_um,
                                                   out_capacity, 2);
        const otf::drivers::Travel& travel = stage->stage.travel();
        otf::drivers::write_xyz(out, travel.min_um);
        otf::drivers::write_xyz(out + 3, travel.max_um);
    });
}

OTF_API int otf_stage_move(double* out_sent_xyz_um, size_t out_capacity,
                           int32_t* out_clamped_axes, otf_stage* stage,
                           const double* target_xyz_um) {
    return otf::capi::guard(__func__, otf::capi::error_of(stage), [&] {
        otf::capi::require("stage", stage);
        const otf::drivers::Xyz target =
            otf::drivers::read_xyz(otf::capi::require("target_xyz_um", target_xyz_um));
        if (out_sent_xyz_um != nullptr || out_capacity != 0)
            otf::drivers::require_points("out_sent_xyz_um", out_sent_xyz_um, out_capacity, 1);
        const otf::drivers::MoveResult result = stage->stage.move(target);
        if (out_sent_xyz_um != nullptr) otf::drivers::write_xyz(out_sent_xyz_um, result.sent_um);
        if (out_clamped_axes != nullptr) *out_clamped_axes = result.clamped_axes;
    });
}

OTF_API int otf_stage_position(double* out_xyz_um, size_t out_capacity, otf_stage* stage) {
    return otf::capi::guard(__func__, otf::capi::error_of(stage), [&] {
        otf::capi::require("stage", stage);
        double* out = otf::drivers::require_points("out_xyz_um", out_xyz_um, out_capacity, 1);
        otf::drivers::write_xyz(out, stage->stage.position());
    });
}

OTF_API int otf_stage_last_good_position(double* out_xyz_um, size_t out_capacity,
                                         const otf_stage* stage) {
    return otf::capi::guard(__func__, otf::capi::error_of(stage), [&] {
        otf::capi::require("stage", stage);
        double* out = otf::drivers::require_points("out_xyz_um", out_xyz_um, out_capacity, 1);
        otf::drivers::write_xyz(out, stage->stage.last_good_position());
    });
}

OTF_API int otf_stage_fault(int32_t* out_status, const otf_stage* stage) {
    return otf::capi::guard(__func__, otf::capi::error_of(stage), [&] {
        otf::capi::require("out_status", out_status);
        *out_status = otf::capi::require("stage", stage)->stage.fault();
    });
}

OTF_API int otf_stage_stream_start(otf_stage* stage) {
    return otf::capi::guard(__func__, otf::capi::error_of(stage), [&] {
        otf::capi::require("stage", stage)->stage.stream_start();
    });
}

OTF_API int otf_stage_stream_target(otf_stage* stage, const double* target_xyz_um) {
    return otf::capi::guard(__func__, otf::capi::error_of(stage), [&] {
        otf::capi::require("stage", stage);
        stage->stage.stream_target(
            otf::drivers::read_xyz(otf::capi::require("target_xyz_um", target_xyz_um)));
    });
}

OTF_API int otf_stage_stream_stats(uint64_t* out_targets, uint64_t* out_moves,
                                   uint64_t* out_superseded, const otf_stage* stage) {
    return otf::capi::guard(__func__, otf::capi::error_of(stage), [&] {
        const otf::drivers::StreamStats stats =
            otf::capi::require("stage", stage)->stage.stream_stats();
        if (out_targets != nullptr) *out_targets = stats.targets;
        if (out_moves != nullptr) *out_moves = stats.moves;
        if (out_superseded != nullptr) *out_superseded = stats.superseded;
    });
}

OTF_API int otf_stage_stream_status_get(otf_stage_stream_status* out_status, const otf_stage* stage) {
    return otf::capi::guard(__func__, otf::capi::error_of(stage), [&] {
        otf::capi::require("out_status", out_status);
        otf::check_struct_size("otf_stage_stream_status", out_status->struct_size, status_fields());
        const otf_stage_stream_status out = stream_status_of(otf::capi::require("stage", stage));
        otf::write_options("otf_stage_stream_status", out_status, out_status->struct_size, out, status_fields());
    });
}

OTF_API int otf_stage_stream_status_flat(double* out_values, size_t out_capacity, const otf_stage* stage) {
    return otf::capi::guard(__func__, otf::capi::error_of(stage), [&] {
        otf::capi::require("stage", stage);
        otf::drivers::require_flat(out_values, out_capacity, OTF_STAGE_STATUS_FLAT_COUNT,
                                   "OTF_STAGE_STATUS_FLAT_COUNT");
        const otf_stage_stream_status s = stream_status_of(stage);
        const double values[OTF_STAGE_STATUS_FLAT_COUNT] = {
            static_cast<double>(s.measured), s.measured_xyz_um[0], s.measured_xyz_um[1], s.measured_xyz_um[2],
            s.measured_time_s, s.measured_age_s, static_cast<double>(s.measurements), s.acked_xyz_um[0],
            s.acked_xyz_um[1], s.acked_xyz_um[2], s.acked_time_s, s.command_age_s, static_cast<double>(s.busy),
            s.now_s};
        std::copy(values, values + OTF_STAGE_STATUS_FLAT_COUNT, out_values);
    });
}

OTF_API int otf_stage_stream_stop(otf_stage* stage) {
    return otf::capi::guard(__func__, otf::capi::error_of(stage), [&] {
        otf::capi::require("stage", stage)->stage.stream_stop();
    });
}

OTF_API int otf_stage_last_error_copy(char* buf, size_t buf_len, const otf_stage* stage) {
    if (stage == nullptr) return OTF_E_NULL;
    return stage->error.copy_to(buf, buf_len);
}

OTF_API int otf_stage_device_info_copy(char* buf, size_t buf_len, const otf_stage* stage) {
    if (stage == nullptr) return OTF_E_NULL;
    return otf::drivers::copy_text(buf, buf_len,
                                   otf::drivers::device_info_text(stage->stage.device_info()));
}

}  // extern "C"
