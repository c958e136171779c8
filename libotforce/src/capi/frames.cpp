// C entry points of otforce/frames.h.
#include <cstdint>

#include "capi/guard.hpp"
#include "capi/handles.hpp"
#include "frames/frames.hpp"
#include "otforce/frames.h"

struct otf_frames {
    explicit otf_frames(const otf_frames_options& options) : frames(options) {}
    otf::Frames frames;
    otf::HandleError error;
};

namespace {

constexpr const char* options_name = "otf_frames_options";

}  // namespace

const otf::Frames& otf::capi::frames_of(const otf_frames* frames) { return frames->frames; }

extern "C" {

OTF_API int otf_frames_options_init(otf_frames_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(options_name, otf::capi::require("opts", opts), struct_size,
                           otf::Frames::defaults(), otf::Frames::fields());
    });
}

OTF_API int otf_frames_new(otf_frames** out, const otf_frames_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        const otf_frames_options options = otf::read_options(
            options_name, opts, otf::Frames::defaults(), otf::Frames::fields());
        *out = new otf_frames(options);
    });
}

OTF_API void otf_frames_free(otf_frames* frames) { delete frames; }

OTF_API int otf_frames_get_options(otf_frames_options* opts, const otf_frames* frames) {
    return otf::capi::guard(__func__, otf::capi::error_of(frames), [&] {
        otf::capi::require("frames", frames);
        otf::capi::require("opts", opts);
        otf::write_options(options_name, opts, opts->struct_size, frames->frames.options(),
                           otf::Frames::fields());
    });
}

OTF_API int otf_frames_scale(double* out_scale, const otf_frames* frames, int from_frame,
                             int to_frame) {
    return otf::capi::guard(__func__, otf::capi::error_of(frames), [&] {
        otf::capi::require("out_scale", out_scale);
        otf::capi::require("frames", frames);
        *out_scale = frames->frames.scale(otf::Frames::frame_from_int("from_frame", from_frame),
                                          otf::Frames::frame_from_int("to_frame", to_frame));
    });
}

OTF_API int otf_frames_convert(double* out_xyz, size_t out_capacity, const otf_frames* frames,
                               int from_frame, int to_frame, const double* xyz, size_t count) {
    return otf::capi::guard(__func__, otf::capi::error_of(frames), [&] {
        otf::capi::require("frames", frames);
        const otf_frame from = otf::Frames::frame_from_int("from_frame", from_frame);
        const otf_frame to = otf::Frames::frame_from_int("to_frame", to_frame);
        if (count == 0) return;
        otf::capi::require("out_xyz", out_xyz);
        otf::capi::require("xyz", xyz);
        if (count > static_cast<size_t>(PTRDIFF_MAX) / (3 * sizeof(double)))
            throw otf::Error(OTF_E_INVALID_ARG, "count " + std::to_string(count) +
                                                    " is larger than any array can be");
        if (out_capacity < count)
            throw otf::Error(OTF_E_CAPACITY, "out_capacity is " + std::to_string(out_capacity) +
                                                 " points; " + std::to_string(count) +
                                                 " are needed");
        frames->frames.convert(out_xyz, xyz, count, from, to);
    });
}

OTF_API int otf_frames_display_force(double* out_force_N, const otf_frames* frames,
                                     double particle_force_pN) {
    return otf::capi::guard(__func__, otf::capi::error_of(frames), [&] {
        otf::capi::require("out_force_N", out_force_N);
        *out_force_N = otf::capi::require("frames", frames)->frames.display_force_N(particle_force_pN);
    });
}

OTF_API int otf_frames_particle_force(double* out_force_pN, const otf_frames* frames,
                                      double display_force_N) {
    return otf::capi::guard(__func__, otf::capi::error_of(frames), [&] {
        otf::capi::require("out_force_pN", out_force_pN);
        *out_force_pN = otf::capi::require("frames", frames)->frames.particle_force_pN(display_force_N);
    });
}

OTF_API int otf_frames_last_error_copy(char* buf, size_t buf_len, const otf_frames* frames) {
    if (frames == nullptr) return OTF_E_NULL;
    return frames->error.copy_to(buf, buf_len);
}

}  // extern "C"
