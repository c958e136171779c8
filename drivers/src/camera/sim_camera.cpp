// The sim: camera: frames of a scene file rendered by the vision library's synthetic
// camera (otforce/vision.h), with new shot and read noise in every frame.
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "camera/backend.hpp"
#include "core/error.hpp"
#include "otforce/vision.h"
#include "uri/uri.hpp"

namespace otf::drivers {

namespace {

class SimCamera : public CameraBackend {
public:
    SimCamera(int width, int height, otf_render_options options, std::vector<otf_sphere> spheres, double fps)
        : width_(width), height_(height), options_(options), spheres_(std::move(spheres)), fps_(fps) {}

    Frame next() override {
        cv::Mat grey(height_, width_, CV_8UC1);
        options_.seed = seed0_ + frame_;  // the same scene, new noise
        const int status = otf_vision_render(grey.data, grey.total(), width_, height_, grey.step, &options_,
                                             spheres_.data(), spheres_.size(), sizeof(otf_sphere));
        if (status != OTF_OK) throw Error(static_cast<otf_status>(status), std::string("sim: ") + otf_last_error());
        return {grey, static_cast<double>(frame_++) / fps_};
    }

    void seed(std::uint64_t s) { seed0_ = s; }

private:
    int width_, height_;
    otf_render_options options_;
    std::vector<otf_sphere> spheres_;
    double fps_;
    std::uint64_t seed0_ = 1, frame_ = 0;
};

}  // namespace

// sim:SCENE.json?snr=S&fps=F&seed=N - SCENE.json as otf-vision render reads it: width,
// height and spheres [{x_px, y_px, r_px, kind}], optionally psf_sigma_px, background_e,
// read_noise_e and anchor_brightness.
std::unique_ptr<CameraBackend> open_sim_camera(const Uri& uri) {
    uri.allow_keys({"snr", "fps", "seed"});
    const std::string path = uri.device_path();
    std::ifstream in(path);
    if (!in) throw Error(OTF_E_IO, "sim: cannot open the scene '" + path + "'");
    otf_render_options o;
    otf_render_options_init(&o, sizeof o);
    o.pixel_format = OTF_PIXEL_GRAY8;
    std::vector<otf_sphere> spheres;
    double width_px = 0, height_px = 0;
    try {
        nlohmann::json scene;
        in >> scene;
        // As doubles first: a size beyond int's range must be refused, not converted (UB).
        width_px = scene.at("width").get<double>();
        height_px = scene.at("height").get<double>();
        o.psf_sigma_px = scene.value("psf_sigma_px", o.psf_sigma_px);
        o.background_e = scene.value("background_e", o.background_e);
        o.read_noise_e = scene.value("read_noise_e", o.read_noise_e);
        o.anchor_brightness = scene.value("anchor_brightness", o.anchor_brightness);
        for (const nlohmann::json& s : scene.at("spheres")) {
            otf_sphere sphere{};
            sphere.struct_size = sizeof sphere;
            sphere.x_px = s.at("x_px").get<double>();
            sphere.y_px = s.at("y_px").get<double>();
            sphere.radius_px = s.at("r_px").get<double>();
            const std::string kind = s.value("kind", std::string("mobile"));
            sphere.kind = kind == "anchor" ? OTF_SPHERE_ANCHOR : kind == "mobile" ? OTF_SPHERE_MOBILE : OTF_SPHERE_UNKNOWN;
            spheres.push_back(sphere);
        }
    } catch (const nlohmann::json::exception& e) {
        throw Error(OTF_E_INVALID_ARG, "sim: '" + path + "' is not a scene: " + e.what());
    }
    if (!(width_px >= 1 && height_px >= 1 && width_px <= 8192 && height_px <= 8192) ||
        width_px != std::floor(width_px) || height_px != std::floor(height_px))
        throw Error(OTF_E_INVALID_ARG, "sim: the scene is " + std::to_string(width_px) + " x " +
                                           std::to_string(height_px) + " px; each side must be a whole number from 1 to 8192");
    const int width = static_cast<int>(width_px), height = static_cast<int>(height_px);
    o.snr = uri.number("snr", o.snr);
    const double fps = uri.number("fps", 30.0), seed = uri.number("seed", 1.0);
    if (!(fps > 0)) throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': fps must be positive");
    if (!(seed >= 0 && seed < 9007199254740992.0))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': seed must be a whole number >= 0");
    auto camera = std::make_unique<SimCamera>(width, height, o, std::move(spheres), fps);
    camera->seed(static_cast<std::uint64_t>(seed));
    return camera;
}

}  // namespace otf::drivers
