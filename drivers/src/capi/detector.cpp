// C entry points of otforce/detector.h.
#include <algorithm>
#include <cmath>

#include "capi/device_args.hpp"
#include "capi/guard.hpp"
#include "detector/detector.hpp"
#include "otforce/detector.h"

struct otf_detector {
    otf_detector(const char* uri, double timeout_s, const otf::drivers::DetectorGeometry& geometry)
        : detector(uri, timeout_s, geometry) {}
    otf::drivers::Detector detector;
    otf::HandleError error;
};

namespace {

constexpr const char* options_name = "otf_detector_options";

constexpr double default_timeout_s = 0.5;

const std::array<otf::FieldSpan, 11>& sample_fields() {
    static const std::array<otf::FieldSpan, 11> fields = {
        OTF_FIELD(otf_detector_sample, struct_size), OTF_FIELD(otf_detector_sample, channel_count),
        OTF_FIELD(otf_detector_sample, time_s),      OTF_FIELD(otf_detector_sample, index),
        OTF_FIELD(otf_detector_sample, skipped),     OTF_FIELD(otf_detector_sample, saturated),
        OTF_FIELD(otf_detector_sample, reserved0),   OTF_FIELD(otf_detector_sample, undetected),
        OTF_FIELD(otf_detector_sample, dropped),     OTF_FIELD(otf_detector_sample, detect_s),
        OTF_FIELD(otf_detector_sample, latency_s)};
    return fields;
}

const std::array<otf::FieldSpan, 4>& options_fields() {
    static const std::array<otf::FieldSpan, 4> fields = {
        OTF_FIELD(otf_detector_options, struct_size), OTF_FIELD(otf_detector_options, timeout_s),
        OTF_FIELD(otf_detector_options, beam_camera_um), OTF_FIELD(otf_detector_options, pixel_size_um)};
    return fields;
}

// No geometry: a sim: camera's world's (otforce/detector.h, roi+).
otf_detector_options default_options() {
    otf_detector_options o{};
    o.struct_size = sizeof o;
    o.timeout_s = default_timeout_s;
    o.beam_camera_um[0] = o.beam_camera_um[1] = o.beam_camera_um[2] = NAN;
    o.pixel_size_um = NAN;
    return o;
}

const otf::drivers::DetectorChannel& channel_of(const otf_detector* detector, int32_t channel) {
    const auto& channels = otf::capi::require("detector", detector)->detector.channels();
    if (channel < 0 || static_cast<std::size_t>(channel) >= channels.size())
        throw otf::Error(OTF_E_INVALID_ARG, "channel " + std::to_string(channel) + " does not exist; the detector has " +
                                                std::to_string(channels.size()));
    return channels[static_cast<std::size_t>(channel)];
}

}  // namespace

extern "C" {

OTF_API int otf_detector_options_init(otf_detector_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("opts", opts);
        otf::write_options(options_name, opts, struct_size, default_options(), options_fields());
    });
}

OTF_API int otf_detector_open(otf_detector** out, const char* uri, const otf_detector_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        otf::capi::require("uri", uri);
        const otf_detector_options o = otf::read_options(options_name, opts, default_options(), options_fields());
        otf::drivers::DetectorGeometry geometry{{o.beam_camera_um[0], o.beam_camera_um[1], o.beam_camera_um[2]},
                                                o.pixel_size_um};
        *out = new otf_detector(uri, otf::drivers::require_timeout(o.timeout_s), geometry);
    });
}

OTF_API void otf_detector_free(otf_detector* detector) { delete detector; }

OTF_API int otf_detector_unit(int32_t* out_unit, const otf_detector* detector) {
    return otf::capi::guard(__func__, otf::capi::error_of(detector), [&] {
        otf::capi::require("out_unit", out_unit);
        *out_unit = otf::capi::require("detector", detector)->detector.unit();
    });
}

OTF_API int otf_detector_channel_count(int32_t* out_count, const otf_detector* detector) {
    return otf::capi::guard(__func__, otf::capi::error_of(detector), [&] {
        otf::capi::require("out_count", out_count);
        *out_count = static_cast<int32_t>(otf::capi::require("detector", detector)->detector.channels().size());
    });
}

OTF_API int otf_detector_channel_name_copy(char* buf, size_t buf_len, const otf_detector* detector,
                                           int32_t channel) {
    int length = 0;
    const int status = otf::capi::guard(__func__, otf::capi::error_of(detector), [&] {
        length = otf::drivers::copy_text(buf, buf_len, channel_of(detector, channel).name);
    });
    return status == OTF_OK ? length : status;
}

OTF_API int otf_detector_channel_range(double* out_min_V, double* out_max_V, const otf_detector* detector,
                                       int32_t channel) {
    return otf::capi::guard(__func__, otf::capi::error_of(detector), [&] {
        otf::capi::require("out_min_V", out_min_V);
        otf::capi::require("out_max_V", out_max_V);
        const otf::drivers::DetectorChannel& c = channel_of(detector, channel);
        *out_min_V = c.min_V;
        *out_max_V = c.max_V;
    });
}

}  // extern "C"

