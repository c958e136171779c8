// The sim: camera: frames of a simulated world (otforce/sim.h), each the world averaged
// over its exposure (sim/rig.hpp), rendered by the vision library's synthetic camera
// (otforce/vision.h) with new shot and read noise in every frame, at the world's pace.
#include <cmath>
#include <sstream>
#include <vector>

#include "camera/backend.hpp"
#include "clock.hpp"
#include "core/error.hpp"
#include "otforce/vision.h"
#include "sim/rig.hpp"
#include "uri/uri.hpp"

namespace otf::drivers {

namespace {


struct Roi {
    int x = 0, y = 0, width = 0, height = 0;
};

class SimCamera : public CameraBackend {
public:
    SimCamera(std::shared_ptr<Rig> rig, double fps, double exposure_s, const Roi& roi, otf_render_options render,
              double timeout_s)
        : rig_(std::move(rig)), exposure_s_(exposure_s), roi_(roi), render_(render), timeout_s_(timeout_s),
          seed0_(render.seed), slot_(rig_->attach_camera(fps, exposure_s)) {}
    ~SimCamera() override { rig_->detach_camera(slot_); }

    std::optional<FrameFormat> format() const override { return FrameFormat{cv::Size(roi_.width, roi_.height), CV_16U}; }

    Frame next() override {
        const Exposure e = rig_->next_exposure(slot_, last_, monotonic_s() + timeout_s_);
        last_ = e.index;
        const double pixel_um = rig_->options().pixel_size_um;
        std::vector<otf_sphere> drawn =
            otf::sim::camera_view(e.spheres, e.stage_um, pixel_um, Eigen::Vector2d(roi_.x, roi_.y));
        // Only what can reach the region of interest: the renderer's cost grows with each
        // sphere it is given, seen or not.
        const double margin = 9.0 * render_.psf_sigma_px + 2.0;
        std::vector<otf_sphere> seen;
        for (const otf_sphere& s : drawn)
            if (s.x_px > -s.radius_px - margin && s.x_px < roi_.width + s.radius_px + margin &&
                s.y_px > -s.radius_px - margin && s.y_px < roi_.height + s.radius_px + margin)
                seen.push_back(s);
        cv::Mat grey(roi_.height, roi_.width, CV_16UC1);
        render_.seed = seed0_ + e.index;  // the same world, new noise
        const int status = otf_vision_render(grey.data, grey.total() * grey.elemSize(), roi_.width, roi_.height,
                                             grey.step, &render_, seen.data(), seen.size(), sizeof(otf_sphere));
        if (status != OTF_OK) throw Error(static_cast<otf_status>(status), std::string("sim: ") + otf_last_error());
        Frame frame{grey, e.time_s};
        frame.exposure_time_s = e.time_s;
        frame.timing = OTF_CAMERA_TIMING_EXACT;
        frame.exposure_s = exposure_s_;
        frame.index = e.index;
        frame.origin_px = cv::Point(roi_.x, roi_.y);
        return frame;
    }

private:
    std::shared_ptr<Rig> rig_;
    double exposure_s_;
    Roi roi_;
    otf_render_options render_;
    double timeout_s_;
    std::uint64_t seed0_;
    int slot_;
    std::optional<std::uint64_t> last_;
};

Roi parse_roi(const Uri& uri, int sensor_width, int sensor_height) {
    if (!uri.has("roi")) return {0, 0, sensor_width, sensor_height};
    const std::string text = uri.text("roi", "");
    std::istringstream in(text);
    std::vector<long long> v;
    for (std::string item; std::getline(in, item, ',');) {
        if (item.empty() || item.size() > 6 || item.find_first_not_of("0123456789") != std::string::npos) {
            v.clear();
            break;
        }
        v.push_back(std::stoll(item));
    }
    if (v.size() != 4 || v[2] < 1 || v[3] < 1 || v[0] + v[2] > sensor_width || v[1] + v[3] > sensor_height)
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': roi must be X,Y,W,H in whole pixels, "
                                       "within the " + std::to_string(sensor_width) + " x " +
                                       std::to_string(sensor_height) + " px sensor, not '" + text + "'");
    return {static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]), static_cast<int>(v[3])};
}

}  // namespace

// sim:?world=W&fps=F&exposure_s=E&roi=X,Y,W,H&snr=S&seed=N (otforce/camera.h).
std::unique_ptr<CameraBackend> open_sim_camera(const Uri& uri, double timeout_s) {
    uri.allow_keys({"world", "fps", "exposure_s", "roi", "snr", "seed"});
    if (!uri.path().empty())
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() +
                                           "': sim: takes no path; a world's specimen is given with "
                                           "otf_sim_world_new (otforce/sim.h)");
    const double fps = uri.number("fps", 30.0);
    if (!(fps >= 1 && fps <= 1000))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': fps must lie in [1, 1000]");
    const double exposure_s = uri.number("exposure_s", std::min(0.005, 1.0 / fps));
    if (!(exposure_s >= 0 && exposure_s <= 1.0 / fps))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': exposure_s must lie in [0, 1/fps]");
    const double seed = uri.number("seed", 1.0);
    if (!(seed >= 0 && seed < 9007199254740992.0 && seed == std::floor(seed)))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': seed must be a whole number >= 0");
    otf_render_options render;
    if (otf_render_options_init(&render, sizeof render) != OTF_OK) throw Error(OTF_E_INTERNAL, otf_last_error());
    render.pixel_format = OTF_PIXEL_GRAY16;
    render.snr = uri.number("snr", render.snr);
    if (!(render.snr > 0 && render.snr <= 1e4))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': snr must lie in (0, 10 000]");
    render.seed = static_cast<std::uint64_t>(seed);
    // A sensor's gain is fixed: 80 % of full scale for an anchor's plateau with 3 sd of
    // noise on top (the renderer's own rule for its brightest sphere), set from the
    // parameters, not the frame, so that a pixel means the same in every frame.
    const double noise_e = std::sqrt(render.background_e + render.read_noise_e * render.read_noise_e);
    const double anchor_e = render.background_e + render.anchor_brightness * render.snr * noise_e;
    render.gain_adu_per_e = 0.8 * 65535.0 / (anchor_e + 3.0 * std::sqrt(anchor_e) + 3.0 * render.read_noise_e);
    std::shared_ptr<Rig> rig = open_world(uri);
    const Roi roi = parse_roi(uri, rig->options().sensor_width_px, rig->options().sensor_height_px);
    return std::make_unique<SimCamera>(std::move(rig), fps, exposure_s, roi, render, timeout_s);
}

}  // namespace otf::drivers
