#include "otf-teleop/view.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "otforce/scene.h"

namespace otf::teleop {

namespace {

cv::Scalar bgr(unsigned rgb) { return cv::Scalar(rgb & 0xff, (rgb >> 8) & 0xff, (rgb >> 16) & 0xff); }

// The paper's colours (Fig. 9): anchor light blue, mobile dark blue, obstacles green,
// goal pink, the trapped sphere red.
unsigned colour_of(int role) {
    switch (role) {
        case OTF_ROLE_ANCHOR: return 0x7ec8f0;
        case OTF_ROLE_MOBILE: return 0x1f3f9f;
        case OTF_ROLE_TRAPPED: return 0xd62728;
        default: return 0x2ca02c;
    }
}

constexpr double field_um = 60.0;
constexpr int size_px = 720;

cv::Mat draw(const ViewState& state) {
    cv::Mat image(size_px, size_px, CV_8UC3, cv::Scalar(255, 255, 255));
    const double px_per_um = size_px / field_um;
    const Eigen::Vector2d centre = state.trapped_um.head<2>();
    auto at = [&](const Eigen::Vector3d& p) {
        return cv::Point(static_cast<int>(std::lround((p.x() - centre.x()) * px_per_um + size_px / 2.0)),
                         static_cast<int>(std::lround((p.y() - centre.y()) * px_per_um + size_px / 2.0)));
    };
    // A 10 um scale bar.
    cv::line(image, {20, size_px - 20}, {20 + static_cast<int>(10 * px_per_um), size_px - 20}, cv::Scalar(0, 0, 0), 3);
    cv::putText(image, "10 um", {20, size_px - 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (const Eigen::Vector3d& site : state.sites_um)
        cv::circle(image, at(site), static_cast<int>(std::lround(state.trapped_radius_um * px_per_um)),
                   bgr(0xf7b6d2), 2, cv::LINE_AA);
    char label[32];
    for (const ViewSphere& s : state.spheres) {
        cv::circle(image, at(s.position_um), static_cast<int>(std::lround(s.radius_um * px_per_um)), bgr(colour_of(s.role)),
                   cv::FILLED, cv::LINE_AA);
        std::snprintf(label, sizeof label, "%d", s.id);
        cv::putText(image, label, at(s.position_um) + cv::Point(-8, 5), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                    cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    }
    const cv::Point trapped = at(state.trapped_um);
    cv::circle(image, trapped, static_cast<int>(std::lround(state.trapped_radius_um * px_per_um)), bgr(colour_of(OTF_ROLE_TRAPPED)),
               cv::FILLED, cv::LINE_AA);
    // The force the operator feels: 1 N is drawn 20 um long.
    const Eigen::Vector3d tip = state.trapped_um + 20.0 * state.force_N;
    cv::arrowedLine(image, trapped, at(tip), bgr(0xff7f0e), 3, cv::LINE_AA, 0, 0.2);
    std::snprintf(label, sizeof label, "t = %.2f s", state.time_s);
    cv::putText(image, label, {20, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(image, state.status, {20, 58}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    std::snprintf(label, sizeof label, "|F| = %.3f N", state.force_N.norm());
    cv::putText(image, label, {size_px - 200, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, bgr(0xff7f0e), 1, cv::LINE_AA);
    return image;
}

}  // namespace

void save_view(const std::string& path, const ViewState& state) {
    if (path.size() < 4 || path.compare(path.size() - 4, 4, ".png") != 0)
        throw std::invalid_argument("the view is written as PNG; '" + path + "' does not end in .png");
    if (!cv::imwrite(path, draw(state))) throw std::runtime_error(path + ": cannot write the view");
}

struct ViewOutputs::Video {
    cv::VideoWriter writer;
};

ViewOutputs::ViewOutputs(bool window, const std::string& video_path) : window_(window) {
    if (window_) cv::namedWindow("otf-teleop: bird's-eye view", cv::WINDOW_AUTOSIZE);
    if (video_path.empty()) return;
    video_ = std::make_unique<Video>();
    // Motion JPEG in AVI: OpenCV writes it without any codec library.
    if (!video_->writer.open(video_path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 20.0, cv::Size(size_px, size_px)))
        throw std::runtime_error(video_path + ": cannot write the video (an .avi name is needed)");
}

ViewOutputs::~ViewOutputs() {
    if (window_) cv::destroyAllWindows();
}

int ViewOutputs::show(const ViewState& state) {
    const cv::Mat image = draw(state);
    if (video_) video_->writer.write(image);
    if (!window_) return 0;
    cv::imshow("otf-teleop: bird's-eye view", image);
    const int key = cv::waitKey(1);
    return key > 0 ? key & 0xff : 0;
}

}  // namespace otf::teleop
