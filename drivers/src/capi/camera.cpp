// C entry points of otforce/camera.h.
#include <algorithm>

#include "camera/camera.hpp"
#include "capi/guard.hpp"
#include "capi/device_args.hpp"
#include "otforce/camera.h"
#include "otforce/vision.h"

struct otf_camera {
    otf_camera(const char* uri, double timeout_s) : camera(uri, timeout_s) {}
    otf::drivers::Camera camera;
    otf::HandleError error;
};

namespace {

constexpr const char* options_name = "otf_camera_options";

constexpr double default_timeout_s = 2.0;

}  // namespace

extern "C" {

OTF_API int otf_camera_options_init(otf_camera_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::drivers::init_timeout_options(options_name, opts, struct_size, default_timeout_s);
    });
}

OTF_API int otf_camera_open(otf_camera** out, const char* uri, const otf_camera_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        otf::capi::require("uri", uri);
        *out = new otf_camera(uri, otf::drivers::read_timeout(options_name, opts, default_timeout_s));
    });
}

OTF_API void otf_camera_free(otf_camera* camera) { delete camera; }

OTF_API int otf_camera_frame_size(int32_t* out_width, int32_t* out_height,
                                  const otf_camera* camera) {
    return otf::capi::guard(__func__, otf::capi::error_of(camera), [&] {
        otf::capi::require("camera", camera);
        otf::capi::require("out_width", out_width);
        otf::capi::require("out_height", out_height);
        *out_width = camera->camera.width();
        *out_height = camera->camera.height();
    });
}

namespace {

// The frame size in bytes at pixel_format, checked against the caller's capacity.
void require_frame_capacity(const otf_camera* camera, size_t out_capacity, int32_t pixel_format) {
    const size_t needed = static_cast<size_t>(camera->camera.width()) * static_cast<size_t>(camera->camera.height()) *
                          (pixel_format == OTF_PIXEL_GRAY16 ? 2 : 1);
    if (out_capacity < needed)
        throw otf::Error(OTF_E_CAPACITY, "out_capacity is " + std::to_string(out_capacity) +
                                             " bytes; a frame needs " + std::to_string(needed));
}

const std::array<otf::FieldSpan, 9>& frame_fields() {
    static const std::array<otf::FieldSpan, 9> fields = {
        OTF_FIELD(otf_camera_frame, struct_size),     OTF_FIELD(otf_camera_frame, timing),
        OTF_FIELD(otf_camera_frame, exposure_time_s), OTF_FIELD(otf_camera_frame, exposure_s),
        OTF_FIELD(otf_camera_frame, source_time_s),   OTF_FIELD(otf_camera_frame, index),
        OTF_FIELD(otf_camera_frame, dropped),         OTF_FIELD(otf_camera_frame, origin_x_px),
        OTF_FIELD(otf_camera_frame, origin_y_px)};
    return fields;
}

}  // namespace

OTF_API int otf_camera_grab(uint8_t* out_pixels, size_t out_capacity, double* out_time_s,
                            otf_camera* camera) {
    return otf::capi::guard(__func__, otf::capi::error_of(camera), [&] {
        otf::capi::require("camera", camera);
        otf::capi::require("out_pixels", out_pixels);
        require_frame_capacity(camera, out_capacity, OTF_PIXEL_GRAY8);
        const otf_camera_frame frame = camera->camera.grab(out_pixels, OTF_PIXEL_GRAY8);
        if (out_time_s != nullptr) *out_time_s = frame.source_time_s;
    });
}

OTF_API int otf_camera_grab_frame(void* out_pixels, size_t out_capacity, int32_t pixel_format,
                                  otf_camera_frame* out_frame, otf_camera* camera) {
    return otf::capi::guard(__func__, otf::capi::error_of(camera), [&] {
        otf::capi::require("camera", camera);
        otf::capi::require("out_pixels", out_pixels);
        if (out_frame != nullptr) otf::check_struct_size("otf_camera_frame", out_frame->struct_size, frame_fields());
        require_frame_capacity(camera, out_capacity, pixel_format);
        const otf_camera_frame frame = camera->camera.grab(out_pixels, pixel_format);
        if (out_frame != nullptr)
            otf::write_options("otf_camera_frame", out_frame, out_frame->struct_size, frame, frame_fields());
    });
}

}  // extern "C"

namespace {

// The flat grabs: pixel_count pixels of pixel_format, the frame's facts as doubles.
int grab_flat(const char* function, void* out_pixels, size_t pixel_count, int32_t pixel_format,
              double* out_values, size_t out_capacity, otf_camera* camera) {
    return otf::capi::guard(function, otf::capi::error_of(camera), [&] {
        otf::capi::require("camera", camera);
        otf::capi::require("out_pixels", out_pixels);
        otf::drivers::require_flat(out_values, out_capacity, OTF_CAMERA_FRAME_FLAT_COUNT,
                                   "OTF_CAMERA_FRAME_FLAT_COUNT");
        const size_t width = static_cast<size_t>(camera->camera.width());
        const size_t height = static_cast<size_t>(camera->camera.height());
        if (pixel_count < width * height)
            throw otf::Error(OTF_E_CAPACITY, "pixel_count is " + std::to_string(pixel_count) + "; a frame of " +
                                                 std::to_string(width) + " x " + std::to_string(height) + " needs " +
                                                 std::to_string(width * height) + " pixels");
        const otf_camera_frame f = camera->camera.grab(out_pixels, pixel_format);
        const double values[OTF_CAMERA_FRAME_FLAT_COUNT] = {
            f.exposure_time_s,           f.exposure_s,
            f.source_time_s,             static_cast<double>(f.index),
            static_cast<double>(f.dropped), static_cast<double>(f.timing),
            static_cast<double>(f.origin_x_px), static_cast<double>(f.origin_y_px)};
        std::copy(values, values + OTF_CAMERA_FRAME_FLAT_COUNT, out_values);
    });
}

}  // namespace

extern "C" {

OTF_API int otf_camera_grab_frame_gray8(uint8_t* out_pixels, size_t pixel_count, double* out_values,
                                        size_t out_capacity, otf_camera* camera) {
    return grab_flat(__func__, out_pixels, pixel_count, OTF_PIXEL_GRAY8, out_values, out_capacity, camera);
}

OTF_API int otf_camera_grab_frame_gray16(uint16_t* out_pixels, size_t pixel_count, double* out_values,
                                         size_t out_capacity, otf_camera* camera) {
    return grab_flat(__func__, out_pixels, pixel_count, OTF_PIXEL_GRAY16, out_values, out_capacity, camera);
}

OTF_API int otf_camera_pixel_format(int32_t* out_format, const otf_camera* camera) {
    return otf::capi::guard(__func__, otf::capi::error_of(camera), [&] {
        otf::capi::require("out_format", out_format);
        *out_format = otf::capi::require("camera", camera)->camera.pixel_format();
    });
}

OTF_API int otf_camera_fault(int32_t* out_status, const otf_camera* camera) {
    return otf::capi::guard(__func__, otf::capi::error_of(camera), [&] {
        otf::capi::require("out_status", out_status);
        *out_status = otf::capi::require("camera", camera)->camera.fault();
    });
}

OTF_API int otf_camera_last_error_copy(char* buf, size_t buf_len, const otf_camera* camera) {
    if (camera == nullptr) return OTF_E_NULL;
    return camera->error.copy_to(buf, buf_len);
}

}  // extern "C"
