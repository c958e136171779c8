// Profile-free estimates of a sphere's centre and edge: the centre of radial symmetry
// (Parthasarathy, Nature Methods 9, 724 (2012)) and the edge of the azimuthally averaged
// profile. They seed the profile fits, and are the answer where no profile is modelled
// (rings: bright-field defocus, physics.md section 9).
#pragma once

#include <vector>

#include "vision/frame.hpp"

namespace otf::vision {

// A disc of the frame that belongs to another sphere (its pixels are left out).
struct Exclusion {
    double x, y, radius;
};

struct Centre {
    double x, y;
    double sd;  // standard error of each coordinate (sandwich estimate), NaN if none
    bool ok;
};

// The point closest, in the weighted least-squares sense, to every line through a
// half-pixel point along the local intensity gradient, the weights |grad I|^2 over the
// distance to the start (Parthasarathy's). Over the pixels within window_px of the start,
// outside `others`; run twice, the second time about the first answer.
Centre radial_symmetry_centre(const FrameView& frame, double x, double y, double window_px,
                              const std::vector<Exclusion>& others);

struct Edge {
    double radius;
    double inside;      // mean level inside half the radius
    double ring;        // the ring's extreme level
    bool ok;
};

// The edge of a ring image about (x, y): the azimuthally averaged profile out to reach_px
// in 0.5 px bins, its ring (the extreme beyond 0.4 of `guess_px`, a maximum for a dark
// centre) and the radius, inside that ring, where the profile crosses the background
// (or, when centre and ring lie on one side of it, halfway between their levels). For the
// rendered ring model with ring_ratio 1 that is the radius whatever the blur.
Edge ring_edge(const FrameView& frame, double x, double y, double guess_px, double reach_px,
               bool dark_centre, double background, const std::vector<Exclusion>& others);

struct Circle {
    double x, y, radius;
    double sd_centre, sd_radius;  // standard errors from the fit's residuals, NaN if none
    double share;                 // the share of the open rays whose edge the circle explains
    bool ok;
};

// The ring's edge traced along 48 rays from (x, y): on each, where the profile (bilinear,
// 0.25 px steps) crosses `level` inside the ring, whose level is `ring` (the azimuthal
// profile's, from ring_edge); rays into `others` or out of the frame are skipped, and a
// third of the rays at least must be open. A least-squares circle
// (Kasa's algebraic fit, refitted once without the points beyond 3 robust s.d.) through
// the crossings gives the centre and radius independently of the interior, which in
// bright field holds texture (a bacterium on the bead) that pulls radial symmetry.
Circle ring_circle(const FrameView& frame, double x, double y, double guess_px, double reach_px,
                   double level, double ring, const std::vector<Exclusion>& others);

}  // namespace otf::vision
