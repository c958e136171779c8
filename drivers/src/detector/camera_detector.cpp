// roi+CAMERA: a camera's region of interest around the beam as the bead's position
// detector (otforce/detector.h). Each frame's one bead is found by the vision library's
// single-sphere ROI detection and its centre becomes the offset from the beam in um, with
// the rig's geometry (physics.md section 2: a camera pixel is pixel_size_um in the sample;
// the beam sits at beam_camera_um in the camera frame, and an offset is the same in the
// camera and sample frames, which differ by the stage's translation only).
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "camera/camera.hpp"
#include "clock.hpp"
#include "core/error.hpp"
#include "detector/backend.hpp"
#include "otforce/vision.h"
#include "sim/rig.hpp"
#include "uri/uri.hpp"

namespace otf::drivers {

namespace {

constexpr const char* scheme_prefix = "roi+";
// The open looks for the bead in at most this many frames, then measures the rate over
// this much of the camera's time.
constexpr int max_search_frames = 1000;
constexpr double rate_window_s = 0.1;

// The detector's own keys, taken out of the URI before the rest opens the camera.
struct Split {
    std::string camera_uri;
    double min_rate_hz = 500;
    int region_px = 64;
};

Split split_uri(const std::string& text) {
    Split out;
    std::string rest = text.substr(std::string(scheme_prefix).size());
    const std::size_t question = rest.find('?');
    if (question == std::string::npos) {
        out.camera_uri = rest;
        return out;
    }
    std::string kept;
    std::size_t start = question + 1;
    while (start <= rest.size()) {
        std::size_t end = rest.find('&', start);
        if (end == std::string::npos) end = rest.size();
        const std::string pair = rest.substr(start, end - start);
        if (pair.rfind("min_rate_hz=", 0) == 0) {
            const Uri own(std::string("roi:?") + pair);
            out.min_rate_hz = own.number("min_rate_hz", out.min_rate_hz);
            if (!(out.min_rate_hz >= 1 && out.min_rate_hz <= 20000))
                throw Error(OTF_E_INVALID_ARG, "device URI '" + text + "': min_rate_hz must lie in [1, 20000]");
        } else if (pair.rfind("region_px=", 0) == 0) {
            const double region = Uri(std::string("roi:?") + pair).number("region_px", 64);
            if (!(region >= 16 && region <= 4096 && region == std::floor(region)))
                throw Error(OTF_E_INVALID_ARG, "device URI '" + text + "': region_px must be a whole number in [16, 4096]");
            out.region_px = static_cast<int>(region);
        } else if (!pair.empty()) {
            kept += (kept.empty() ? "" : "&") + pair;
        }
        start = end + 1;
    }
    out.camera_uri = rest.substr(0, question) + (kept.empty() ? "" : "?" + kept);
    return out;
}

// The geometry of the options, else (NaN) a sim: camera's world's.
DetectorGeometry geometry_for(const std::string& uri, const std::string& camera_uri, const DetectorGeometry& given) {
    DetectorGeometry g = given;
    const bool beam_known = std::isfinite(g.beam_camera_um[0]) && std::isfinite(g.beam_camera_um[1]);
    const bool pixel_known = std::isfinite(g.pixel_size_um);
    if (!beam_known || !pixel_known) {
        const Uri camera(camera_uri);
        std::shared_ptr<Rig> world = camera.scheme() == "sim" ? find_world(world_name(camera)) : nullptr;
        if (world == nullptr)
            throw Error(OTF_E_INVALID_ARG, "device URI '" + uri +
                                               "': a camera detector needs the rig's geometry: "
                                               "otf_detector_options.beam_camera_um and pixel_size_um (only a "
                                               "sim: camera knows its world's)");
        if (!beam_known)
            for (int i = 0; i < 3; ++i) g.beam_camera_um[i] = world->options().beam_camera_um[i];
        if (!pixel_known) g.pixel_size_um = world->options().pixel_size_um;
    }
    if (!(g.pixel_size_um > 0 && g.pixel_size_um <= 100))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri + "': pixel_size_um must lie in (0, 100] um");
    if (!(std::fabs(g.beam_camera_um[0]) < 1e6 && std::fabs(g.beam_camera_um[1]) < 1e6))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri + "': beam_camera_um must be finite (within 1 m)");
    return g;
}

