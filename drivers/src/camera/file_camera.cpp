// file: one image or a glob of images, in name order, at a nominal frame rate.
#include <glob.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "camera/backend.hpp"
#include "core/error.hpp"
#include "uri/uri.hpp"

namespace otf::drivers {

cv::Mat to_grey(const cv::Mat& image, const std::string& where) {
    cv::Mat grey;
    if (image.channels() == 1)
        grey = image;
    else if (image.channels() == 3)
        cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    else if (image.channels() == 4)
        cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
    else
        throw Error(OTF_E_INVALID_ARG, where + ": images with " + std::to_string(image.channels()) +
                                           " channels are not supported");
    if (grey.depth() == CV_8U) return grey.clone();
    if (grey.depth() == CV_16U) {
        cv::Mat eight;
        grey.convertTo(eight, CV_8U, 1.0 / 256.0);
        return eight;
    }
    throw Error(OTF_E_INVALID_ARG, where + ": only 8- and 16-bit images are supported");
}

namespace {

class FileCamera : public CameraBackend {
public:
    FileCamera(std::vector<std::string> paths, double fps, bool loop)
        : paths_(std::move(paths)), fps_(fps), loop_(loop) {}

    Frame next() override {
        if (index_ >= paths_.size() && loop_) index_ = 0, ++laps_;
        if (index_ >= paths_.size())
            throw Error(OTF_E_END_OF_STREAM, "file: the " + std::to_string(paths_.size()) +
                                                 " images have no more frames");
        const std::string& path = paths_[index_];
        const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
        if (image.empty()) throw Error(OTF_E_IO, "file: cannot read the image '" + path + "'");
        const double frame = static_cast<double>(laps_ * paths_.size() + index_);
        ++index_;
        return {to_grey(image, "file: " + path), frame / fps_};
    }

private:
    std::vector<std::string> paths_;
    double fps_;
    bool loop_;
    std::size_t index_ = 0, laps_ = 0;
};

std::vector<std::string> expand(const std::string& pattern) {
    glob_t found{};
    const int status = glob(pattern.c_str(), 0, nullptr, &found);  // sorted by name
    std::vector<std::string> paths;
    if (status == 0)
        for (std::size_t i = 0; i < found.gl_pathc; ++i) paths.emplace_back(found.gl_pathv[i]);
    globfree(&found);
    if (paths.empty()) throw Error(OTF_E_IO, "file: no file matches '" + pattern + "'");
    return paths;
}

}  // namespace

std::unique_ptr<CameraBackend> open_file_camera(const Uri& uri) {
    uri.allow_keys({"fps", "loop"});
    const double fps = uri.number("fps", 30.0);
    const std::string loop = uri.text("loop", "0");
    if (!(fps > 0))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': fps must be positive");
    if (loop != "0" && loop != "1")
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': loop must be 0 or 1");
    return std::make_unique<FileCamera>(expand(uri.device_path()), fps, loop == "1");
}

}  // namespace otf::drivers
