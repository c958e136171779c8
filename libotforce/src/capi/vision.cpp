// C entry points of otforce/vision.h.
#include <cstdint>

#include "capi/guard.hpp"
#include "capi/records.hpp"
#include "otforce/vision.h"
#include "vision/detect.hpp"
#include "vision/render.hpp"
#include "vision/track.hpp"

struct otf_vision {
    explicit otf_vision(const otf_vision_options& options) : detector(options) {}
    otf::vision::Detector detector;
    otf::HandleError error;
};

struct otf_tracker {
    explicit otf_tracker(const otf_tracker_options& options) : tracker(options) {}
    otf::vision::Tracker tracker;
    otf::HandleError error;
};

namespace {

using otf::vision::Detector;
using otf::vision::Tracker;

constexpr const char* vision_options_name = "otf_vision_options";
constexpr const char* roi_name = "otf_vision_roi";
constexpr const char* render_options_name = "otf_render_options";
constexpr const char* tracker_options_name = "otf_tracker_options";
constexpr const char* sphere_name = "otf_sphere";
constexpr const char* track_name = "otf_track";

otf::vision::FrameView frame_of(const void* pixels, int32_t width, int32_t height,
                                size_t stride_bytes, int32_t pixel_format) {
    return {pixels, width, height, stride_bytes, pixel_format};
}

otf_sphere empty_sphere() {
    otf_sphere s{};
    s.struct_size = sizeof s;
    return s;
}

// A caller's sphere records; count 0 needs no array.
std::vector<otf_sphere> spheres_in(const otf_sphere* spheres, size_t count, uint32_t sphere_size) {
    if (count == 0) return {};
    otf::capi::require("spheres", spheres);
    return otf::capi::read_records(sphere_name, spheres, count, sphere_size, empty_sphere(),
                                   Detector::sphere_fields());
}

}  // namespace

extern "C" {

OTF_API int otf_vision_options_init(otf_vision_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(vision_options_name, otf::capi::require("opts", opts), struct_size,
                           Detector::defaults(), Detector::fields());
    });
}

OTF_API int otf_vision_new(otf_vision** out, const otf_vision_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        *out = new otf_vision(otf::read_options(vision_options_name, opts, Detector::defaults(),
                                                Detector::fields()));
    });
}

OTF_API void otf_vision_free(otf_vision* vision) { delete vision; }

OTF_API int otf_vision_get_options(otf_vision_options* opts, const otf_vision* vision) {
    return otf::capi::guard(__func__, otf::capi::error_of(vision), [&] {
        otf::capi::require("vision", vision);
        otf::capi::require("opts", opts);
        otf::write_options(vision_options_name, opts, opts->struct_size,
                           vision->detector.options(), Detector::fields());
    });
}

OTF_API int otf_vision_detect(size_t* out_count, otf_vision* vision, const void* pixels,
                              int32_t width, int32_t height, size_t stride_bytes,
                              int32_t pixel_format) {
    return otf::capi::guard(__func__, otf::capi::error_of(vision), [&] {
        otf::capi::require("out_count", out_count);
        otf::capi::require("vision", vision);
        *out_count = vision->detector.detect(
            frame_of(pixels, width, height, stride_bytes, pixel_format));
    });
}

OTF_API int otf_vision_roi_init(otf_vision_roi* roi, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(roi_name, otf::capi::require("roi", roi), struct_size, Detector::roi_defaults(),
                           Detector::roi_fields());
    });
}

OTF_API int otf_vision_detect_roi(size_t* out_count, otf_vision* vision, const void* pixels,
                                  int32_t width, int32_t height, size_t stride_bytes,
                                  int32_t pixel_format, const otf_vision_roi* roi) {
    return otf::capi::guard(__func__, otf::capi::error_of(vision), [&] {
        otf::capi::require("out_count", out_count);
        otf::capi::require("vision", vision);
        *out_count = vision->detector.detect_roi(
            frame_of(pixels, width, height, stride_bytes, pixel_format),
            otf::read_options(roi_name, roi, Detector::roi_defaults(), Detector::roi_fields()));
    });
}

OTF_API int otf_vision_classify(otf_vision* vision, const void* pixels, int32_t width,
                                int32_t height, size_t stride_bytes, int32_t pixel_format) {
    return otf::capi::guard(__func__, otf::capi::error_of(vision), [&] {
        otf::capi::require("vision", vision);
        vision->detector.classify_fluorescence(
            frame_of(pixels, width, height, stride_bytes, pixel_format));
    });
}

