// Sub-pixel refinement: a least-squares fit of blurred discs (vision/model.hpp) over a
// common background, jointly for spheres whose images overlap.
#pragma once

#include <functional>
#include <vector>

#include "vision/frame.hpp"
#include "vision/radial.hpp"

namespace otf::vision {

// One sphere's image: a blurred disc, or a blurred dome (vision/model.hpp), of signed
// amplitude (negative: a dark sphere).
struct Disc {
    double x, y, radius, amplitude, sigma;
    bool dome = false;
    bool fixed_sigma = false;  // the blur is known (the frame's), not fitted
};

// The model's value at distance rho from a sphere's centre, per unit amplitude.
double profile_at(const Disc& d, double rho);

struct DiscFit {
    Disc disc;
    double sd_x, sd_y, sd_radius, sd_amplitude;  // NaN when the fit cannot give one
    double quality;  // R^2 over the pixels nearest this disc
};

struct GroupFit {
    std::vector<DiscFit> discs;
    double background;
    double ssr;  // residual sum of squares
    bool converged;
};

// Fits `start` (one or more discs) and a constant background to the frame, over
// the pixels within `window_px[k]` of disc k's starting centre; `fixed` discs (fitted
// neighbours) are part of the model but not fitted; pixels inside an `excluded` disc (a
// neighbour not modelled) are left out. Levenberg-Marquardt with
// the analytic Jacobian: a Gauss-Newton solve with Eigen, which for this smooth,
// well-started problem takes 4-8 passes over the pixels, where a derivative-free or
// quasi-Newton NLopt run would take hundreds and miss the 10 ms frame budget.
// A fit not converged after 12 passes (a sphere's takes 3-9) stops when one of its discs
// fails `plausible`: it is no sphere yet and would rarely become one in the passes left.
GroupFit fit_discs(const FrameView& frame, const std::vector<Disc>& start,
                   const std::vector<double>& window_px, double background,
                   const std::vector<Disc>& fixed = {}, const std::vector<Exclusion>& excluded = {},
                   const std::function<bool(const Disc&)>& plausible = {});

}  // namespace otf::vision
