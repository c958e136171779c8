// Sphere detection (otforce/vision.h): the paper's threshold and contours on a smoothed
// frame, touching spheres split by the distance transform, then the blurred-disc fit
// (vision/fit.hpp) and classification (vision/classify.hpp).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/options.hpp"
#include "otforce/vision.h"
#include "vision/fit.hpp"
#include "vision/frame.hpp"

namespace otf::vision {

// Frame-sized buffers kept between frames: allocated once, not faulted in for every frame.
struct Workspace {
    cv::Mat cleaned, off, work, smooth, signal, mask;
    std::vector<cv::Point> pixels, stack;   // a component of the mask, and its flood fill
    std::vector<unsigned char> screened;  // the impulse screen's row
    cv::Mat tiles;                          // the segmentation's screen: tiles selected
    std::vector<float> tile_high, tile_low;  // and each tile's extreme 3 x 3 means
    std::vector<cv::Point> candidates;  // pixels that may be impulses
    std::vector<std::pair<cv::Point, std::uint16_t>> changes;
};

// A seed of a sphere: where the fits and the ring tracing start.
struct Seed {
    double x, y;     // full-resolution pixels
    double extent;   // the distance transform at the seed: the half-height mask's reach
    double amplitude;  // signed: negative for a dark sphere
};

struct Level {
    double median, sd;  // robust: the median and 1.4826 x the median absolute deviation
};

// What the last frame of a tracked region (otf_vision_roi.single_sphere) says of its sphere.
struct Prior {
    int contrast;  // otf_contrast of its model
    Seed seed;
    double background;
    Disc disc;  // the fit's start (discs and domes)
    Level level;    // the raw pixels' level and noise at the last fresh detection
    double raw_sd;  // a pixel's noise s.d. then, from neighbours' differences
};

class Detector {
public:
    static otf_vision_options defaults();
    static const std::array<FieldSpan, 11>& fields();
    static const std::array<FieldSpan, 19>& sphere_fields();

    explicit Detector(const otf_vision_options& options);
    const otf_vision_options& options() const { return options_; }

    // Replaces the kept spheres with those of `frame`; returns their number.
    std::size_t detect(const FrameView& frame);
    // The same within a region of `frame` (otf_vision_detect_roi), in the frame's
    // coordinates; a single-sphere region is followed from the last call's sphere.
    std::size_t detect_roi(const FrameView& frame, const otf_vision_roi& roi);
    static otf_vision_roi roi_defaults();
    static const std::array<FieldSpan, 7>& roi_fields();
    // Reclassifies the kept spheres from a fluorescence frame of the same size.
    void classify_fluorescence(const FrameView& frame);
    const std::vector<otf_sphere>& spheres() const { return spheres_; }
    // With false, every tile of a frame is segmented, not only those the screen selects:
    // the same seeds, at the whole frame's cost (for the tests of the screen).
    void set_screen(bool on) { screen_ = on; }

private:
    // The spheres of one frame (or region) in its own coordinates, segmented, or (with a
    // prior) followed from the last frame's sphere.
    struct Detection {
        std::vector<otf_sphere> spheres;
        Level level;    // of the raw pixels
        double raw_sd;  // a pixel's noise s.d.
    };
    Detection detect_in(const FrameView& frame, const Prior* prior);

    struct Region {
        std::int32_t x, y, width, height, pixel_format;
        bool operator==(const Region& o) const {
            return x == o.x && y == o.y && width == o.width && height == o.height && pixel_format == o.pixel_format;
        }
    };
    struct Tracked {
        Region region;
        Prior prior;
    };

    otf_vision_options options_;
    std::optional<Tracked> tracked_;
    std::vector<otf_sphere> spheres_;
    Workspace workspace_;
    int width_ = 0, height_ = 0;
    bool screen_ = true;
};

}  // namespace otf::vision