// What one grab and detection gave.
struct Found {
    otf_camera_frame frame{};
    bool bead = false;
    double x_um = 0, y_um = 0;
    double detect_s = 0;
};

class CameraDetector : public DetectorBackend {
public:
    // The camera first: a sim: camera makes its world, whose geometry may be the one used.
    CameraDetector(const std::string& uri, const Split& split, const DetectorGeometry& geometry, double timeout_s)
        : camera_(split.camera_uri, timeout_s), geometry_(geometry_for(uri, split.camera_uri, geometry)) {
        const int format = camera_.pixel_format();
        pixels_.resize(static_cast<std::size_t>(camera_.width()) * static_cast<std::size_t>(camera_.height()) *
                       (format == OTF_PIXEL_GRAY16 ? 2 : 1));
        otf_vision_options vo;
        check(otf_vision_options_init(&vo, sizeof vo));
        vo.pixel_size_um = geometry_.pixel_size_um;
        check(otf_vision_new(&vision_, &vo));
        check(otf_vision_roi_init(&roi_, sizeof roi_));
        roi_.single_sphere = 1;
        try {
            open_checks(uri, split.min_rate_hz, split.region_px, timeout_s);
        } catch (...) {
            otf_vision_free(vision_);
            throw;
        }
    }
    ~CameraDetector() override { otf_vision_free(vision_); }

    const std::vector<DetectorChannel>& channels() const override { return channels_; }
    bool polled() const override { return live_; }
    double period_s() const override { return 0; }  // the camera paces the I/O thread
    int unit() const override { return OTF_DETECTOR_UNIT_UM; }
    DeviceInfo device_info() const override { return info_; }

    DetectorSample sample() override {
        take(grab());
        return newest_;
    }

private:
    static void check(int status) {
        if (status != OTF_OK) throw Error(static_cast<otf_status>(status), otf_last_error());
    }

    Found grab() {
        Found f;
        f.frame = camera_.grab(pixels_.data(), camera_.pixel_format());
        detect(&f);
        return f;
    }

    // The bead of the frame in pixels_, if there is one to trust.
    void detect(Found* out) {
        Found& f = *out;
        const double start_s = monotonic_s();
        const int format = camera_.pixel_format();
        const std::size_t stride = static_cast<std::size_t>(camera_.width()) * (format == OTF_PIXEL_GRAY16 ? 2 : 1);
        // A bead last fitted jointly with a neighbour (a touching sphere) is detected afresh,
        // with its neighbours: following it from its last fit would fit it alone, and the
        // neighbour's light would pull its centre (by 0.5 um against an anchor).
        roi_.single_sphere = refit_ ? 0 : 1;
        std::size_t count = 0;
        check(otf_vision_detect_roi(&count, vision_, pixels_.data(), camera_.width(), camera_.height(), stride, format,
                                    &roi_));
        found_.resize(count);
        if (count > 0) check(otf_vision_spheres(found_.data(), count, vision_, sizeof(otf_sphere)));
        const double px = geometry_.pixel_size_um;
        const auto offset_of = [&](const otf_sphere& s) {
            // physics.md section 2: pixels on the sensor times the pixel size, from the beam.
            return std::array<double, 2>{(s.x_px + f.frame.origin_x_px) * px - geometry_.beam_camera_um[0],
                                         (s.y_px + f.frame.origin_y_px) * px - geometry_.beam_camera_um[1]};
        };
        const auto nearest = std::min_element(found_.begin(), found_.end(), [&](const otf_sphere& a, const otf_sphere& b) {
            const std::array<double, 2> da = offset_of(a), db = offset_of(b);
            return std::hypot(da[0], da[1]) < std::hypot(db[0], db[1]);
        });
        refit_ = false;
        if (nearest != found_.end()) {
            const std::array<double, 2> x = offset_of(*nearest);
            refit_ = nearest->neighbours > 0;
            // A cut image's centre is not trusted, and a held bead has the focus inside it.
            const bool held = std::hypot(x[0], x[1]) <= nearest->radius_px * px;
            if ((nearest->flags & OTF_SPHERE_AT_EDGE) == 0 && held && std::isfinite(x[0]) && std::isfinite(x[1])) {
                f.bead = true;
                f.x_um = x[0];
                f.y_um = x[1];
            }
        }
        f.detect_s = monotonic_s() - start_s;
    }

