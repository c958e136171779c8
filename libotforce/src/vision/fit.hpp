// Sub-pixel refinement: a least-squares fit of blurred discs (vision/model.hpp) over a
// common background, jointly for spheres whose images overlap.
#pragma once

#include <vector>

#include "vision/frame.hpp"

namespace otf::vision {

struct Disc {
    double x, y, radius, amplitude, sigma;
};

struct DiscFit {
    Disc disc;
    double sd_x, sd_y, sd_radius, sd_amplitude;
};

struct GroupFit {
    std::vector<DiscFit> discs;
    double background;
    bool converged;
};

// Fits `start` (one or more discs) and a constant background to the frame, over
// the pixels within `window_px[k]` of disc k's starting centre. Levenberg-Marquardt with
// the analytic Jacobian: a Gauss-Newton solve with Eigen, which for this smooth,
// well-started problem takes 4-8 passes over the pixels, where a derivative-free or
// quasi-Newton NLopt run would take hundreds and miss the 10 ms frame budget.
GroupFit fit_discs(const FrameView& frame, const std::vector<Disc>& start,
                   const std::vector<double>& window_px, double background);

}  // namespace otf::vision
