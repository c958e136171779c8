// Profile-free estimates of a sphere's centre and edge: the centre of radial symmetry
// (Parthasarathy, Nature Methods 9, 724 (2012)), the brightness centre, and the edge of the
// azimuthally averaged profile. They seed the profile fits, and are the answer where no
// profile is fitted (rings: bright-field defocus; discs with OTF_REFINE_RADIAL; physics.md
// section 9).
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

// A window of the frame for the estimates below, NaN where a pixel is left out (inside an
// exclusion, or off the frame): the exclusions are tested once per sphere, however many
// passes read it.
struct Patch {
    int c0, r0, cols, rows;
    std::vector<float> values;
    float at(int c, int r) const {
        if (c < c0 || r < r0 || c >= c0 + cols || r >= r0 + rows) return std::nanf("");
        return values[static_cast<std::size_t>(r - r0) * cols + (c - c0)];
    }
};

// The frame's pixels in the square within reach_px of (x, y), into `patch` (its buffer
// reused: a crowded frame makes one per seed, 1000-2700 of them).
void make_patch(const FrameView& frame, double x, double y, double reach_px, const std::vector<Exclusion>& others,
                Patch& patch);

struct DiscEdge {
    double radius, sd_radius;  // NaN sd_radius: fewer than 4 sectors crossed the edge
    double plateau;            // the disc's level: the mean inside half of guess_px
    double inner_sd;           // those pixels' s.d. (the noise on the plateau)
    double sd_plateau;         // the plateau's standard error
    double background;         // the annulus beyond the edge
    double sigma;              // the edge's blur from its slope, NaN if the slope is flat
    double share;              // of the open sectors, those whose edge lies within 0.15 R (0.5 px) of R
    bool ok;
};

// The edge of a blurred disc about (x, y) without a profile fit (physics.md section 9):
// the azimuthally averaged profile out to reach_px in 0.5 px bins, in 8 sectors as well;
// the background is the mean of the pixels beyond guess_px + 3 (`background` when fewer
// than 8 are read), the plateau the mean inside half of guess_px (at least 1 px), and the
// edge where the profile crosses their midpoint, interpolated linearly. For a disc of
// radius R blurred by a Gaussian of s.d. s the midpoint lies at u = 0, rho = R - s^2/(2R)
// (vision/model.hpp), and the slope there is A phi(0) / s: so s comes from the slope and
// R from the crossing. The crossings of the sectors whose edge zone (to guess_px + 2) is
// not a third left out give the radius's standard error (their s.d. over sqrt(count)) and
// the share that agree (0 with fewer than 3 such sectors).
DiscEdge disc_edge(const Patch& patch, double x, double y, double guess_px, double reach_px, double background);

// The centre of a disc's brightness less `background` within mask_px of the estimate,
// recentred until it moves less than 0.01 px (at most 4 times): the centroid of Crocker and
// Grier (J. Colloid Interface Sci. 179, 298 (1996)), trackpy's. A pixel counts only if the
// pixel nearest its mirror image through the estimate is read too, so a left-out region
// removes pixels symmetrically and biases nothing; with the mask 3 px past the edge (a
// PSF's reach) the lattice's circle adds almost none. No standard error (sd NaN):
// brightness_centre_sd gives it.
Centre brightness_centre(const Patch& patch, double x, double y, double mask_px, double background, double sign);

// The standard error per coordinate of brightness_centre's answer (x, y), the same pixels
// read: sqrt(sum d^2 var / 2) / sum w, each pixel's variance noise_var + var_per_level w
// (w its height above the background, signed as the disc: shot noise grows with it).
double brightness_centre_sd(const Patch& patch, double x, double y, double mask_px, double background, double sign,
                            double noise_var, double var_per_level);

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
