#include "vision/detect.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <functional>
#include <numeric>
#include <limits>
#include <string>
#include <type_traits>
#include <unordered_map>

#include <opencv2/imgproc.hpp>

#include "core/constants.hpp"
#include "core/error.hpp"
#include "vision/classify.hpp"
#include "vision/fit.hpp"
#include "vision/radial.hpp"
#include "vision/union_find.hpp"

namespace otf::vision {

otf_vision_options Detector::defaults() {
    otf_vision_options o{};
    o.struct_size = sizeof o;
    o.threshold_policy = OTF_THRESHOLD_AUTO;
    o.pixel_size_um = constants::pixel_size_um;  // physics.md section 2
    // physics.md section 9: 3-4 um spheres are 15-20 px across at 200 nm/px; other labs'
    // beads (1 um latex, 2 um silica, ...) are 2-20 px in radius. The range is wide so the
    // defaults cut no common bead; 1.5 px is the smallest disc the fit can size.
    o.min_radius_px = 2.0;
    o.max_radius_px = 40.0;
    o.threshold = 0.0;
    o.classify_channel = OTF_CLASSIFY_INTENSITY;
    o.class_contrast = 1.4;
    o.contrast = OTF_CONTRAST_AUTO;
    return o;
}

const std::array<FieldSpan, 11>& Detector::fields() {
    static const std::array<FieldSpan, 11> table = {
        OTF_FIELD(otf_vision_options, struct_size),
        OTF_FIELD(otf_vision_options, threshold_policy),
        OTF_FIELD(otf_vision_options, pixel_size_um),
        OTF_FIELD(otf_vision_options, min_radius_px),
        OTF_FIELD(otf_vision_options, max_radius_px),
        OTF_FIELD(otf_vision_options, threshold),
        OTF_FIELD(otf_vision_options, classify_channel),
        OTF_FIELD(otf_vision_options, reserved0),
        OTF_FIELD(otf_vision_options, class_contrast),
        OTF_FIELD(otf_vision_options, contrast),
        OTF_FIELD(otf_vision_options, refine),
    };
    return table;
}

const std::array<FieldSpan, 19>& Detector::sphere_fields() {
    static const std::array<FieldSpan, 19> table = {
        OTF_FIELD(otf_sphere, struct_size),   OTF_FIELD(otf_sphere, id),
        OTF_FIELD(otf_sphere, kind),          OTF_FIELD(otf_sphere, neighbours),
        OTF_FIELD(otf_sphere, x_px),          OTF_FIELD(otf_sphere, y_px),
        OTF_FIELD(otf_sphere, radius_px),     OTF_FIELD(otf_sphere, x_um),
        OTF_FIELD(otf_sphere, y_um),          OTF_FIELD(otf_sphere, radius_um),
        OTF_FIELD(otf_sphere, amplitude),     OTF_FIELD(otf_sphere, intensity),
        OTF_FIELD(otf_sphere, background),    OTF_FIELD(otf_sphere, psf_sigma_px),
        OTF_FIELD(otf_sphere, sigma_px),      OTF_FIELD(otf_sphere, sigma_radius_px),
        OTF_FIELD(otf_sphere, model),         OTF_FIELD(otf_sphere, flags),
        OTF_FIELD(otf_sphere, quality),
    };
    return table;
}

otf_vision_roi Detector::roi_defaults() {
    otf_vision_roi r{};
    r.struct_size = sizeof r;
    return r;
}

const std::array<FieldSpan, 7>& Detector::roi_fields() {
    static const std::array<FieldSpan, 7> table = {
        OTF_FIELD(otf_vision_roi, struct_size), OTF_FIELD(otf_vision_roi, x),
        OTF_FIELD(otf_vision_roi, y),           OTF_FIELD(otf_vision_roi, width),
        OTF_FIELD(otf_vision_roi, height),      OTF_FIELD(otf_vision_roi, single_sphere),
        OTF_FIELD(otf_vision_roi, reserved0),
    };
    return table;
}

Detector::Detector(const otf_vision_options& o) : options_(o) {
    if (o.threshold_policy != OTF_THRESHOLD_AUTO && o.threshold_policy != OTF_THRESHOLD_FIXED)
        throw Error(OTF_E_INVALID_ARG, "threshold_policy is " + std::to_string(o.threshold_policy) +
                                           "; it must be OTF_THRESHOLD_AUTO or OTF_THRESHOLD_FIXED");
    if (o.classify_channel < OTF_CLASSIFY_INTENSITY || o.classify_channel > OTF_CLASSIFY_NONE)
        throw Error(OTF_E_INVALID_ARG, "classify_channel is " + std::to_string(o.classify_channel) +
                                           "; it must be an otf_classify_channel");
    if (o.reserved0 != 0) throw Error(OTF_E_INVALID_ARG, "reserved0 must be zero");
    if (o.refine != OTF_REFINE_PROFILE && o.refine != OTF_REFINE_RADIAL)
        throw Error(OTF_E_INVALID_ARG, "refine is " + std::to_string(o.refine) +
                                           "; it must be OTF_REFINE_PROFILE or OTF_REFINE_RADIAL");
    if (o.contrast < OTF_CONTRAST_AUTO || o.contrast > OTF_CONTRAST_RING)
        throw Error(OTF_E_INVALID_ARG, "contrast is " + std::to_string(o.contrast) +
                                           "; it must be an otf_contrast");
    require_positive("pixel_size_um", o.pixel_size_um);
    require_finite("threshold", o.threshold);
    require_positive("min_radius_px", o.min_radius_px);
    require_positive("max_radius_px", o.max_radius_px);
    if (o.min_radius_px < 1.5 || o.max_radius_px < o.min_radius_px || o.max_radius_px > 200.0)
        throw Error(OTF_E_DOMAIN, "the radius range is " + std::to_string(o.min_radius_px) +
                                      " to " + std::to_string(o.max_radius_px) +
                                      " px; it must satisfy 1.5 <= min_radius_px <= "
                                      "max_radius_px <= 200");
    if (!(require_finite("class_contrast", o.class_contrast) > 1.0))
        throw Error(OTF_E_DOMAIN, "class_contrast must exceed 1");
}

namespace {

// The step, in each direction, of a grid that samples about 1024 of a w x h image's pixels
// (at least every pixel of a small one): a median of 1024 values is good to about 4 % of
// the s.d., and its cost no longer grows with the frame.
int sample_step(int w, int h) {
    return std::max(1, static_cast<int>(std::sqrt(static_cast<double>(w) * h / 1024.0)));
}

// The median and robust s.d. of a sample of pixel values (reordered in place).
Level level_of(std::vector<float>& sample) {
    auto median_of = [](std::vector<float>& v) {
        auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
        std::nth_element(v.begin(), mid, v.end());
        return static_cast<double>(*mid);
    };
    const double median = median_of(sample);
    for (float& v : sample) v = std::fabs(v - static_cast<float>(median));
    return {median, 1.4826 * median_of(sample)};
}

// The background level and noise of a frame from a sparse sample of its pixels (spheres
// cover a small part of a frame, so the median is background), at half resolution ...
Level robust_level(const cv::Mat& image) {
    std::vector<float> sample;
    const int step_x = sample_step(image.cols, image.rows), step_y = step_x;
    sample.reserve(static_cast<std::size_t>(image.cols / step_x + 1) * (image.rows / step_y + 1));
    for (int r = 0; r < image.rows; r += step_y) {
        const float* row = image.ptr<float>(r);
        for (int c = 0; c < image.cols; c += step_x) sample.push_back(row[c]);
    }
    return level_of(sample);
}

// ... or at full resolution, as sparsely.
Level robust_level(const FrameView& frame) {
    std::vector<float> sample;
    const int step_x = sample_step(frame.width, frame.height), step_y = step_x;
    sample.reserve(static_cast<std::size_t>(frame.width / step_x + 1) * (frame.height / step_y + 1));
    for (int r = 0; r < frame.height; r += step_y)
        for (int c = 0; c < frame.width; c += step_x) sample.push_back(pixel_at(frame, c, r));
    return level_of(sample);
}

struct Segmentation {
    int contrast;  // otf_contrast, never AUTO
    std::vector<Seed> seeds;
    double background;  // the mean local background
    double raw_sd;      // a full-resolution pixel's noise s.d.
};

// A working image's pixels, read in place: the frame's own integers at full resolution, or
// floats (2 x 2 means) at half resolution.
template <class T>
struct Plane {
    const unsigned char* data;
    std::size_t stride_bytes;
    int cols, rows;
    const T* row(int r) const { return reinterpret_cast<const T*>(data + static_cast<std::size_t>(r) * stride_bytes); }
};

// The sum of a pixel's 3 x 3 block: exact in 32-bit integers for integer pixels (at most
// 9 x 65535), in floats at half resolution.
template <class T>
using BlockSum = std::conditional_t<std::is_integral_v<T>, std::int32_t, float>;

// The 3 x 3 sums of row r's columns [c0, c1), the border replicated; `column` is scratch.
// The one routine for the screen and the segmentation, so both see the same values.
template <class T>
void block_sums(const Plane<T>& p, int r, int c0, int c1, std::vector<BlockSum<T>>& column, BlockSum<T>* out) {
    const T *up = p.row(std::max(r - 1, 0)), *mid = p.row(r), *down = p.row(std::min(r + 1, p.rows - 1));
    const int lo = std::max(c0 - 1, 0), hi = std::min(c1 + 1, p.cols);  // columns read
    column.resize(static_cast<std::size_t>(c1 - c0 + 2));
    BlockSum<T>* v = column.data() + 1 - c0;  // v[c] is column c's sum of three rows
    for (int c = lo; c < hi; ++c) v[c] = BlockSum<T>(up[c]) + BlockSum<T>(mid[c]) + BlockSum<T>(down[c]);
    if (c0 == 0) v[-1] = v[0];
    if (c1 == p.cols) v[c1] = v[c1 - 1];
    for (int c = c0; c < c1; ++c) out[c - c0] = v[c - 1] + v[c] + v[c + 1];
}

// A 3 x 3 sum as the block's mean, in floats (the smoothing: noise / 3).
template <class S>
inline float block_mean(S sum) {
    return static_cast<float>(sum) / 9.0f;
}

// The local background: in blocks of `block` px, a low quantile (the 30th; the 70th for dark
// spheres, the median for rings) of the pixels, so spheres covering even half a block do not
// raise it, bilinearly interpolated between the blocks' centres (OpenCV's INTER_LINEAR
// geometry: level i is centred at (i + 0.5) of the image's width over the levels' count).
// It is evaluated only where it is read: the windows the screen selects, and the noise
// estimate's samples.
class Background {
public:
    template <class T>
    void build(const Plane<T>& image, int block, double quantile) {
        const int bx = std::max(1, (image.cols + block - 1) / block), by = std::max(1, (image.rows + block - 1) / block);
        levels_.create(by, bx, CV_32F);
        std::vector<float> values;
        for (int j = 0; j < by; ++j)
            for (int i = 0; i < bx; ++i) {
                const cv::Rect r = cv::Rect(i * block, j * block, block, block) & cv::Rect(0, 0, image.cols, image.rows);
                values.clear();
                const int step = sample_step(r.width, r.height);
                for (int y = r.y; y < r.y + r.height; y += step) {
                    const T* row = image.row(y);
                    for (int x = r.x; x < r.x + r.width; x += step) values.push_back(static_cast<float>(row[x]));
                }
                auto at = values.begin() + static_cast<std::ptrdiff_t>(quantile * (values.size() - 1));
                std::nth_element(values.begin(), at, values.end());
                levels_.at<float>(j, i) = *at;
            }
        axis(image.cols, bx, x_);
        axis(image.rows, by, y_);
        x_weight_.resize(x_.size());
        span_end_.assign(static_cast<std::size_t>(bx), 0);
        for (std::size_t c = 0; c < x_.size(); ++c) {
            x_weight_[c] = x_[c].weight;
            span_end_[static_cast<std::size_t>(x_[c].first)] = static_cast<int>(c) + 1;
        }
        level_row_.resize(static_cast<std::size_t>(bx));
    }
    // Columns [c0, c1) of row r.
    void row(int r, int c0, int c1, float* out) {
        const Node& ny = y_[static_cast<std::size_t>(r)];
        const float* l0 = levels_.ptr<float>(ny.first);
        const float* l1 = levels_.ptr<float>(ny.second);
        for (int i = 0; i < levels_.cols; ++i) level_row_[i] = l0[i] * (1.0f - ny.weight) + l1[i] * ny.weight;
        // Along the row in spans between the same two levels (a loop the compiler vectorizes).
        for (int c = c0; c < c1;) {
            const Node& nx = x_[static_cast<std::size_t>(c)];
            const int end = std::min(c1, span_end_[static_cast<std::size_t>(nx.first)]);
            const float a = level_row_[nx.first], b = level_row_[nx.second];
            const float* weight = x_weight_.data();
            for (; c < end; ++c) out[c - c0] = a * (1.0f - weight[c]) + b * weight[c];
        }
    }
    // The least and largest level any pixel of `rect` interpolates: bounds of the
    // background there (each value is a weighted mean of such levels).
    std::pair<float, float> range(const cv::Rect& rect) const {
        const int i0 = x_[rect.x].first, i1 = x_[rect.x + rect.width - 1].second;
        const int j0 = y_[rect.y].first, j1 = y_[rect.y + rect.height - 1].second;
        float lo = levels_.at<float>(j0, i0), hi = lo;
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) lo = std::min(lo, levels_.at<float>(j, i)), hi = std::max(hi, levels_.at<float>(j, i));
        return {lo, hi};
    }
    // The mean over the image: the interpolation is separable, so each level weighs the
    // mean of its weights along x times that along y.
    double mean() const {
        const std::vector<double> wx = mean_weights(x_, levels_.cols), wy = mean_weights(y_, levels_.rows);
        double sum = 0;
        for (int j = 0; j < levels_.rows; ++j)
            for (int i = 0; i < levels_.cols; ++i) sum += wy[j] * wx[i] * levels_.at<float>(j, i);
        return sum;
    }

private:
    struct Node {
        int first, second;  // the levels either side
        float weight;       // of the second
    };
    static void axis(int pixels, int levels, std::vector<Node>& nodes) {
        nodes.resize(static_cast<std::size_t>(pixels));
        const double step = static_cast<double>(levels) / pixels;
        for (int p = 0; p < pixels; ++p) {
            const double f = (p + 0.5) * step - 0.5;
            int i = static_cast<int>(std::floor(f));
            double a = f - i;
            if (i < 0) i = 0, a = 0;
            if (i >= levels - 1) i = levels - 1, a = 0;
            nodes[static_cast<std::size_t>(p)] = {i, std::min(i + 1, levels - 1), static_cast<float>(a)};
        }
    }
    static std::vector<double> mean_weights(const std::vector<Node>& nodes, int levels) {
        std::vector<double> w(static_cast<std::size_t>(levels), 0.0);
        for (const Node& n : nodes) {
            w[n.first] += (1.0 - n.weight) / nodes.size();
            w[n.second] += static_cast<double>(n.weight) / nodes.size();
        }
        return w;
    }
    cv::Mat levels_;
    std::vector<Node> x_, y_;
    std::vector<float> x_weight_;  // x_'s weights, contiguous
    std::vector<int> span_end_;    // per level: one past the last column whose first level it is
    std::vector<float> level_row_;
};

// The noise s.d. of an image less its background (`background` null: none): from
// neighbouring pixels' differences (which spheres barely touch), trimmed, so that quantised
// low-noise data (an 8-bit frame whose median absolute deviation is 0 or 1 level) gives its
// real s.d., and never below the quantisation floor of the raw pixels, 1/sqrt(12) of a
// level, scaled to the working copy. Only the sampled pairs are read.
template <class T>
double noise_sd(const Plane<T>& image, Background* background, int scale) {
    std::vector<float> d;
    const int step = sample_step(image.cols, image.rows);
    float level[2] = {0.0f, 0.0f};
    for (int y = 0; y < image.rows; y += step) {
        const T* row = image.row(y);
        for (int x = 0; x + 1 < image.cols; x += step) {
            if (background != nullptr) background->row(y, x, x + 2, level);
            d.push_back(std::fabs(static_cast<float>(row[x + 1]) - static_cast<float>(row[x]) - (level[1] - level[0])));
        }
    }
    if (d.empty()) return 1.0 / std::sqrt(12.0) / scale;
    auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
    std::nth_element(d.begin(), mid, d.end());
    const double mad_sd = 1.4826 * *mid / std::sqrt(2.0);
    // Trimmed RMS of the differences within 4 robust s.d. (or 2 levels, for quantised data).
    const double limit = std::max(4.0 * mad_sd * std::sqrt(2.0), 2.0 / scale);
    double sum = 0, n = 0;
    for (float v : d)
        if (v <= limit) sum += double(v) * v, n += 1;
    const double trimmed = n > 0 ? std::sqrt(sum / n / 2.0) : 0.0;
    return std::max({mad_sd, trimmed, 1.0 / std::sqrt(12.0) / scale});
}

// Seeds of one component of the mask: the local maxima of its distance transform, largest
// first, each dropping those inside the disc it inscribes. Touching spheres give one
// maximum each (their union's transform dips at the neck). O(area + k^2) for k maxima.
// `part` is the component's mask in its bounding box `rect`.
void component_peaks(const cv::Mat& part, const cv::Rect& rect, double min_extent,
                     std::vector<cv::Point2d>& peaks, std::vector<double>& extents) {
    const cv::Rect roi = (rect + cv::Size(2, 2) - cv::Point(1, 1));
    cv::Mat local = cv::Mat::zeros(roi.size(), CV_8U);
    part.copyTo(local(cv::Rect(1, 1, rect.width, rect.height)));
    cv::Mat distance;
    cv::distanceTransform(local, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    struct Peak {
        float value;
        int x, y;
    };
    // Local maxima: at least each of the 8 neighbours. The border row and column are the
    // padding, 0, never a peak. (A loop, not cv::dilate: its filter costs more to make than
    // a component's few hundred pixels to compare, and it wakes OpenCV's worker threads.)
    std::vector<Peak> found;
    for (int y = 1; y + 1 < distance.rows; ++y) {
        const float *up = distance.ptr<float>(y - 1), *d = distance.ptr<float>(y), *down = distance.ptr<float>(y + 1);
        for (int x = 1; x + 1 < distance.cols; ++x) {
            const float v = d[x];
            if (v < min_extent) continue;
            const float around = std::max({up[x - 1], up[x], up[x + 1], d[x - 1], d[x + 1], down[x - 1], down[x], down[x + 1]});
            if (v >= around) found.push_back({v, x, y});
        }
    }
    std::sort(found.begin(), found.end(), [](const Peak& a, const Peak& b) { return a.value > b.value; });
    const std::size_t first = peaks.size();
    for (const Peak& p : found) {
        bool inside = false;
        for (std::size_t k = first; k < peaks.size() && !inside; ++k) {
            const double dx = p.x + roi.x - peaks[k].x, dy = p.y + roi.y - peaks[k].y;
            inside = dx * dx + dy * dy < extents[k] * extents[k];
        }
        if (inside) continue;
        peaks.emplace_back(p.x + roi.x, p.y + roi.y);
        extents.push_back(p.value);
    }
}

// The holes of a mask (background not connected to the border) filled: a ring's image,
// whose level crosses the background between its centre and its ring, becomes one disc.
void fill_holes(cv::Mat& mask) {
    cv::Mat padded;
    cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::floodFill(padded, cv::Point(0, 0), cv::Scalar(128));
    cv::Mat holes = padded(cv::Rect(1, 1, mask.cols, mask.rows)) == 0;
    mask.setTo(255, holes);
}

// Neighbours by a uniform grid over the seeds' centres: O(n) to build, O(1) per query for
// spheres spread over the frame.
class Grid {
public:
    Grid(const std::vector<Seed>& seeds, double cell) : cell_(std::max(cell, 1.0)) {
        for (std::size_t i = 0; i < seeds.size(); ++i) cells_[key(seeds[i].x, seeds[i].y)].push_back(static_cast<int>(i));
    }
    template <class F>
    void near(double x, double y, double reach, F visit) const {
        const long cx0 = cell_of(x - reach), cx1 = cell_of(x + reach);
        const long cy0 = cell_of(y - reach), cy1 = cell_of(y + reach);
        for (long cy = cy0; cy <= cy1; ++cy)
            for (long cx = cx0; cx <= cx1; ++cx) {
                const auto it = cells_.find(cx * 1000003L + cy);
                if (it != cells_.end())
                    for (int i : it->second) visit(i);
            }
    }

private:
    long cell_of(double v) const { return static_cast<long>(std::floor(v / cell_)); }
    long key(double x, double y) const { return cell_of(x) * 1000003L + cell_of(y); }
    double cell_;
    std::unordered_map<long, std::vector<int>> cells_;
};

// The frame's PSF s.d.: the median fitted blur of its well-fitted single spheres (R^2 >=
// 0.8, a measured radius, a disc), or NaN with fewer than 3.
double median_sigma(const std::vector<std::pair<int, GroupFit>>& fits) {
    std::vector<double> sigmas;
    for (const auto& entry : fits) {
        const DiscFit& d = entry.second.discs[0];
        if (!d.disc.dome && !d.disc.fixed_sigma && d.quality >= 0.8 && std::isfinite(d.sd_radius))
            sigmas.push_back(d.disc.sigma);
    }
    if (sigmas.size() < 3) return std::numeric_limits<double>::quiet_NaN();
    std::nth_element(sigmas.begin(), sigmas.begin() + sigmas.size() / 2, sigmas.end());
    return sigmas[sigmas.size() / 2];
}

// Which contrast a frame shows (OTF_CONTRAST_AUTO): from the extremes of the smoothed
// frame about its level, in noise s.d. Both polarities beyond 8 s.d., the weaker at
// least a third of the stronger: rings; otherwise the stronger polarity.
int contrast_of(double hi, double lo, double level, double smooth_sd) {
    const double bright = (hi - level) / smooth_sd, dark = (level - lo) / smooth_sd;
    if (std::min(bright, dark) >= std::max(8.0, std::max(bright, dark) / 3.0)) return OTF_CONTRAST_RING;
    return bright >= dark ? OTF_CONTRAST_BRIGHT : OTF_CONTRAST_DARK;
}

// A hot or dead pixel, or a cosmic-ray hit, stands out of its 3 x 3 neighbourhood, which no
// sphere's image does: the PSF spreads every edge and every small disc's peak over the
// neighbours. A pixel off its 3 x 3 median by more than 5 noise s.d. and by more than half
// its height above the background is a candidate; it is an impulse, and takes the median's
// value, if it is also beyond the second brightest (or darkest) of its eight neighbours by
// that much. So two hot pixels side by side go, and a bead two pixels across, whose pixels
// each have several bright neighbours, stays. Without this step 1 % hot pixels took the
// recall to 0.01 (bench_vision --hot-pixels); judged by the median alone, beads under 3 px
// across were erased.
// Only a pixel beyond one of its four nearest neighbours by the least limit can be one
// (more than half of the 3 x 3 block lies at or beyond the median, so one of the four
// does), so the frame is screened in its own integer type and the median is taken only
// where the screen passes: no float copies unless a pixel changes. The screen is one pass
// of row loops that the compiler vectorizes (OpenCV's morphological gradient and a
// comparison took three passes and twice the time).
// Returns the frame to detect on: `frame` itself, or its cleaned copy in w.cleaned.
template <class T>
FrameView without_impulses(const FrameView& frame, double noise_sd, double background, Workspace& w) {
    const int width = frame.width, height = frame.height;
    const double least = std::max(5.0 * noise_sd, 1.0);
    // v - n > least, for integers; no difference of T exceeds T's largest value.
    const T screen = static_cast<T>(std::min<double>(std::floor(least), std::numeric_limits<T>::max()));
    auto row = [&](int r) {
        return reinterpret_cast<const T*>(static_cast<const unsigned char*>(frame.pixels) +
                                          static_cast<std::size_t>(r) * frame.stride_bytes);
    };
    std::vector<cv::Point>& candidates = w.candidates;
    candidates.clear();
    // Whether pixel c, whose neighbours are at l and r of its row, passes the screen.
    auto passes = [screen](const T* up, const T* mid, const T* down, int c, int l, int r) {
        const T v = mid[c];
        const T lo = std::min(std::min(mid[l], mid[r]), std::min(up[c], down[c]));
        const T hi = std::max(std::max(mid[l], mid[r]), std::max(up[c], down[c]));
        const T below = v > lo ? static_cast<T>(v - lo) : T(0), above = hi > v ? static_cast<T>(hi - v) : T(0);
        return (below > screen) | (above > screen);
    };
    w.screened.resize(static_cast<std::size_t>(width));
    unsigned char* const passed = w.screened.data();  // held here: its stores may alias anything
    for (int r = 0; r < height; ++r) {
        const T *up = row(std::max(r - 1, 0)), *mid = row(r), *down = row(std::min(r + 1, height - 1));
        // The border replicated: the first and last columns are their own neighbours.
        passed[0] = passes(up, mid, down, 0, 0, std::min(1, width - 1));
        for (int c = 1; c + 1 < width; ++c) passed[c] = passes(up, mid, down, c, c - 1, c + 1);
        if (width > 1) passed[width - 1] = passes(up, mid, down, width - 1, width - 2, width - 1);
        for (int c = 0; c < width; ++c) {
            // Most of a frame fails the screen: eight pixels at a time.
            std::uint64_t eight = 0;
            if (c + 8 <= width && (std::memcpy(&eight, passed + c, 8), eight == 0)) {
                c += 7;
                continue;
            }
            if (passed[c] != 0) candidates.emplace_back(c, r);
        }
    }
    auto& changes = w.changes;
    changes.clear();
    for (const cv::Point& p : candidates) {
        std::array<int, 9> block;
        const int left = std::max(p.x - 1, 0), right = std::min(p.x + 1, width - 1);
        for (int dy = -1, k = 0; dy <= 1; ++dy, k += 3) {
            const T* line = row(std::clamp(p.y + dy, 0, height - 1));
            block[k] = line[left], block[k + 1] = line[p.x], block[k + 2] = line[right];
        }
        const int v = block[4];
        // The second brightest and second darkest of the eight neighbours: an impulse stands
        // beyond one of them by its limit, which is at least `least` (a bead's edge, the
        // common candidate, does not). First without branches: beyond the second brightest
        // by more than `screen` (for integers, more than `least`) is at most one neighbour
        // within `screen` below the pixel or above it; most candidates (a bright bead's
        // pixels, in its shot noise) have several either way.
        int near_below = 0, near_above = 0;
        for (int k = 0; k < 9; ++k) {
            near_below += v - block[k] <= screen;
            near_above += block[k] - v <= screen;
        }
        if (near_below > 2 && near_above > 2) continue;  // the pixel itself counts once in each
        int high = INT_MIN, second_high = INT_MIN, low = INT_MAX, second_low = INT_MAX;
        for (int k = 0; k < 9; ++k) {
            if (k == 4) continue;
            const int n = block[k];
            if (n > high) second_high = high, high = n;
            else if (n > second_high) second_high = n;
            if (n < low) second_low = low, low = n;
            else if (n < second_low) second_low = n;
        }
        if (v - second_high <= least && second_low - v <= least) continue;
        std::nth_element(block.begin(), block.begin() + 4, block.end());
        const double median = block[4];
        // The height is the brighter of pixel and median: a dark pixel is measured against
        // the light around it, so the notch between two touching spheres is left alone.
        const double limit = std::max(0.5 * std::fabs(std::max<double>(v, median) - background), least);
        if (std::fabs(v - median) <= limit) continue;
        // Beyond the second most extreme neighbour on its side: two hot pixels side by side
        // go, a bead's own pixel stays.
        if ((v > median ? v - second_high : second_low - v) <= limit) continue;
        changes.emplace_back(p, static_cast<std::uint16_t>(median));
    }
    if (changes.empty()) return frame;
    cv::Mat(height, width, cv::DataType<T>::type, const_cast<void*>(frame.pixels), frame.stride_bytes).copyTo(w.cleaned);
    for (const auto& [p, median] : changes) w.cleaned.at<T>(p) = static_cast<T>(median);
    return {w.cleaned.data, width, height, w.cleaned.step, frame.pixel_format};
}

// The screen's tiles, working pixels: a sphere of radius 8-10 px and its blur span 2-3 of
// them, and a tile's bookkeeping is small beside its 256 pixels.
constexpr int tile_px = 16;

// Each tile's largest and least 3 x 3 mean, in one pass over the image: the screen. Row by
// row, each column's extremes over the tile's rows, then over the tile's columns.
template <class T>
void tile_extremes(const Plane<T>& work, std::vector<float>& high, std::vector<float>& low) {
    using S = BlockSum<T>;
    const int cols = work.cols, rows = work.rows;
    const int tx = (cols + tile_px - 1) / tile_px, ty = (rows + tile_px - 1) / tile_px;
    high.resize(static_cast<std::size_t>(tx) * ty);
    low.resize(high.size());
    std::vector<S> sums(static_cast<std::size_t>(cols)), hi(sums.size()), lo(sums.size()), column;
    for (int j = 0; j < ty; ++j) {
        const int r0 = j * tile_px, r1 = std::min(r0 + tile_px, rows);
        block_sums(work, r0, 0, cols, column, hi.data());
        lo = hi;
        for (int r = r0 + 1; r < r1; ++r) {
            block_sums(work, r, 0, cols, column, sums.data());
            for (int c = 0; c < cols; ++c) {
                hi[c] = std::max(hi[c], sums[c]);
                lo[c] = std::min(lo[c], sums[c]);
            }
        }
        for (int i = 0; i < tx; ++i) {
            const int c0 = i * tile_px, c1 = std::min(c0 + tile_px, cols);
            S h = hi[c0], l = lo[c0];
            for (int c = c0 + 1; c < c1; ++c) h = std::max(h, hi[c]), l = std::min(l, lo[c]);
            high[static_cast<std::size_t>(j) * tx + i] = block_mean(h);
            low[static_cast<std::size_t>(j) * tx + i] = block_mean(l);
        }
    }
}

// The 8-connected components of a mask (255 where set; a component's pixels become 1), in
// the order of their first pixels row by row, as `each(pixels, bounding box)`. A flood fill
// from each first pixel: O(pixels), and no label image (OpenCV's labelling costs tens of
// microseconds a call, and a screened frame labels each group of tiles alone).
template <class F>
void each_component(cv::Mat& mask, std::vector<cv::Point>& pixels, std::vector<cv::Point>& stack, F each) {
    for (int y = 0; y < mask.rows; ++y) {
        unsigned char* line = mask.ptr<unsigned char>(y);
        for (int x = 0; x < mask.cols; ++x) {
            std::uint64_t eight = 0;
            if (x + 8 <= mask.cols && (std::memcpy(&eight, line + x, 8), eight == 0)) {
                x += 7;
                continue;
            }
            if (line[x] != 255) continue;
            pixels.clear();
            stack.assign(1, cv::Point(x, y));
            line[x] = 1;
            int left = x, right = x, bottom = y;
            while (!stack.empty()) {
                const cv::Point p = stack.back();
                stack.pop_back();
                pixels.push_back(p);
                left = std::min(left, p.x), right = std::max(right, p.x), bottom = std::max(bottom, p.y);
                for (int ny = std::max(p.y - 1, 0); ny <= std::min(p.y + 1, mask.rows - 1); ++ny) {
                    unsigned char* near = mask.ptr<unsigned char>(ny);
                    for (int nx = std::max(p.x - 1, 0); nx <= std::min(p.x + 1, mask.cols - 1); ++nx)
                        if (near[nx] == 255) near[nx] = 1, stack.emplace_back(nx, ny);
                }
            }
            each(pixels, cv::Rect(left, y, right - left + 1, bottom - y + 1));
        }
    }
}

// The seeds of one component (its pixels and bounding box, in the frame's working
// coordinates): it is cut at 40 % of its own height (near the half height of a blurred
// disc, where its edge is), which separates spheres that the faint glow between them joined,
// and each part's distance transform peaks once per sphere.
void component_seeds(const std::vector<cv::Point>& pixels, const cv::Rect& rect, const cv::Mat& signal,
                     double threshold, int contrast, double min_extent, int scale, double sign,
                     std::vector<float>& heights, std::vector<Seed>& seeds) {
    heights.clear();
    for (const cv::Point& p : pixels) heights.push_back(signal.at<float>(p));
    auto at = heights.begin() + static_cast<std::ptrdiff_t>(0.95 * (heights.size() - 1));
    std::nth_element(heights.begin(), at, heights.end());
    const double cut = contrast == OTF_CONTRAST_RING ? threshold : std::max(threshold, 0.4 * *at);
    cv::Mat core = cv::Mat::zeros(rect.size(), CV_8U);
    for (const cv::Point& p : pixels)
        if (signal.at<float>(p) > cut) core.at<unsigned char>(p - rect.tl()) = 255;
    std::vector<cv::Point2d> peaks;
    std::vector<double> extents;
    component_peaks(core, rect, min_extent, peaks, extents);
    for (std::size_t i = 0; i < peaks.size(); ++i) {
        const double x = scale * peaks[i].x + 0.5 * (scale - 1), y = scale * peaks[i].y + 0.5 * (scale - 1);
        const int cx = std::clamp(static_cast<int>(peaks[i].x), 0, signal.cols - 1);
        const int cy = std::clamp(static_cast<int>(peaks[i].y), 0, signal.rows - 1);
        seeds.push_back({x, y, scale * extents[i] + 0.5 * scale, sign * signal.at<float>(cy, cx)});
    }
}

// The frame's seeds: the contrast it shows, its background and noise, and a seed per sphere
// from the threshold's components, split at their distance transforms' peaks.
// The mask (the smoothed frame less its background beyond the threshold) is computed only
// in the tiles the screen cannot clear: a tile whose largest 3 x 3 mean less the least
// background level it interpolates (the reverse for dark spheres) is within the threshold
// holds no mask pixel, so skipping it changes nothing (a bound, not an estimate: the
// faintest bead of any size keeps its tiles). Each 8-connected group of selected tiles is
// labelled alone (a component lies in one group), and the components are taken in the order
// one labelling of the whole frame gives them (by their first pixel, row by row). Rings
// (whose holes are filled across the frame), the triangle threshold (a histogram of the whole
// signal) and `screen` false take every tile.
template <class T>
Segmentation segment_plane(const Plane<T>& work, int scale, const Level& raw_level, const otf_vision_options& options,
                           bool screen, Workspace& w) {
    const double min_r = options.min_radius_px, max_r = options.max_radius_px;
    const int cols = work.cols, rows = work.rows;
    const int block = std::max(32, static_cast<int>(8.0 * max_r / scale));
    constexpr int box = 3;  // the smoothing box, working pixels: noise / 3
    std::vector<float>& high = w.tile_high;
    std::vector<float>& low = w.tile_low;
    tile_extremes(work, high, low);
    int contrast = options.contrast;
    if (contrast == OTF_CONTRAST_AUTO)
        contrast = contrast_of(*std::max_element(high.begin(), high.end()), *std::min_element(low.begin(), low.end()),
                               raw_level.median, noise_sd(work, nullptr, scale) / box);
    // The local background from the side the spheres do not reach.
    Background background;
    background.build(work, block, contrast == OTF_CONTRAST_DARK ? 0.7 : contrast == OTF_CONTRAST_RING ? 0.5 : 0.3);
    const double work_sd = noise_sd(work, &background, scale);
    const double smooth_sd = work_sd / box;
    const double sign = contrast == OTF_CONTRAST_DARK ? -1.0 : 1.0;
    const double raw_sd = work_sd * scale;  // a full-resolution pixel's noise
    const double mean_background = background.mean();
    // Automatic: 5 s.d. of the smoothed noise. Where the noise sits at its quantisation
    // floor (a clean 8-bit frame), half of the triangle threshold of the signal's
    // histogram (OpenCV) too, so one grey level of glow does not make a mask.
    double threshold = options.threshold_policy == OTF_THRESHOLD_FIXED ? sign * (options.threshold - mean_background)
                                                                        : 5.0 * smooth_sd;
    const bool triangle = options.threshold_policy == OTF_THRESHOLD_AUTO && raw_level.sd <= 1.0;
    const bool ring = contrast == OTF_CONTRAST_RING;
    const bool whole = !screen || ring || triangle;

    const int tx = (cols + tile_px - 1) / tile_px, ty = (rows + tile_px - 1) / tile_px;
    auto tile_rect = [&](int i, int j) {
        return cv::Rect(i * tile_px, j * tile_px, tile_px, tile_px) & cv::Rect(0, 0, cols, rows);
    };
    cv::Mat& selected = w.tiles;
    selected.create(ty, tx, CV_8U);
    const float screen_threshold = static_cast<float>(threshold);
    for (int j = 0; j < ty; ++j)
        for (int i = 0; i < tx; ++i) {
            const std::size_t k = static_cast<std::size_t>(j) * tx + i;
            const auto [least, most] = background.range(tile_rect(i, j));
            const float reach = sign > 0 ? high[k] - least : most - low[k];
            // A margin of float rounding (the mean, the interpolation, the difference).
            const float slack = 1e-5f * (std::fabs(high[k]) + std::fabs(low[k]) + std::fabs(most) + std::fabs(least));
            selected.at<unsigned char>(j, i) = whole || reach > screen_threshold - slack ? 1 : 0;
        }
    cv::Mat tile_labels, tile_stats, tile_centroids;
    const int groups = cv::connectedComponentsWithStats(selected, tile_labels, tile_stats, tile_centroids, 8, CV_32S);

    // The signal in the selected tiles: the smoothed frame less its background (its
    // negative for dark spheres; for rings, the 3 x 3 mean of its magnitude).
    w.signal.create(rows, cols, CV_32F);
    cv::Mat& diff = ring ? w.smooth : w.signal;
    diff.create(rows, cols, CV_32F);
    std::vector<BlockSum<T>> sums(static_cast<std::size_t>(cols)), column;
    std::vector<float> level(static_cast<std::size_t>(cols));
    const float sign_f = static_cast<float>(sign);
    for (int j = 0; j < ty; ++j)
        for (int i = 0; i < tx; ++i) {
            if (!selected.at<unsigned char>(j, i)) continue;
            int end = i + 1;  // a run of selected tiles along the row, in one go
            while (end < tx && selected.at<unsigned char>(j, end)) ++end;
            const cv::Rect run = tile_rect(i, j) | tile_rect(end - 1, j);
            for (int r = run.y; r < run.y + run.height; ++r) {
                block_sums(work, r, run.x, run.x + run.width, column, sums.data());
                background.row(r, run.x, run.x + run.width, level.data());
                float* out = diff.ptr<float>(r) + run.x;
                for (int c = 0; c < run.width; ++c) out[c] = sign_f * (block_mean(sums[c]) - level[c]);
            }
            i = end - 1;
        }
    if (ring) {
        static const cv::Mat third(1, box, CV_32F, cv::Scalar(1.0 / box));
        cv::absdiff(w.smooth, cv::Scalar(0), w.off);
        cv::sepFilter2D(w.off, w.signal, CV_32F, third, third);
    }
    const cv::Mat& signal = w.signal;
    if (triangle) {
        double top = 0;
        cv::minMaxLoc(signal, nullptr, &top);
        if (top > 0) {
            cv::Mat eight;
            signal.convertTo(eight, CV_8U, 255.0 / top);
            const double t = cv::threshold(eight, eight, 0, 255, cv::THRESH_BINARY | cv::THRESH_TRIANGLE);
            threshold = std::max(threshold, 0.5 * t * top / 255.0);
        }
    }

    // Each group's mask (its own tiles only) and components; seeds keyed by their
    // component's first pixel.
    std::vector<std::pair<long, Seed>> keyed;
    std::vector<Seed> seeds;
    std::vector<float> heights;
    const double min_extent = 0.6 * min_r / scale;
    const float mask_threshold = static_cast<float>(threshold);
    const double speck = 0.5 * constants::pi * min_r * min_r / (scale * scale);  // the least area of a sphere
    for (int g = 1; g < groups; ++g) {
        const cv::Rect tiles(tile_stats.at<int>(g, cv::CC_STAT_LEFT), tile_stats.at<int>(g, cv::CC_STAT_TOP),
                             tile_stats.at<int>(g, cv::CC_STAT_WIDTH), tile_stats.at<int>(g, cv::CC_STAT_HEIGHT));
        const cv::Rect window = (cv::Rect(tiles.x * tile_px, tiles.y * tile_px, tiles.width * tile_px,
                                          tiles.height * tile_px) &
                                 cv::Rect(0, 0, cols, rows));
        cv::Mat mask;
        if (whole) {
            cv::compare(signal, cv::Scalar(threshold), w.mask, cv::CMP_GT);
            if (ring) fill_holes(w.mask);
            mask = w.mask;
        } else {
            // In the frame's mask, which no other group reads while this one is labelled.
            w.mask.create(rows, cols, CV_8U);
            mask = w.mask(window);
            mask.setTo(0);
            int pixels = 0;
            for (int j = tiles.y; j < tiles.y + tiles.height; ++j)
                for (int i = tiles.x; i < tiles.x + tiles.width; ++i) {
                    if (tile_labels.at<int>(j, i) != g) continue;
                    const cv::Rect t = tile_rect(i, j);
                    for (int r = t.y; r < t.y + t.height; ++r) {
                        const float* s = signal.ptr<float>(r) + t.x;
                        unsigned char* m = mask.ptr<unsigned char>(r - window.y) + (t.x - window.x);
                        for (int c = 0; c < t.width; ++c) {
                            m[c] = s[c] > mask_threshold ? 255 : 0;
                            pixels += m[c] != 0;
                        }
                    }
                }
            if (pixels < speck) continue;  // no component of the group can be more than a speck
        }
        each_component(mask, w.pixels, w.stack, [&](std::vector<cv::Point>& pixels, cv::Rect rect) {
            // No component is skipped for its size, only specks.
            if (static_cast<double>(pixels.size()) < speck) return;
            // Its first pixel: the top row's first (the fill starts there).
            const long key = static_cast<long>(window.y + rect.y) * cols + window.x + pixels.front().x;
            rect += window.tl();
            for (cv::Point& p : pixels) p += window.tl();
            seeds.clear();
            component_seeds(pixels, rect, signal, threshold, contrast, min_extent, scale, sign, heights, seeds);
            for (const Seed& s : seeds) keyed.emplace_back(key, s);
        });
    }
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    seeds.clear();
    for (const auto& entry : keyed) seeds.push_back(entry.second);
    return {contrast, std::move(seeds), mean_background, raw_sd};
}

// Segmentation at half resolution (2 x 2 means: half the noise at a quarter of the cost)
// unless the smallest sphere would shrink below 1.5 px; at full resolution the frame's own
// pixels are read.
Segmentation segment(const FrameView& frame, const Level& raw_level, const otf_vision_options& options, bool screen,
                     Workspace& w) {
    if (options.min_radius_px >= 3.0) {
        half_resolution(frame, w.work);
        const Plane<float> half{w.work.data, w.work.step, w.work.cols, w.work.rows};
        return segment_plane(half, 2, raw_level, options, screen, w);
    }
    const auto* data = static_cast<const unsigned char*>(frame.pixels);
    if (frame.pixel_format == OTF_PIXEL_GRAY8)
        return segment_plane(Plane<unsigned char>{data, frame.stride_bytes, frame.width, frame.height}, 1, raw_level,
                             options, screen, w);
    return segment_plane(Plane<std::uint16_t>{data, frame.stride_bytes, frame.width, frame.height}, 1, raw_level,
                         options, screen, w);
}

}  // namespace

Detector::Detection Detector::detect_in(const FrameView& raw, const Prior* prior) {
    // Medians, which a few per cent of impulses do not move.
    // A tracked region keeps the noise of its last fresh detection: the same camera's pixels.
    const Level raw_level = prior != nullptr ? prior->level : robust_level(raw);
    Workspace& w = workspace_;
    const FrameView frame = raw.pixel_format == OTF_PIXEL_GRAY8
                                ? without_impulses<unsigned char>(raw, raw_level.sd, raw_level.median, w)
                                : without_impulses<std::uint16_t>(raw, raw_level.sd, raw_level.median, w);
    const double min_r = options_.min_radius_px, max_r = options_.max_radius_px;

    // A tracked sphere (otf_vision_detect_roi) starts where the last frame's fit ended;
    // otherwise the frame is segmented.
    Segmentation segmentation;
    if (prior != nullptr) {
        segmentation = {prior->contrast, {prior->seed}, prior->background, prior->raw_sd};
    } else {
        segmentation = segment(frame, raw_level, options_, screen_, w);
    }
    const int contrast = segmentation.contrast;
    std::vector<Seed>& seeds = segmentation.seeds;
    const double background = segmentation.background, raw_sd = segmentation.raw_sd;
    const double sign = contrast == OTF_CONTRAST_DARK ? -1.0 : 1.0;

    const int n = static_cast<int>(seeds.size());
    const Grid grid(seeds, 2.0 * max_r + 8.0);
    // The fit sees the seed's extent and 3 px more: its edge and 3 PSF s.d. past it.
    auto window = [&](const Seed& s) { return s.extent + 3.0; };
    // The discs of other seeds, left out of a seed's radial-symmetry window.
    auto others_of = [&](int i) {
        std::vector<Exclusion> others;
        grid.near(seeds[i].x, seeds[i].y, window(seeds[i]) + max_r + 1.0, [&](int j) {
            // A ring's whole image is its extent; a disc's neighbour keeps its edge pixels.
            const double r = (contrast == OTF_CONTRAST_RING ? 1.05 : 0.9) * seeds[j].extent;
            if (j != i && std::hypot(seeds[j].x - seeds[i].x, seeds[j].y - seeds[i].y) < window(seeds[i]) + r)
                others.push_back({seeds[j].x, seeds[j].y, r});
        });
        return others;
    };
    // Profile-free centres: radial symmetry about each seed (a tracked sphere's fit is
    // already better; without a fit the brightness centre below is).
    const bool radial = options_.refine == OTF_REFINE_RADIAL && contrast != OTF_CONTRAST_RING;
    for (int i = 0; i < n && prior == nullptr && !radial; ++i) {
        const Centre c = radial_symmetry_centre(frame, seeds[i].x, seeds[i].y, window(seeds[i]), others_of(i));
        if (c.ok && std::hypot(c.x - seeds[i].x, c.y - seeds[i].y) < 0.5 * seeds[i].extent + 1.0)
            seeds[i].x = c.x, seeds[i].y = c.y;
    }

    std::vector<otf_sphere> found;
    std::vector<double> sd_amplitude;
    auto record = [&](double x, double y, double radius, double amplitude, double bg, double sigma,
                      double sd_xy, double sd_r, double sd_a, int model, int flags, double quality,
                      int neighbours) {
        otf_sphere s{};
        s.struct_size = sizeof s;
        s.kind = OTF_SPHERE_UNKNOWN;
        s.neighbours = neighbours;
        s.x_px = x;
        s.y_px = y;
        s.radius_px = radius;
        s.x_um = x * options_.pixel_size_um;
        s.y_um = y * options_.pixel_size_um;
        s.radius_um = radius * options_.pixel_size_um;
        s.amplitude = amplitude;
        s.intensity = amplitude * constants::pi * radius * radius * (model == OTF_MODEL_DOME ? 2.0 / 3.0 : 1.0);
        s.background = bg;
        s.psf_sigma_px = sigma;
        // A standard error as large as the sphere is no measurement.
        if (!(sd_xy < radius) || !(sd_r < radius)) {
            sd_xy = sd_r = std::numeric_limits<double>::quiet_NaN();
            flags |= OTF_SPHERE_NO_SIGMA;
        }
        s.sigma_px = sd_xy;
        s.sigma_radius_px = sd_r;
        if (x - radius < -0.5 || y - radius < -0.5 || x + radius > frame.width - 0.5 ||
            y + radius > frame.height - 0.5)
            flags |= OTF_SPHERE_AT_EDGE;
        s.model = model;
        s.flags = flags;
        s.quality = quality;
        found.push_back(s);
        sd_amplitude.push_back(sd_a);
    };
    auto in_range = [&](double r) {
        return r >= min_r - std::max(0.5, 0.1 * min_r) && r <= max_r + std::max(0.5, 0.1 * max_r);
    };
    auto in_frame = [&](double x, double y) {
        return x >= -0.5 && y >= -0.5 && x <= frame.width - 0.5 && y <= frame.height - 0.5;
    };

    if (contrast == OTF_CONTRAST_RING) {
        // Rings: no profile is modelled. The centre is radial symmetry's; the radius is the
        // edge between the centre and the ring.
        // Largest first, each left clear of the rings already accepted and of seeds of its
        // own size (a touching neighbour), not of smaller ones: a fragment (a bacterium's
        // tail, texture) must not hide the bead it lies against.
        std::vector<int> by_size(static_cast<std::size_t>(n));
        std::iota(by_size.begin(), by_size.end(), 0);
        std::sort(by_size.begin(), by_size.end(), [&](int a, int b) { return seeds[a].extent > seeds[b].extent; });
        std::vector<Exclusion> accepted;
        for (int i : by_size) {
            std::vector<Exclusion> others;
            for (const Exclusion& e : accepted)
                if (std::hypot(e.x - seeds[i].x, e.y - seeds[i].y) < e.radius + window(seeds[i]) + 6.0) others.push_back(e);
            // Only the neighbours that can reach a pixel read here: the centre moves at most a
            // window in each of radial symmetry's two passes, and the edge is traced to the
            // seed's extent + 6 px about it. (A frame of texture gives hundreds of small seeds
            // in the grid's reach, each tested against every pixel.)
            const double reach = 2.0 * window(seeds[i]) + seeds[i].extent + 6.0;
            grid.near(seeds[i].x, seeds[i].y, 2.0 * window(seeds[i]) + 2.0 * max_r, [&](int j) {
                const double r = 1.05 * seeds[j].extent;
                if (j != i && seeds[j].extent >= 0.7 * seeds[i].extent &&
                    std::hypot(seeds[j].x - seeds[i].x, seeds[j].y - seeds[i].y) < reach + r)
                    others.push_back({seeds[j].x, seeds[j].y, r});
            });
            const Centre c = radial_symmetry_centre(frame, seeds[i].x, seeds[i].y, window(seeds[i]), others);
            const double cx = c.ok ? c.x : seeds[i].x, cy = c.ok ? c.y : seeds[i].y;
            const bool dark_centre = seeds[i].amplitude < 0 ||
                                     pixel_at(frame, std::clamp(static_cast<int>(std::lround(cx)), 0, frame.width - 1),
                                              std::clamp(static_cast<int>(std::lround(cy)), 0, frame.height - 1)) < background;
            const Edge e = ring_edge(frame, cx, cy, seeds[i].extent, seeds[i].extent + 6.0, dark_centre, background, others);
            if (!e.ok || std::fabs(e.ring - e.inside) < 5.0 * raw_sd) continue;
            // The level the edge is traced at: the background between centre and ring, else
            // halfway (as ring_edge's).
            const double level = (e.inside - background) * (e.ring - background) < 0 ? background : 0.5 * (e.inside + e.ring);
            const Circle circle = ring_circle(frame, cx, cy, seeds[i].extent, seeds[i].extent + 6.0, level, e.ring, others);
            // A ring is a ring all round: most rays cross its edge where one circle says, else
            // it is a fragment (a tail, texture, a neighbour's rim) and no sphere.
            if (!circle.ok || circle.share < 0.6 || !in_range(circle.radius) || !in_frame(circle.x, circle.y) ||
                circle.sd_radius * std::sqrt(circle.share * 48.0) > 0.15 * circle.radius)
                continue;
            record(circle.x, circle.y, circle.radius, e.inside - background, background,
                   std::numeric_limits<double>::quiet_NaN(), circle.sd_centre, circle.sd_radius,
                   std::fabs(e.ring - e.inside) / 10.0, dark_centre ? OTF_MODEL_DARK_RING : OTF_MODEL_BRIGHT_RING,
                   OTF_SPHERE_NO_FIT, circle.share, 0);
            accepted.push_back({circle.x, circle.y, 1.05 * seeds[i].extent});
        }
    } else if (radial) {
        // No fit (OTF_REFINE_RADIAL): the brightness centre about the seed, within its
        // extent and 3 px (a PSF's reach), then the edge about that centre (disc_edge:
        // radius, blur, levels). A neighbour's image is left out to its extent and half a
        // pixel (about its radius and a pixel), and brightness_centre leaves out its mirror
        // image too, so the pixels left are symmetric about the centre; the neighbour's blur
        // beyond that is not modelled, which is the error of touching spheres here (README
        // "Vision"). Leaving out more (its extent and 1.5 or 3 px) cost recall in clusters,
        // where a sphere's own disc went with its neighbours'; less (the extent alone) let
        // the neighbour's edge pull the centre.
        struct Candidate {
            Centre centre;
            DiscEdge edge;
            double sd_xy;
            int neighbours;
        };
        std::vector<Candidate> candidates(static_cast<std::size_t>(n));
        std::vector<int> by_height;
        std::vector<Exclusion> near;
        Patch patch;
        for (int i = 0; i < n; ++i) {
            const Seed& sd = seeds[i];
            const double guess = std::max(sd.extent, min_r), reach = guess + 6.0;
            near.clear();
            grid.near(sd.x, sd.y, reach + max_r + 4.0, [&](int j) {
                // A seed centred inside this one's disc is a second seed on it: not left
                // out (the dimmer answer is dropped below).
                const Seed& o = seeds[j];
                const double d2 = (o.x - sd.x) * (o.x - sd.x) + (o.y - sd.y) * (o.y - sd.y);
                const double far = reach + 3.0 + o.extent + 0.5, same = 0.5 * guess;
                if (j == i || d2 >= far * far || d2 <= same * same) return;
                near.push_back({o.x, o.y, o.extent + 0.5});
            });
            // The centre moves by 3 px at most (in the pixels the patch spans).
            make_patch(frame, sd.x, sd.y, reach + 3.0, near, patch);
            const Centre c = brightness_centre(patch, sd.x, sd.y, guess + 3.0, background, sign);
            if (!c.ok || std::hypot(c.x - sd.x, c.y - sd.y) > 3.0) continue;
            const DiscEdge e = disc_edge(patch, c.x, c.y, guess, reach, background);
            const double amplitude = e.plateau - e.background;
            // A sphere stands out of the raw noise (floored at half a level), lies in the
            // frame and the radius range, and most of its edge is where the profile says.
            if (!e.ok || !(sign * amplitude > 3.0 * std::max(raw_sd, 0.5)) || !in_range(e.radius) ||
                !in_frame(c.x, c.y) || e.share < 0.5)
                continue;
            // The noise of a pixel: the background's, and on the disc the plateau's (shot
            // noise), linear in between.
            const double noise_var = raw_sd * raw_sd;
            const double sd_xy =
                brightness_centre_sd(patch, c.x, c.y, guess + 3.0, background, sign, noise_var,
                                     std::isfinite(e.inner_sd) ? (e.inner_sd * e.inner_sd - noise_var) / std::fabs(amplitude) : 0.0);
            candidates[i] = {c, e, sd_xy, static_cast<int>(near.size())};
            by_height.push_back(i);
        }
        // Spheres in one plane do not overlap: of two discs closer than 0.7 of their radii's
        // sum, the fainter is a second seed on one sphere, or the neck between two touching
        // ones (a seed there finds the two edges' light), and is dropped.
        auto height = [&](int i) { return sign * (candidates[i].edge.plateau - candidates[i].edge.background); };
        std::sort(by_height.begin(), by_height.end(), [&](int a, int b) { return height(a) > height(b); });
        std::vector<char> kept_seed(static_cast<std::size_t>(n), 0);
        for (int i : by_height) {
            const Candidate& a = candidates[i];
            bool overlaps = false;
            grid.near(seeds[i].x, seeds[i].y, a.edge.radius + 1.1 * max_r + 8.0, [&](int j) {
                if (!kept_seed[j]) return;
                const Candidate& b = candidates[j];
                const double d = std::hypot(a.centre.x - b.centre.x, a.centre.y - b.centre.y);
                overlaps = overlaps || d < 0.7 * (a.edge.radius + b.edge.radius);
            });
            if (overlaps) continue;
            kept_seed[i] = 1;
            const DiscEdge& e = a.edge;
            record(a.centre.x, a.centre.y, e.radius, e.plateau - e.background, e.background, e.sigma, a.sd_xy,
                   e.sd_radius, e.sd_plateau, sign < 0 ? OTF_MODEL_DARK_DISC : OTF_MODEL_BRIGHT_DISC,
                   OTF_SPHERE_NO_FIT | (std::isnan(a.sd_xy) || std::isnan(e.sd_radius) ? OTF_SPHERE_NO_SIGMA : 0),
                   e.share, a.neighbours);
        }
    } else {
        constexpr double start_sigma = 1.2;  // the fit's starting PSF s.d.
        // A disc's height in units of the raw noise (floored at half a level).
        auto height_in_noise = [&](const Disc& c) { return sign * c.amplitude / std::max(raw_sd, 0.5); };
        // A sphere must stand out of the raw noise, lie in the frame and in the radius range
        // (give or take 10 % or 0.5 px: a bead at the range's end is not dropped for noise).
        auto plausible = [&](const Disc& c) {
            return height_in_noise(c) > 3.0 && in_range(c.radius) && in_frame(c.x, c.y) && c.sigma < c.radius;
        };
        auto start_of = [&](int i) {
            const Seed& sd = seeds[i];
            return Disc{sd.x, sd.y, std::max(sd.extent, min_r), sign * std::max(std::fabs(sd.amplitude), 1e-6),
                        start_sigma, false};
        };
        // Spheres whose fit windows overlap are fitted together (union-find over the seeds,
        // neighbours from the grid).
        std::vector<int> parent(static_cast<std::size_t>(n));
        std::iota(parent.begin(), parent.end(), 0);
        for (int i = 0; i < n; ++i)
            grid.near(seeds[i].x, seeds[i].y, window(seeds[i]) + max_r + 4.0, [&](int j) {
                if (j <= i) return;
                // Images that overlap (within a PSF's reach), not merely windows.
                const double reach = seeds[i].extent + seeds[j].extent + 3.0;
                const double dx = seeds[i].x - seeds[j].x, dy = seeds[i].y - seeds[j].y;
                if (dx * dx + dy * dy < reach * reach) parent[find_root(parent, i)] = find_root(parent, j);
            });
        auto keep = [&](const GroupFit& fit, std::size_t k, int neighbours) {
            const DiscFit& d = fit.discs[k];
            const Disc& c = d.disc;
            record(c.x, c.y, c.radius, c.amplitude, fit.background, c.sigma,
                   std::sqrt(0.5 * (d.sd_x * d.sd_x + d.sd_y * d.sd_y)), d.sd_radius, d.sd_amplitude,
                   c.dome ? OTF_MODEL_DOME : (sign < 0 ? OTF_MODEL_DARK_DISC : OTF_MODEL_BRIGHT_DISC),
                   std::isnan(d.sd_x) || std::isnan(d.sd_radius) ? OTF_SPHERE_NO_SIGMA : 0, d.quality, neighbours);
        };
        // A bright single sphere whose residuals show a dome (a volume-dyed sphere: the
        // centre above the disc's plateau and the outer part below it, by more than 4
        // standard errors) is fitted as a dome too, and the profile with the smaller
        // residual is kept.
        auto dome_if_better = [&](GroupFit fit, const std::vector<double>& windows, const std::vector<Disc>& fixed) {
            if (sign < 0 || fit.discs.size() != 1 || !fit.converged) return fit;
            const Disc& d = fit.discs[0].disc;
            // A dome fitted as a disc comes out small and strongly blurred; a disc of a
            // real PSF (s.d. about a pixel) at R >= 7 px does not.
            if (d.radius < 3.0 || d.sigma < 0.15 * d.radius) return fit;
            Disc start = d;
            start.dome = true;
            start.radius = d.radius + d.sigma;
            start.sigma = std::max(0.5, 0.5 * d.sigma);
            const GroupFit dome = fit_discs(frame, {start}, windows, fit.background, fixed);
            return dome.converged && dome.ssr < fit.ssr && plausible(dome.discs[0].disc) ? dome : fit;
        };
        // Fits `members` jointly; a spurious seed spoils its group's fit, so the seeds whose
        // discs are implausible, or else the weakest, are dropped and the rest fitted again.
        // With `domes`, every sphere of the group is fitted as a dome from the start. With a
        // finite `frame_sigma` (the PSF, common to a frame, measured on its single spheres)
        // the blur is not fitted again: a small disc's radius and blur trade off, and fits
        // with both free wander along that valley.
        bool domes = false;
        double frame_sigma = std::numeric_limits<double>::quiet_NaN();
        // What stops a fit that is not converging: a disc no brighter than the noise, or
        // blurred beyond its radius while fainter than 30 noise s.d. (a speck whose radius
        // and blur trade off along a flat valley: on beads_large2 they were most of the
        // fits that ran to the cap). Not the radius range, nor the blur of a bright disc: a
        // 1.5-2 px bead's fit crosses them on its way to R^2 0.98.
        const std::function<bool(const Disc&)> worth_fitting = [&](const Disc& c) {
            const double height = height_in_noise(c);
            return height > 3.0 && !(c.sigma >= c.radius && height < 30.0);
        };
        auto fit_group = [&](std::vector<int> members, const std::vector<Disc>& fixed,
                             const std::vector<Exclusion>& excluded, const Disc* from = nullptr) {
            GroupFit fit;
            std::vector<double> windows;
            while (!members.empty()) {
                std::vector<Disc> start;
                windows.clear();
                for (int i : members) {
                    start.push_back(from != nullptr && members.size() == 1 ? *from : start_of(i));
                    if (from == nullptr) {
                        start.back().dome = domes;
                        if (std::isfinite(frame_sigma)) start.back().sigma = frame_sigma, start.back().fixed_sigma = true;
                    }
                    windows.push_back(window(seeds[i]));
                }
                fit = fit_discs(frame, start, windows, background, fixed, excluded, worth_fitting);
                std::vector<int> kept_members;
                for (std::size_t k = 0; k < members.size(); ++k)
                    if (fit.converged && plausible(fit.discs[k].disc)) kept_members.push_back(members[k]);
                if (kept_members.size() == members.size()) break;
                if (kept_members.empty() || !fit.converged) {
                    kept_members = members;
                    kept_members.erase(std::min_element(kept_members.begin(), kept_members.end(),
                                                        [&](int x, int y) { return seeds[x].extent < seeds[y].extent; }));
                }
                members = kept_members;
            }
            if (!members.empty() && !domes) fit = dome_if_better(fit, windows, fixed);
            return std::make_pair(members, fit);
        };
        // Small groups (touching pairs, triples) are fitted jointly. A crowd is fitted seed by
        // seed, twice: the second time with its neighbours' first fits in the model, so each
        // fit costs O(its window) and a crowd O(spheres).
        constexpr std::size_t max_joint_discs = 4;
        std::vector<std::vector<int>> groups(static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) groups[find_root(parent, i)].push_back(i);
        std::vector<Disc> first(static_cast<std::size_t>(n));
        std::vector<char> fitted(static_cast<std::size_t>(n), 0);
        // Single spheres first: the share of them that are domes decides the profile of the
        // touching groups, whose joint fits would not tell the two apart.
        // One profile for the frame: the singles that chose the minority's are fitted again
        // with the majority's, so that their brightnesses compare (plateau or peak).
        std::vector<std::pair<int, GroupFit>> single_fits;
        std::size_t single_domes = 0;
        for (const std::vector<int>& members : groups) {
            if (members.size() != 1) continue;
            const auto [kept, fit] = fit_group(members, {}, {}, prior != nullptr ? &prior->disc : nullptr);
            if (kept.empty()) continue;
            single_fits.emplace_back(members[0], fit);
            single_domes += fit.discs[0].disc.dome;
        }
        domes = !single_fits.empty() && 2 * single_domes > single_fits.size();
        for (auto& [i, fit] : single_fits) {
            if (fit.discs[0].disc.dome != domes) {
                Disc start = fit.discs[0].disc;
                start.dome = domes;
                const auto [kept, refit] = fit_group({i}, {}, {}, &start);
                if (!kept.empty() && refit.discs[0].disc.dome == domes) fit = refit;
            }
            keep(fit, 0, 0);
        }
        frame_sigma = median_sigma(single_fits);
        for (const std::vector<int>& members : groups) {
            if (members.size() < 2) continue;
            if (members.size() <= max_joint_discs) {
                const auto [kept, fit] = fit_group(members, {}, {});
                for (std::size_t k = 0; k < kept.size(); ++k) keep(fit, k, static_cast<int>(kept.size()) - 1);
                continue;
            }
            // First alone, its neighbours' images (to their edges) left out of its window.
            for (int i : members) {
                std::vector<Exclusion> near;
                for (const Exclusion& e : others_of(i)) near.push_back({e.x, e.y, e.radius / 0.9 + 1.0});
                const auto [kept, fit] = fit_group({i}, {}, near);
                if (!kept.empty()) first[i] = fit.discs[0].disc, fitted[i] = 1;
            }
            // Then twice more with the neighbours' latest fits in the model (Jacobi
            // iterations: each sphere's fit is the better for its neighbours' being better).
            for (int i : members)
                if (fitted[i] && std::isfinite(frame_sigma) && !first[i].dome)
                    first[i].sigma = frame_sigma, first[i].fixed_sigma = true;
            std::vector<GroupFit> last(static_cast<std::size_t>(n));
            std::vector<int> modelled(static_cast<std::size_t>(n), 0);  // neighbours in the model
            for (int round = 0; round < 2; ++round) {
                std::vector<Disc> next = first;
                for (int i : members) {
                    if (!fitted[i]) continue;
                    std::vector<Disc> fixed;
                    grid.near(seeds[i].x, seeds[i].y, window(seeds[i]) + max_r + 4.0, [&](int j) {
                        if (j != i && fitted[j] &&
                            std::hypot(first[j].x - first[i].x, first[j].y - first[i].y) <
                                window(seeds[i]) + first[j].radius + 4.0 * first[j].sigma)
                            fixed.push_back(first[j]);
                    });
                    const auto [kept, fit] = fit_group({i}, fixed, {}, &first[i]);
                    if (kept.empty()) {
                        fitted[i] = 0;
                        continue;
                    }
                    next[i] = fit.discs[0].disc;
                    last[i] = fit;
                    modelled[i] = static_cast<int>(fixed.size());
                }
                first = next;
            }
            for (int i : members)
                if (fitted[i]) keep(last[i], 0, modelled[i]);
        }
    }

    // Two seeds that converged on one sphere (a ragged mask can give two maxima) are one.
    std::vector<std::size_t> order(found.size());
    std::iota(order.begin(), order.end(), 0);
    // Ids in the order of the frame's rows: by the row of the centre pixel, then by x, so
    // that spheres side by side keep their order whatever their sub-pixel y.
    auto row_of = [](const otf_sphere& s) { return std::floor(s.y_px + 0.5); };
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return row_of(found[a]) != row_of(found[b]) ? row_of(found[a]) < row_of(found[b])
                                                    : found[a].x_px < found[b].x_px;
    });
    std::vector<otf_sphere> kept;
    std::vector<double> kept_sd;
    std::unordered_map<long, std::vector<int>> cells;
    const double cell = 2.0 * max_r + 2.0;
    for (std::size_t i : order) {
        const otf_sphere& f = found[i];
        const long cx = static_cast<long>(std::floor(f.x_px / cell)), cy = static_cast<long>(std::floor(f.y_px / cell));
        bool duplicate = false;
        for (long y = cy - 1; y <= cy + 1 && !duplicate; ++y)
            for (long x = cx - 1; x <= cx + 1 && !duplicate; ++x) {
                const auto it = cells.find(x * 1000003L + y);
                if (it == cells.end()) continue;
                for (int k : it->second) {
                    const double dx = kept[k].x_px - f.x_px, dy = kept[k].y_px - f.y_px;
                    duplicate = duplicate || dx * dx + dy * dy < 0.25 * kept[k].radius_px * kept[k].radius_px;
                }
            }
        if (duplicate) continue;
        cells[cx * 1000003L + cy].push_back(static_cast<int>(kept.size()));
        kept.push_back(f);
        kept_sd.push_back(sd_amplitude[i]);
        kept.back().id = static_cast<int32_t>(kept.size());
    }

    if (options_.classify_channel == OTF_CLASSIFY_INTENSITY) {
        std::vector<double> brightness;
        for (const otf_sphere& s : kept) brightness.push_back(std::fabs(s.amplitude));
        const std::vector<int> kinds = split_by_brightness(brightness, kept_sd, options_.class_contrast);
        for (std::size_t i = 0; i < kept.size(); ++i) kept[i].kind = kinds[i];
    }
    return {kept, raw_level, raw_sd};
}