    // The frame into the newest sample: an offset only where it showed the bead.
    void take(const Found& f) {
        newest_.alive_s = live_ ? f.frame.exposure_time_s : 0;
        newest_.dropped = f.frame.dropped;
        if (!f.bead) {
            ++newest_.undetected;
            return;
        }
        newest_.time_s = f.frame.exposure_time_s;
        newest_.index = f.frame.index;
        newest_.count = 2;
        newest_.volts[0] = f.x_um;
        newest_.volts[1] = f.y_um;
        newest_.detect_s = f.detect_s;
        newest_.latency_s = live_ ? std::max(0.0, monotonic_s() - f.frame.exposure_time_s) : 0.0;
    }

    // The beam in the frame, a first frame with the bead, and the rate (otforce/detector.h).
    void open_checks(const std::string& uri, double min_rate_hz, int region_px, double timeout_s) {
        Found f;
        f.frame = camera_.grab(pixels_.data(), camera_.pixel_format());
        live_ = f.frame.timing == OTF_CAMERA_TIMING_DRIVER || f.frame.timing == OTF_CAMERA_TIMING_ARRIVAL;
        if (f.frame.timing == OTF_CAMERA_TIMING_EXACT) {
            const std::shared_ptr<Rig> world = find_world(world_name(Uri(camera_uri_of(uri))));
            live_ = world != nullptr && !world->options().manual_clock;
        }
        const double px = geometry_.pixel_size_um;
        const double x0 = (f.frame.origin_x_px - 0.5) * px - geometry_.beam_camera_um[0];
        const double y0 = (f.frame.origin_y_px - 0.5) * px - geometry_.beam_camera_um[1];
        const double x1 = x0 + camera_.width() * px, y1 = y0 + camera_.height() * px;
        if (!(x0 < 0 && x1 > 0 && y0 < 0 && y1 > 0))
            throw Error(OTF_E_INVALID_ARG, "device URI '" + uri + "': the beam (" +
                                               Uri::format(geometry_.beam_camera_um[0] / px) + ", " +
                                               Uri::format(geometry_.beam_camera_um[1] / px) +
                                               ") px lies outside the camera's frame (" +
                                               std::to_string(camera_.width()) + " x " +
                                               std::to_string(camera_.height()) + " px at " +
                                               std::to_string(f.frame.origin_x_px) + ", " +
                                               std::to_string(f.frame.origin_y_px) +
                                               "): the region of interest must hold the beam");
        channels_ = {{"x", x0, x1}, {"y", y0, y1}};
        // Detection looks at region_px around the beam, inside the frame: the held bead is
        // the sphere nearest the region's centre, and a full frame costs no more.
        const int beam_x = static_cast<int>(std::lround(geometry_.beam_camera_um[0] / px)) - f.frame.origin_x_px;
        const int beam_y = static_cast<int>(std::lround(geometry_.beam_camera_um[1] / px)) - f.frame.origin_y_px;
        roi_.x = std::clamp(beam_x - region_px / 2, 0, std::max(0, camera_.width() - region_px));
        roi_.y = std::clamp(beam_y - region_px / 2, 0, std::max(0, camera_.height() - region_px));
        roi_.width = std::min(region_px, camera_.width());
        roi_.height = std::min(region_px, camera_.height());
        detect(&f);
        const double first_s = f.frame.exposure_time_s;
        int looked = 1;
        while (!f.bead) {
            // Bounded by the camera's own time, so that a manual world looks as far as a live one.
            if (looked >= max_search_frames || f.frame.exposure_time_s - first_s > timeout_s)
                throw Error(OTF_E_INVALID_ARG, "device URI '" + uri + "': no bead at the beam in " +
                                                   std::to_string(looked) + " frames (" +
                                                   Uri::format(f.frame.exposure_time_s - first_s) +
                                                   " s) of the region of interest (none found, or cut by "
                                                   "its edge, or further than its radius from the beam)");
            f = grab();
            ++looked;
        }
        take(f);
        // The rate: frames with their detection done per second of the camera's own time,
        // over rate_window_s of a live camera; a recording's or a manual world's frames come
        // at their own spacing, which two frames show.
        const double start_s = f.frame.exposure_time_s;
        const std::uint64_t start_index = f.frame.index, start_dropped = f.frame.dropped;
        std::uint64_t got = 0;
        double detect_s = 0;
        while ((live_ ? f.frame.exposure_time_s - start_s < rate_window_s : got < 2) && got < max_search_frames) {
            f = grab();
            take(f);
            ++got;
            detect_s += f.detect_s;
        }
        const double span_s = f.frame.exposure_time_s - start_s;
        const double rate_hz = span_s > 0 ? static_cast<double>(got) / span_s : 0;
        if (!(rate_hz >= min_rate_hz))
            throw Error(OTF_E_INVALID_ARG,
                        "device URI '" + uri + "': the camera gave the detector " + Uri::format(rate_hz) +
                            " frames/s (" + std::to_string(got) + " of frames " + std::to_string(start_index + 1) +
                            "-" + std::to_string(f.frame.index) + ", " +
                            std::to_string(f.frame.dropped - start_dropped) + " dropped; detection " +
                            Uri::format(got ? 1e3 * detect_s / static_cast<double>(got) : 0) +
                            " ms a frame), below min_rate_hz " + Uri::format(min_rate_hz) +
                            ": a smaller region of interest or a faster camera");
        info_ = {{"camera", camera_uri_of(uri)},
                 {"frame_px", std::to_string(camera_.width()) + "x" + std::to_string(camera_.height())},
                 {"origin_px", std::to_string(f.frame.origin_x_px) + "," + std::to_string(f.frame.origin_y_px)},
                 {"beam_camera_um", Uri::format(geometry_.beam_camera_um[0]) + "," +
                                        Uri::format(geometry_.beam_camera_um[1])},
                 {"pixel_size_um", Uri::format(px)},
                 {"region_px", std::to_string(roi_.x) + "," + std::to_string(roi_.y) + "," +
                                   std::to_string(roi_.width) + "," + std::to_string(roi_.height)},
                 {"live", live_ ? "1" : "0"},
                 {"open_rate_hz", Uri::format(rate_hz)},
                 {"open_detect_ms", Uri::format(got ? 1e3 * detect_s / static_cast<double>(got) : 0)}};
    }

    static std::string camera_uri_of(const std::string& uri) { return split_uri(uri).camera_uri; }

    Camera camera_;
    DetectorGeometry geometry_;
    otf_vision* vision_ = nullptr;
    otf_vision_roi roi_{};
    std::vector<unsigned char> pixels_;
    std::vector<otf_sphere> found_;
    bool refit_ = false;  // the last bead had a neighbour: detect the next frame afresh
    std::vector<DetectorChannel> channels_;
    DeviceInfo info_;
    bool live_ = false;
    DetectorSample newest_;
};

}  // namespace

std::unique_ptr<DetectorBackend> open_camera_detector(const std::string& uri, const DetectorGeometry& geometry,
                                                      double timeout_s) {
    return std::make_unique<CameraDetector>(uri, split_uri(uri), geometry, timeout_s);
}

}  // namespace otf::drivers