OTF_API int otf_vision_spheres(otf_sphere* out, size_t out_capacity, const otf_vision* vision,
                               uint32_t sphere_size) {
    return otf::capi::guard(__func__, otf::capi::error_of(vision), [&] {
        otf::capi::require("vision", vision);
        const std::vector<otf_sphere>& spheres = vision->detector.spheres();
        if (spheres.empty()) return;
        otf::capi::require("out", out);
        otf::capi::write_records(sphere_name, out, out_capacity, sphere_size, spheres,
                                 Detector::sphere_fields());
    });
}

OTF_API int otf_vision_last_error_copy(char* buf, size_t buf_len, const otf_vision* vision) {
    if (vision == nullptr) return OTF_E_NULL;
    return vision->error.copy_to(buf, buf_len);
}

OTF_API int otf_render_options_init(otf_render_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(render_options_name, otf::capi::require("opts", opts), struct_size,
                           otf::vision::render_defaults(), otf::vision::render_fields());
    });
}

OTF_API int otf_vision_render(void* out_pixels, size_t out_capacity_bytes, int32_t width,
                              int32_t height, size_t stride_bytes,
                              const otf_render_options* opts, const otf_sphere* spheres,
                              size_t count, uint32_t sphere_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        const otf_render_options options =
            otf::read_options(render_options_name, opts, otf::vision::render_defaults(),
                              otf::vision::render_fields());
        const otf::vision::FrameView frame =
            frame_of(otf::capi::require("out_pixels", out_pixels), width, height, stride_bytes,
                     options.pixel_format);
        otf::vision::check_frame(frame);
        if (out_capacity_bytes < otf::vision::frame_bytes(frame))
            throw otf::Error(OTF_E_CAPACITY,
                             "out_capacity_bytes is " + std::to_string(out_capacity_bytes) +
                                 "; the frame needs " +
                                 std::to_string(otf::vision::frame_bytes(frame)));
        std::vector<otf::vision::SceneSphere> scene;
        for (const otf_sphere& s : spheres_in(spheres, count, sphere_size))
            scene.push_back({s.x_px, s.y_px, s.radius_px, s.kind});
        otf::vision::render(frame, options, scene);
    });
}

OTF_API int otf_tracker_options_init(otf_tracker_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(tracker_options_name, otf::capi::require("opts", opts), struct_size,
                           Tracker::defaults(), Tracker::fields());
    });
}

OTF_API int otf_tracker_new(otf_tracker** out, const otf_tracker_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        *out = new otf_tracker(otf::read_options(tracker_options_name, opts, Tracker::defaults(),
                                                 Tracker::fields()));
    });
}

OTF_API void otf_tracker_free(otf_tracker* tracker) { delete tracker; }

OTF_API int otf_tracker_update(size_t* out_track_count, otf_tracker* tracker,
                               const otf_sphere* spheres, size_t count, uint32_t sphere_size,
                               int32_t beam_on, double beam_x_px, double beam_y_px) {
    return otf::capi::guard(__func__, otf::capi::error_of(tracker), [&] {
        otf::capi::require("out_track_count", out_track_count);
        otf::capi::require("tracker", tracker);
        if (beam_on != 0 && beam_on != 1)
            throw otf::Error(OTF_E_INVALID_ARG,
                             "beam_on is " + std::to_string(beam_on) + "; it must be 0 or 1");
        *out_track_count = tracker->tracker.update(spheres_in(spheres, count, sphere_size),
                                                   {beam_on == 1, beam_x_px, beam_y_px});
    });
}

OTF_API int otf_tracker_tracks(otf_track* out, size_t out_capacity, const otf_tracker* tracker,
                               uint32_t track_size) {
    return otf::capi::guard(__func__, otf::capi::error_of(tracker), [&] {
        otf::capi::require("tracker", tracker);
        const std::vector<otf_track>& tracks = tracker->tracker.tracks();
        if (tracks.empty()) return;
        otf::capi::require("out", out);
        otf::capi::write_records(track_name, out, out_capacity, track_size, tracks,
                                 Tracker::track_fields());
    });
}

OTF_API int otf_tracker_trapped_id(int32_t* out_id, const otf_tracker* tracker) {
    return otf::capi::guard(__func__, otf::capi::error_of(tracker), [&] {
        otf::capi::require("out_id", out_id);
        *out_id = otf::capi::require("tracker", tracker)->tracker.trapped_id();
    });
}

OTF_API int otf_tracker_last_error_copy(char* buf, size_t buf_len, const otf_tracker* tracker) {
    if (tracker == nullptr) return OTF_E_NULL;
    return tracker->error.copy_to(buf, buf_len);
}

}  // extern "C"