namespace {

// The newest sample into out_volts, and what is known about it.
otf_detector_sample read_sample(double* out_volts, size_t out_capacity, otf_detector* detector) {
    const std::size_t count = detector->detector.channels().size();
    if (out_capacity < count)
        throw otf::Error(OTF_E_CAPACITY, "out_volts holds " + std::to_string(out_capacity) + " values; the detector has " +
                                             std::to_string(count) + " channels");
    const otf::drivers::DetectorReading r = detector->detector.read();
    for (std::size_t c = 0; c < count; ++c) out_volts[c] = r.sample.volts[c];
    otf_detector_sample info{};
    info.struct_size = sizeof info;
    info.channel_count = static_cast<int32_t>(count);
    info.time_s = r.sample.time_s;
    info.index = r.sample.index;
    info.skipped = r.skipped;
    info.saturated = r.sample.saturated;
    info.undetected = r.sample.undetected;
    info.dropped = r.sample.dropped;
    info.detect_s = r.sample.detect_s;
    info.latency_s = r.sample.latency_s;
    return info;
}

}  // namespace

extern "C" {

OTF_API int otf_detector_read(double* out_volts, size_t out_capacity, otf_detector_sample* out_sample,
                              otf_detector* detector) {
    return otf::capi::guard(__func__, otf::capi::error_of(detector), [&] {
        otf::capi::require("detector", detector);
        otf::capi::require("out_volts", out_volts);
        if (out_sample != nullptr)
            otf::check_struct_size("otf_detector_sample", out_sample->struct_size, sample_fields());
        const otf_detector_sample info = read_sample(out_volts, out_capacity, detector);
        if (out_sample != nullptr)
            otf::write_options("otf_detector_sample", out_sample, out_sample->struct_size, info, sample_fields());
    });
}

OTF_API int otf_detector_read_flat(double* out_volts, size_t volts_capacity, double* out_values,
                                   size_t out_capacity, otf_detector* detector) {
    return otf::capi::guard(__func__, otf::capi::error_of(detector), [&] {
        otf::capi::require("detector", detector);
        otf::capi::require("out_volts", out_volts);
        otf::drivers::require_flat(out_values, out_capacity, OTF_DETECTOR_SAMPLE_FLAT_COUNT,
                                   "OTF_DETECTOR_SAMPLE_FLAT_COUNT");
        const otf_detector_sample info = read_sample(out_volts, volts_capacity, detector);
        const double values[OTF_DETECTOR_SAMPLE_FLAT_COUNT] = {
            static_cast<double>(info.channel_count), info.time_s, static_cast<double>(info.index),
            static_cast<double>(info.skipped), static_cast<double>(info.saturated),
            static_cast<double>(info.undetected), static_cast<double>(info.dropped), info.detect_s,
            info.latency_s};
        std::copy(values, values + OTF_DETECTOR_SAMPLE_FLAT_COUNT, out_values);
    });
}

OTF_API int otf_detector_offset_um(double* out_offset_um, size_t out_capacity, const double* volts,
                                   const double* zero_V, const double* rd_um_per_V, size_t count) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out_offset_um", out_offset_um);
        otf::capi::require("volts", volts);
        otf::capi::require("rd_um_per_V", rd_um_per_V);
        if (count == 0 || count > OTF_DETECTOR_MAX_CHANNELS)
            throw otf::Error(OTF_E_INVALID_ARG, "count is " + std::to_string(count) + "; it must be 1 to " +
                                                    std::to_string(OTF_DETECTOR_MAX_CHANNELS));
        if (out_capacity < count)
            throw otf::Error(OTF_E_CAPACITY, "out_offset_um holds " + std::to_string(out_capacity) + " values; " +
                                                 std::to_string(count) + " are needed");
        double offset[OTF_DETECTOR_MAX_CHANNELS];
        for (std::size_t i = 0; i < count; ++i) {
            const double zero = zero_V != nullptr ? zero_V[i] : 0.0;
            const std::string at = "[" + std::to_string(i) + "]";
            if (!std::isfinite(volts[i])) throw otf::Error(OTF_E_INVALID_ARG, "volts" + at + " is not finite");
            if (!std::isfinite(zero)) throw otf::Error(OTF_E_INVALID_ARG, "zero_V" + at + " is not finite");
            if (!std::isfinite(rd_um_per_V[i]) || rd_um_per_V[i] == 0)
                throw otf::Error(OTF_E_INVALID_ARG, "rd_um_per_V" + at + " must be finite and not zero");
            // physics.md section 6: x = Rd V, V measured from the trap centre's volts.
            offset[i] = rd_um_per_V[i] * (volts[i] - zero);
            if (!std::isfinite(offset[i]))
                throw otf::Error(OTF_E_DOMAIN, "the offset" + at + " overflows");
        }
        for (std::size_t i = 0; i < count; ++i) out_offset_um[i] = offset[i];
    });
}

OTF_API int otf_detector_fault(int32_t* out_status, const otf_detector* detector) {
    return otf::capi::guard(__func__, otf::capi::error_of(detector), [&] {
        otf::capi::require("out_status", out_status);
        *out_status = otf::capi::require("detector", detector)->detector.fault();
    });
}

OTF_API int otf_detector_last_error_copy(char* buf, size_t buf_len, const otf_detector* detector) {
    if (detector == nullptr) return OTF_E_NULL;
    return detector->error.copy_to(buf, buf_len);
}

OTF_API int otf_detector_device_info_copy(char* buf, size_t buf_len, const otf_detector* detector) {
    if (detector == nullptr) return OTF_E_NULL;
    return otf::drivers::copy_text(buf, buf_len, otf::drivers::device_info_text(detector->detector.device_info()));
}

}  // extern "C"
