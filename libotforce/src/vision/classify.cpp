#include "vision/classify.hpp"

#include <algorithm>
#include <cmath>

#include "otforce/vision.h"

namespace otf::vision {

std::vector<int> split_by_brightness(const std::vector<double>& brightness,
                                     const std::vector<double>& sd, double contrast) {
    std::vector<int> kinds(brightness.size(), OTF_SPHERE_UNKNOWN);
    std::vector<double> sorted;
    for (double b : brightness)
        if (b > 0.0 && std::isfinite(b)) sorted.push_back(b);
    std::sort(sorted.begin(), sorted.end());
    double best_ratio = 0.0, line = 0.0;
    for (std::size_t i = 1; i < sorted.size(); ++i) {
        const double ratio = sorted[i] / sorted[i - 1];
        if (ratio > best_ratio) {
            best_ratio = ratio;
            line = std::sqrt(sorted[i] * sorted[i - 1]);  // the geometric midpoint
        }
    }
    if (best_ratio < contrast) return kinds;
    for (std::size_t i = 0; i < brightness.size(); ++i) {
        const double b = brightness[i];
        if (!(b > 0.0) || !std::isfinite(b) || std::fabs(b - line) < 3.0 * sd[i]) continue;
        kinds[i] = b > line ? OTF_SPHERE_ANCHOR : OTF_SPHERE_MOBILE;
    }
    return kinds;
}

}  // namespace otf::vision
