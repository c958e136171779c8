#include "vision/frame.hpp"

#include <algorithm>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "otforce/vision.h"

#include <opencv2/imgproc.hpp>

namespace otf::vision {

std::size_t bytes_per_pixel(std::int32_t pixel_format) {
    switch (pixel_format) {
        case OTF_PIXEL_GRAY8: return 1;
        case OTF_PIXEL_GRAY16: return 2;
    }
    throw Error(OTF_E_INVALID_ARG, "pixel_format is " + std::to_string(pixel_format) +
                                       "; it must be OTF_PIXEL_GRAY8 or OTF_PIXEL_GRAY16");
}

double full_scale(std::int32_t pixel_format) {
    return bytes_per_pixel(pixel_format) == 1 ? 255.0 : 65535.0;
}

void check_frame(const FrameView& frame) {
    const std::size_t bpp = bytes_per_pixel(frame.pixel_format);
    // 65536 keeps every row, column and pixel index far inside int, which OpenCV uses.
    constexpr std::int32_t max_side = 65536;
    if (frame.width < 1 || frame.width > max_side || frame.height < 1 || frame.height > max_side)
        throw Error(OTF_E_INVALID_ARG, "the frame is " + std::to_string(frame.width) + " x " +
                                           std::to_string(frame.height) +
                                           " pixels; each side must be 1 to 65536");
    const std::size_t row_bytes = static_cast<std::size_t>(frame.width) * bpp;
    if (frame.stride_bytes < row_bytes)
        throw Error(OTF_E_INVALID_ARG, "stride_bytes is " + std::to_string(frame.stride_bytes) +
                                           "; a row of " + std::to_string(frame.width) +
                                           " pixels needs at least " + std::to_string(row_bytes));
    if (frame.stride_bytes % bpp != 0)
        throw Error(OTF_E_INVALID_ARG, "stride_bytes is " + std::to_string(frame.stride_bytes) +
                                           "; it must be a multiple of the pixel size (" +
                                           std::to_string(bpp) + " bytes)");
    if (frame.stride_bytes > static_cast<std::size_t>(PTRDIFF_MAX) / 65536)
        throw Error(OTF_E_INVALID_ARG, "stride_bytes is " + std::to_string(frame.stride_bytes) +
                                           ", larger than any frame can be");
    if (frame.pixels == nullptr) throw Error(OTF_E_NULL, "pixels is NULL");
}

std::size_t frame_bytes(const FrameView& frame) {
    return frame.stride_bytes * static_cast<std::size_t>(frame.height - 1) +
           static_cast<std::size_t>(frame.width) * bytes_per_pixel(frame.pixel_format);
}

void half_resolution(const FrameView& frame, cv::Mat& half) {
    check_frame(frame);
    const int w = frame.width, h = frame.height;
    const cv::Mat raw(h, w, frame.pixel_format == OTF_PIXEL_GRAY8 ? CV_8UC1 : CV_16UC1,
                      const_cast<void*>(frame.pixels), frame.stride_bytes);
    // In floats (sums of four integers are exact), an odd side's last row or column
    // repeated, then OpenCV's area resampling at exactly 2: the mean of each 2 x 2 block.
    cv::Mat full;
    if (w % 2 == 0 && h % 2 == 0) {
        raw.convertTo(full, CV_32F);
    } else {
        cv::Mat padded;
        cv::copyMakeBorder(raw, padded, 0, h % 2, 0, w % 2, cv::BORDER_REPLICATE);
        padded.convertTo(full, CV_32F);
    }
    cv::resize(full, half, cv::Size((w + 1) / 2, (h + 1) / 2), 0, 0, cv::INTER_AREA);
}

}  // namespace otf::vision