std::size_t Detector::detect(const FrameView& frame) {
    check_frame(frame);
    tracked_.reset();
    spheres_ = detect_in(frame, nullptr).spheres;
    width_ = frame.width;
    height_ = frame.height;
    return spheres_.size();
}

namespace {

// Where the next frame's fit of a tracked sphere starts: the sphere as found.
Prior prior_of(const otf_sphere& s, const Level& level, double raw_sd) {
    const bool ring = s.model == OTF_MODEL_DARK_RING || s.model == OTF_MODEL_BRIGHT_RING;
    Prior p;
    p.contrast = ring ? OTF_CONTRAST_RING : s.model == OTF_MODEL_DARK_DISC ? OTF_CONTRAST_DARK : OTF_CONTRAST_BRIGHT;
    // The segmentation's reach at a disc's edge (its half-height mask) is the radius and
    // about half a pixel.
    p.seed = {s.x_px, s.y_px, s.radius_px + 0.5, s.amplitude};
    p.background = s.background;
    p.level = level;
    p.raw_sd = raw_sd;
    p.disc = {s.x_px, s.y_px, s.radius_px, s.amplitude, ring ? 1.0 : s.psf_sigma_px, s.model == OTF_MODEL_DOME, false};
    return p;
}

}  // namespace

std::size_t Detector::detect_roi(const FrameView& frame, const otf_vision_roi& roi) {
    check_frame(frame);
    if (roi.reserved0 != 0) throw Error(OTF_E_INVALID_ARG, "otf_vision_roi.reserved0 must be zero");
    if (roi.single_sphere != 0 && roi.single_sphere != 1)
        throw Error(OTF_E_INVALID_ARG, "single_sphere is " + std::to_string(roi.single_sphere) + "; it must be 0 or 1");
    const std::int32_t width = roi.width == 0 ? frame.width - roi.x : roi.width;
    const std::int32_t height = roi.height == 0 ? frame.height - roi.y : roi.height;
    if (roi.x < 0 || roi.y < 0 || width < 1 || height < 1 || width > frame.width - roi.x ||
        height > frame.height - roi.y)
        throw Error(OTF_E_INVALID_ARG, "the region " + std::to_string(width) + " x " + std::to_string(height) +
                                           " at (" + std::to_string(roi.x) + ", " + std::to_string(roi.y) +
                                           ") does not lie inside the " + std::to_string(frame.width) + " x " +
                                           std::to_string(frame.height) + " frame");
    const FrameView view{static_cast<const unsigned char*>(frame.pixels) +
                             static_cast<std::size_t>(roi.y) * frame.stride_bytes +
                             static_cast<std::size_t>(roi.x) * bytes_per_pixel(frame.pixel_format),
                         width, height, frame.stride_bytes, frame.pixel_format};
    const Region region{roi.x, roi.y, width, height, frame.pixel_format};
    Detection detection;
    std::vector<otf_sphere>& found = detection.spheres;
    if (roi.single_sphere == 1 && tracked_ && tracked_->region == region) {
        // Followed from the last frame; a fit that ends further from its start than radial
        // symmetry may move a seed (half the reach and a pixel) has lost the sphere, and the
        // region is detected afresh.
        const Prior& prior = tracked_->prior;
        detection = detect_in(view, &prior);
        if (found.size() != 1 ||
            !(std::hypot(found[0].x_px - prior.seed.x, found[0].y_px - prior.seed.y) < 0.5 * prior.seed.extent + 1.0))
            found.clear();
    }
    tracked_.reset();
    if (found.empty()) {
        detection = detect_in(view, nullptr);
        if (roi.single_sphere == 1 && found.size() > 1) {
            // The one sphere of the region: the one nearest its centre (the beam's).
            const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
            const auto nearest = std::min_element(found.begin(), found.end(), [&](const otf_sphere& a, const otf_sphere& b) {
                return std::hypot(a.x_px - cx, a.y_px - cy) < std::hypot(b.x_px - cx, b.y_px - cy);
            });
            found = {*nearest};
            found[0].id = 1;
        }
    }
    if (roi.single_sphere == 1 && found.size() == 1) tracked_ = Tracked{region, prior_of(found[0], detection.level, detection.raw_sd)};
    for (otf_sphere& s : found) {
        s.x_px += roi.x;
        s.y_px += roi.y;
        s.x_um = s.x_px * options_.pixel_size_um;
        s.y_um = s.y_px * options_.pixel_size_um;
    }
    spheres_ = std::move(found);
    width_ = frame.width;
    height_ = frame.height;
    return spheres_.size();
}

