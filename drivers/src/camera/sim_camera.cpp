// The sim: camera: frames of a scene file rendered by the vision library's synthetic
// camera (otforce/vision.h), with new shot and read noise in every frame.
#include <fstream>
#include <vector>

#include "camera/backend.hpp"
#include "camera/scene_file.hpp"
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

// sim:SCENE.json?snr=S&fps=F&seed=N - SCENE.json as otf-vision render reads it
// (camera/scene_file.hpp), rendered as 8-bit frames.
std::unique_ptr<CameraBackend> open_sim_camera(const Uri& uri) {
    uri.allow_keys({"snr", "fps", "seed"});
    const std::string path = uri.device_path();
    std::ifstream in(path);
    if (!in) throw Error(OTF_E_IO, "sim: cannot open the scene '" + path + "'");
    SceneFile scene;
    try {
        scene = parse_scene_file(in, 8192);
    } catch (const SceneFileError& e) {
        throw Error(OTF_E_INVALID_ARG, "sim: '" + path + "': " + e.what());
    }
    otf_render_options& o = scene.options;
    o.pixel_format = OTF_PIXEL_GRAY8;
    o.snr = uri.number("snr", o.snr);
    const double fps = uri.number("fps", 30.0), seed = uri.number("seed", 1.0);
    if (!(fps > 0)) throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': fps must be positive");
    if (!(seed >= 0 && seed < 9007199254740992.0))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': seed must be a whole number >= 0");
    auto camera = std::make_unique<SimCamera>(scene.width_px, scene.height_px, o,
                                              std::move(scene.spheres), fps);
    camera->seed(static_cast<std::uint64_t>(seed));
    return camera;
}

}  // namespace otf::drivers