void Detector::classify_fluorescence(const FrameView& frame) {
    cv::Mat half;
    half_resolution(frame, half);
    if (width_ == 0)
        throw Error(OTF_E_INVALID_ARG, "no frame has been detected yet: call otf_vision_detect "
                                       "on the detection frame first");
    if (frame.width != width_ || frame.height != height_)
        throw Error(OTF_E_INVALID_ARG,
                    "the fluorescence frame is " + std::to_string(frame.width) + " x " +
                        std::to_string(frame.height) + "; the detection frame was " +
                        std::to_string(width_) + " x " + std::to_string(height_));
    const Level level = robust_level(half);
    const double raw_sd = 2.0 * level.sd;
    // The glow of each sphere: the mean over its inner disc (0.7 R, clear of the blurred
    // edge and of touching neighbours) above the frame's background, and its s.d.
    std::vector<double> glow, sd;
    for (const otf_sphere& s : spheres_) {
        const double reach = 0.7 * s.radius_px;
        double sum = 0, n = 0;
        for (int r = std::max(0, static_cast<int>(std::floor(s.y_px - reach)));
             r <= std::min(frame.height - 1, static_cast<int>(std::ceil(s.y_px + reach))); ++r)
            for (int c = std::max(0, static_cast<int>(std::floor(s.x_px - reach)));
                 c <= std::min(frame.width - 1, static_cast<int>(std::ceil(s.x_px + reach))); ++c) {
                const double dx = c - s.x_px, dy = r - s.y_px;
                if (dx * dx + dy * dy > reach * reach) continue;
                sum += pixel_at(frame, c, r);
                n += 1;
            }
        glow.push_back(n > 0 ? sum / n - level.median : 0.0);
        sd.push_back(std::max(raw_sd, 0.5) / std::sqrt(std::max(n, 1.0)));
    }
    std::vector<int> kinds = split_by_brightness(glow, sd, options_.class_contrast);
    // No two classes: each sphere is what its own glow says - clearly above the background
    // (5 s.d.) an anchor, indistinguishable from it (under 2 s.d.) mobile.
    const bool split = std::any_of(kinds.begin(), kinds.end(),
                                   [](int k) { return k != OTF_SPHERE_UNKNOWN; });
    for (std::size_t i = 0; i < spheres_.size(); ++i) {
        if (!split) {
            if (glow[i] > 5.0 * sd[i]) kinds[i] = OTF_SPHERE_ANCHOR;
            else if (glow[i] < 2.0 * sd[i]) kinds[i] = OTF_SPHERE_MOBILE;
        } else if (glow[i] < 2.0 * sd[i]) {
            kinds[i] = OTF_SPHERE_MOBILE;
        }
        spheres_[i].kind = kinds[i];
    }
}

}  // namespace otf::vision
