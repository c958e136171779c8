#include "vision/radial.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace otf::vision {

namespace {

bool excluded(const std::vector<Exclusion>& others, double x, double y) {
    for (const Exclusion& e : others)
        if ((x - e.x) * (x - e.x) + (y - e.y) * (y - e.y) < e.radius * e.radius) return true;
    return false;
}

Centre centre_once(const FrameView& frame, double x0, double y0, double window,
                   const std::vector<Exclusion>& others) {
    const int c0 = std::max(0, static_cast<int>(std::floor(x0 - window)));
    const int c1 = std::min(frame.width - 2, static_cast<int>(std::ceil(x0 + window)));
    const int r0 = std::max(0, static_cast<int>(std::floor(y0 - window)));
    const int r1 = std::min(frame.height - 2, static_cast<int>(std::ceil(y0 + window)));
    struct Line {
        double nx, ny, offset, w;
    };
    std::vector<Line> lines;
    lines.reserve(static_cast<std::size_t>(std::max(0, c1 - c0 + 1)) * static_cast<std::size_t>(std::max(0, r1 - r0 + 1)));
    double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
    for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c) {
            const double px = c + 0.5, py = r + 0.5;
            const double dx = px - x0, dy = py - y0, d2 = dx * dx + dy * dy;
            if (d2 > window * window || excluded(others, px, py)) continue;
            const double i00 = pixel_at(frame, c, r), i10 = pixel_at(frame, c + 1, r);
            const double i01 = pixel_at(frame, c, r + 1), i11 = pixel_at(frame, c + 1, r + 1);
            const double gx = 0.5 * ((i10 + i11) - (i00 + i01)), gy = 0.5 * ((i01 + i11) - (i00 + i10));
            const double g2 = gx * gx + gy * gy;
            if (g2 <= 0.0) continue;
            const double norm = std::sqrt(g2), nx = -gy / norm, ny = gx / norm;
            const double w = g2 / std::max(std::sqrt(d2), 1.0);
            const double offset = nx * px + ny * py;
            lines.push_back({nx, ny, offset, w});
            a11 += w * nx * nx;
            a12 += w * nx * ny;
            a22 += w * ny * ny;
            b1 += w * nx * offset;
            b2 += w * ny * offset;
        }
    const double det = a11 * a22 - a12 * a12;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (lines.size() < 8 || !(det > 1e-12 * (a11 + a22) * (a11 + a22))) return {x0, y0, nan, false};
    const double x = (a22 * b1 - a12 * b2) / det, y = (a11 * b2 - a12 * b1) / det;
    // Sandwich covariance A^-1 (sum w^2 e^2 n n^T) A^-1: the lines' scatter about the answer.
    double m11 = 0, m12 = 0, m22 = 0;
    for (const Line& l : lines) {
        const double e = l.nx * x + l.ny * y - l.offset, we2 = l.w * l.w * e * e;
        m11 += we2 * l.nx * l.nx;
        m12 += we2 * l.nx * l.ny;
        m22 += we2 * l.ny * l.ny;
    }
    const double i11 = a22 / det, i12 = -a12 / det, i22 = a11 / det;
    const double vx = i11 * (i11 * m11 + i12 * m12) + i12 * (i11 * m12 + i12 * m22);
    const double vy = i12 * (i12 * m11 + i22 * m12) + i22 * (i12 * m12 + i22 * m22);
    const bool finite = std::isfinite(x) && std::isfinite(y) && std::hypot(x - x0, y - y0) <= window;
    return {finite ? x : x0, finite ? y : y0, vx + vy > 0 ? std::sqrt(0.5 * (vx + vy)) : nan, finite};
}

}  // namespace

Centre radial_symmetry_centre(const FrameView& frame, double x, double y, double window_px,
                              const std::vector<Exclusion>& others) {
    const Centre first = centre_once(frame, x, y, window_px, others);
    if (!first.ok) return first;
    const Centre second = centre_once(frame, first.x, first.y, window_px, others);
    return second.ok ? second : first;
}

Edge ring_edge(const FrameView& frame, double x, double y, double guess_px, double reach_px,
               bool dark_centre, double background, const std::vector<Exclusion>& others) {
    constexpr double bin = 0.5;
    const int bins = static_cast<int>(reach_px / bin) + 1;
    std::vector<double> sum(bins, 0.0), count(bins, 0.0), at(bins, 0.0);
    const int c0 = std::max(0, static_cast<int>(std::floor(x - reach_px)));
    const int c1 = std::min(frame.width - 1, static_cast<int>(std::ceil(x + reach_px)));
    const int r0 = std::max(0, static_cast<int>(std::floor(y - reach_px)));
    const int r1 = std::min(frame.height - 1, static_cast<int>(std::ceil(y + reach_px)));
    for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c) {
            const double dx = c - x, dy = r - y, rho = std::sqrt(dx * dx + dy * dy);
            const int k = static_cast<int>(rho / bin);
            if (k >= bins || excluded(others, c, r)) continue;
            sum[k] += pixel_at(frame, c, r);
            count[k] += 1;
            at[k] += rho;
        }
    // The crossing in the profile: the ring's extreme beyond 0.4 guess, then inward from it
    // to where the profile passes the midpoint, interpolated linearly.
    auto crossing = [&](double& inside, double& ring) {
        const double* s = sum.data();
        const double* n = count.data();
        const double* a = at.data();  // the mean radius of each bin's pixels
        double in_sum = 0, in_n = 0;
        for (int k = 0; k < bins && (k + 0.5) * bin < 0.4 * guess_px; ++k) in_sum += s[k], in_n += n[k];
        if (in_n == 0) return std::numeric_limits<double>::quiet_NaN();
        inside = in_sum / in_n;
        int extreme = -1;
        for (int k = 0; k < bins; ++k) {
            if (n[k] == 0 || (k + 0.5) * bin < 0.4 * guess_px) continue;
            const double v = s[k] / n[k];
            if (extreme < 0 || (dark_centre ? v > ring : v < ring)) ring = v, extreme = k;
        }
        if (extreme < 0) return std::numeric_limits<double>::quiet_NaN();
        // The background when it lies between the centre and the ring, else the midpoint.
        const double mid = (inside - background) * (ring - background) < 0 ? background : 0.5 * (inside + ring);
        for (int k = extreme; k > 0; --k) {
            if (n[k - 1] == 0) continue;
            const double hi = s[k] / n[k], lo = s[k - 1] / n[k - 1];
            if ((dark_centre ? lo <= mid : lo >= mid) && hi != lo) {
                const double f = (mid - lo) / (hi - lo), r_lo = a[k - 1] / n[k - 1], r_hi = a[k] / n[k];
                return r_lo + f * (r_hi - r_lo);
            }
        }
        return std::numeric_limits<double>::quiet_NaN();
    };
    Edge edge{};
    edge.radius = crossing(edge.inside, edge.ring);
    edge.ok = std::isfinite(edge.radius) && std::fabs(edge.ring - edge.inside) > 0.0;
    return edge;
}

void make_patch(const FrameView& frame, double x, double y, double reach_px, const std::vector<Exclusion>& others,
                Patch& p) {
    p.c0 = static_cast<int>(std::floor(x - reach_px));
    p.r0 = static_cast<int>(std::floor(y - reach_px));
    p.cols = static_cast<int>(std::ceil(x + reach_px)) - p.c0 + 1;
    p.rows = static_cast<int>(std::ceil(y + reach_px)) - p.r0 + 1;
    p.values.assign(static_cast<std::size_t>(p.cols) * static_cast<std::size_t>(p.rows), std::nanf(""));
    const int c0 = std::max(p.c0, 0), c1 = std::min(p.c0 + p.cols, frame.width);
    for (int r = std::max(p.r0, 0); r < std::min(p.r0 + p.rows, frame.height); ++r) {
        float* row = p.values.data() + static_cast<std::size_t>(r - p.r0) * p.cols - p.c0;
        for (int c = c0; c < c1; ++c) row[c] = pixel_at(frame, c, r);
        // Each exclusion's chord of this row: the columns strictly inside its circle.
        for (const Exclusion& e : others) {
            const double dy = r - e.y, h2 = e.radius * e.radius - dy * dy;
            if (h2 <= 0.0) continue;
            const double h = std::sqrt(h2);
            for (int c = std::max(c0, static_cast<int>(std::floor(e.x - h)));
                 c <= std::min(c1 - 1, static_cast<int>(std::ceil(e.x + h))); ++c)
                if ((c - e.x) * (c - e.x) + dy * dy < e.radius * e.radius) row[c] = std::nanf("");
        }
    }
}

DiscEdge disc_edge(const Patch& patch, double x, double y, double guess_px, double reach_px, double background) {
    constexpr double bin = 0.5;
    constexpr int sectors = 8;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    DiscEdge out{nan, nan, nan, nan, nan, nan, nan, 0.0, false};
    const int bins = static_cast<int>(reach_px / bin) + 1;
    // Per sector and bin: the pixels' sum, count and summed radius; the last sector row is
    // the whole profile.
    struct Bin {
        double sum = 0, count = 0, at = 0;
    };
    std::vector<Bin> profile(static_cast<std::size_t>((sectors + 1) * bins));
    std::array<double, sectors> read{}, left_out{};  // pixels of each sector's edge zone
    double outer_sum = 0, outer_count = 0, inner_sum = 0, inner_sum2 = 0, inner_count = 0;
    const double inner = std::max(0.5 * guess_px, 1.0), outer = guess_px + 3.0, zone = guess_px + 2.0;
    const int c0 = static_cast<int>(std::floor(x - reach_px)), c1 = static_cast<int>(std::ceil(x + reach_px));
    const int r0 = static_cast<int>(std::floor(y - reach_px)), r1 = static_cast<int>(std::ceil(y + reach_px));
    for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c) {
            const double dx = c - x, dy = r - y, rho2 = dx * dx + dy * dy;
            if (rho2 >= reach_px * reach_px) continue;
            // The octant, from the signs and the larger component: no atan2.
            const int sector = (dy < 0 ? 4 : 0) + (dx < 0 ? 2 : 0) + (std::fabs(dx) < std::fabs(dy) ? 1 : 0);
            const bool edge_zone = rho2 < zone * zone;
            read[sector] += edge_zone;
            const float v = patch.at(c, r);
            if (std::isnan(v)) {
                left_out[sector] += edge_zone;
                continue;
            }
            const double rho = std::sqrt(rho2);
            const int k = static_cast<int>(rho / bin);
            for (const int row : {sector, sectors}) {
                Bin& b = profile[static_cast<std::size_t>(row * bins + k)];
                b.sum += v, b.count += 1, b.at += rho;
            }
            if (rho < inner) inner_sum += v, inner_sum2 += static_cast<double>(v) * v, inner_count += 1;
            if (rho >= outer) outer_sum += v, outer_count += 1;
        }
    if (inner_count == 0) return out;
    out.plateau = inner_sum / inner_count;
    out.background = outer_count >= 8 ? outer_sum / outer_count : background;
    if (inner_count > 1) {
        out.inner_sd = std::sqrt(std::max(inner_sum2 - inner_sum * out.plateau, 0.0) / (inner_count - 1));
        out.sd_plateau = out.inner_sd / std::sqrt(inner_count);
    }
    const double mid = 0.5 * (out.plateau + out.background);
    const bool bright = out.plateau > out.background;
    // Outward from the centre, the first crossing of the midpoint between two non-empty
    // bins: its radius, and the profile's slope there (per px).
    auto crossing = [&](int row, double* slope) {
        const Bin* b = profile.data() + row * bins;
        int last = -1;
        for (int k = 0; k < bins; ++k) {
            if (b[k].count == 0) continue;
            const double v = b[k].sum / b[k].count;
            if (last >= 0 && (bright ? v <= mid : v >= mid)) {
                const double lo = b[last].sum / b[last].count;
                const double r_lo = b[last].at / b[last].count, r_hi = b[k].at / b[k].count;
                if (lo == v || r_hi <= r_lo) return nan;
                if (slope != nullptr) *slope = (v - lo) / (r_hi - r_lo);
                return r_lo + (mid - lo) / (v - lo) * (r_hi - r_lo);
            }
            last = k;
        }
        return nan;
    };
    double slope = nan;
    const double half = crossing(sectors, &slope);
    if (!std::isfinite(half)) return out;
    // The slope at u = 0 is A phi(0) / s, with A the plateau's height over the background.
    const double height = std::fabs(out.plateau - out.background);
    if (std::isfinite(slope) && std::fabs(slope) > 0.0)
        out.sigma = std::clamp(height / (std::sqrt(2.0 * M_PI) * std::fabs(slope)), 0.3, 6.0);
    auto corrected = [&](double r) { return std::isfinite(out.sigma) ? r + out.sigma * out.sigma / (2.0 * r) : r; };
    out.radius = corrected(half);
    // A sector whose edge zone is more than a third left out (a neighbour, the frame's
    // edge) has no say.
    std::vector<double> each;
    int open = 0;
    for (int k = 0; k < sectors; ++k) {
        if (left_out[k] > read[k] / 3.0) continue;
        ++open;
        const double r = crossing(k, nullptr);
        if (std::isfinite(r)) each.push_back(corrected(r));
    }
    double mean = 0, ss = 0;
    int agree = 0;
    for (double r : each) mean += r;
    if (!each.empty()) mean /= static_cast<double>(each.size());
    for (double r : each) {
        ss += (r - mean) * (r - mean);
        agree += std::fabs(r - out.radius) <= std::max(0.5, 0.15 * out.radius);
    }
    const double m = static_cast<double>(each.size());
    if (each.size() >= 4) out.sd_radius = std::sqrt(ss / (m - 1.0) / m);
    out.share = open >= 3 ? agree / static_cast<double>(open) : 0.0;
    out.ok = true;
    return out;
}

namespace {

// Calls each(dx, dy, value) for the pixels within mask_px of (x, y) that are read and whose
// mirror image's nearest pixel is read too; returns their count. The mirror of column c is
// floor(2x - c + 0.5) = floor(2x + 0.5) - c, so the pairs are found by index.
template <class F>
int each_symmetric(const Patch& patch, double x, double y, double mask_px, F each) {
    const int mirror_c = static_cast<int>(std::floor(2.0 * x + 0.5)), mirror_r = static_cast<int>(std::floor(2.0 * y + 0.5));
    const int last_c = patch.c0 + patch.cols - 1, last_r = patch.r0 + patch.rows - 1;
    // Rows and columns whose mirror lies in the patch too.
    const int r0 = std::max({static_cast<int>(std::ceil(y - mask_px)), patch.r0, mirror_r - last_r});
    const int r1 = std::min({static_cast<int>(std::floor(y + mask_px)), last_r, mirror_r - patch.r0});
    const int lo_c = std::max(patch.c0, mirror_c - last_c), hi_c = std::min(last_c, mirror_c - patch.c0);
    int count = 0;
    for (int r = r0; r <= r1; ++r) {
        const double dy = r - y, half = std::sqrt(std::max(mask_px * mask_px - dy * dy, 0.0));
        const int c0 = std::max(static_cast<int>(std::ceil(x - half)), lo_c);
        const int c1 = std::min(static_cast<int>(std::floor(x + half)), hi_c);
        const float* row = patch.values.data() + static_cast<std::size_t>(r - patch.r0) * patch.cols - patch.c0;
        const float* mirror = patch.values.data() + static_cast<std::size_t>(mirror_r - r - patch.r0) * patch.cols - patch.c0;
        for (int c = c0; c <= c1; ++c) {
            const float v = row[c];
            if (std::isnan(v) || std::isnan(mirror[mirror_c - c])) continue;
            each(c - x, dy, v);
            ++count;
        }
    }
    return count;
}

}  // namespace

Centre brightness_centre(const Patch& patch, double x, double y, double mask_px, double background, double sign) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    Centre at{x, y, nan, false};
    for (int pass = 0; pass < 4; ++pass) {
        double w_sum = 0, wx = 0, wy = 0;
        const int count = each_symmetric(patch, at.x, at.y, mask_px, [&](double dx, double dy, float v) {
            const double w = sign * (v - background);
            w_sum += w, wx += w * dx, wy += w * dy;
        });
        if (count < 8 || !(w_sum > 0.0)) return at;
        const double move_x = wx / w_sum, move_y = wy / w_sum;
        at.x += move_x, at.y += move_y;
        at.ok = std::isfinite(at.x) && std::isfinite(at.y) && std::hypot(at.x - x, at.y - y) <= mask_px;
        if (!at.ok) return {x, y, nan, false};
        if (std::hypot(move_x, move_y) < 0.01) break;
    }
    return at;
}

double brightness_centre_sd(const Patch& patch, double x, double y, double mask_px, double background, double sign,
                            double noise_var, double var_per_level) {
    // x_c - x = sum w dx / sum w: each pixel's noise enters with weight dx / sum w.
    double w_sum = 0, spread = 0;
    each_symmetric(patch, x, y, mask_px, [&](double dx, double dy, float v) {
        const double w = sign * (v - background);
        w_sum += w;
        spread += (dx * dx + dy * dy) * std::max(noise_var + var_per_level * std::max(w, 0.0), 0.0);
    });
    return w_sum > 0.0 ? std::sqrt(0.5 * spread) / w_sum : std::numeric_limits<double>::quiet_NaN();
}

namespace {

double bilinear(const FrameView& frame, double x, double y) {
    const int c = static_cast<int>(std::floor(x)), r = static_cast<int>(std::floor(y));
    const double fx = x - c, fy = y - r;
    const int c0 = std::clamp(c, 0, frame.width - 1), c1 = std::clamp(c + 1, 0, frame.width - 1);
    const int r0 = std::clamp(r, 0, frame.height - 1), r1 = std::clamp(r + 1, 0, frame.height - 1);
    return (1 - fy) * ((1 - fx) * pixel_at(frame, c0, r0) + fx * pixel_at(frame, c1, r0)) +
           fy * ((1 - fx) * pixel_at(frame, c0, r1) + fx * pixel_at(frame, c1, r1));
}

struct Fit {
    double x, y, r, rms;
    bool ok;
};

// Kasa: x^2 + y^2 + D x + E y + F = 0 by linear least squares.
Fit circle_through(const std::vector<Eigen::Vector2d>& points) {
    if (points.size() < 6) return {0, 0, 0, 0, false};
    Eigen::MatrixXd a(points.size(), 3);
    Eigen::VectorXd b(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        a(i, 0) = points[i].x();
        a(i, 1) = points[i].y();
        a(i, 2) = 1.0;
        b(i) = -(points[i].squaredNorm());
    }
    const Eigen::Vector3d p = a.colPivHouseholderQr().solve(b);
    const double cx = -p(0) / 2, cy = -p(1) / 2, r2 = cx * cx + cy * cy - p(2);
    if (!(r2 > 0) || !std::isfinite(r2)) return {0, 0, 0, 0, false};
    const double r = std::sqrt(r2);
    double ss = 0;
    for (const Eigen::Vector2d& q : points) ss += std::pow(std::hypot(q.x() - cx, q.y() - cy) - r, 2);
    return {cx, cy, r, std::sqrt(ss / points.size()), true};
}

}  // namespace

Circle ring_circle(const FrameView& frame, double x, double y, double guess_px, double reach_px,
                   double level, double ring, const std::vector<Exclusion>& others) {
    constexpr int rays = 48;
    constexpr double step = 0.25;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const bool rising = ring > level;  // from the centre outward the profile rises to the ring
    std::vector<Eigen::Vector2d> points;
    int open = 0;  // rays not blocked by a neighbour or the frame's edge
    for (int k = 0; k < rays; ++k) {
        const double a = 2 * M_PI * k / rays, ux = std::cos(a), uy = std::sin(a);
        // The ring on this ray: its extreme beyond 0.4 guess.
        double best = -1e300, best_rho = -1;
        bool blocked = false;
        std::vector<double> profile;
        for (double rho = 0; rho <= reach_px; rho += step) {
            const double px = x + rho * ux, py = y + rho * uy;
            if (px < 0 || py < 0 || px > frame.width - 1 || py > frame.height - 1) break;
            for (const Exclusion& e : others)
                blocked = blocked || std::hypot(px - e.x, py - e.y) < e.radius;
            if (blocked) break;
            const double v = bilinear(frame, px, py);
            profile.push_back(v);
            const double signed_v = rising ? v : -v;
            if (rho >= 0.4 * guess_px && signed_v > best) best = signed_v, best_rho = rho;
        }
        if (blocked || profile.size() * step < 0.8 * reach_px || best_rho < 0) continue;
        ++open;
        // Inward from the ring's extreme to the crossing of `level`.
        for (int i = static_cast<int>(best_rho / step); i > 0; --i) {
            const double hi = profile[i], lo = profile[i - 1];
            if ((rising ? lo <= level : lo >= level) && hi != lo) {
                const double rho = (i - 1 + (level - lo) / (hi - lo)) * step;
                points.emplace_back(x + rho * ux, y + rho * uy);
                break;
            }
        }
    }
    Circle out{x, y, nan, nan, nan, 0.0, false};
    Fit fit = circle_through(points);
    if (!fit.ok) return out;
    // Once more without the outliers (a ray through a bacterium's tail, a neighbour).
    std::vector<double> residuals;
    for (const Eigen::Vector2d& q : points) residuals.push_back(std::fabs(std::hypot(q.x() - fit.x, q.y() - fit.y) - fit.r));
    std::vector<double> sorted = residuals;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double cut = std::max(3.0 * 1.4826 * sorted[sorted.size() / 2], 0.05);
    std::vector<Eigen::Vector2d> kept;
    for (std::size_t i = 0; i < points.size(); ++i)
        if (residuals[i] <= cut) kept.push_back(points[i]);
    fit = circle_through(kept);
    if (!fit.ok) return out;
    // Standard errors of a circle fit with n points spread round it: the centre's s.d. per
    // coordinate is rms sqrt(2/n), the radius's rms / sqrt(n).
    const double n = static_cast<double>(kept.size());
    out = {fit.x, fit.y, fit.r, fit.rms * std::sqrt(2.0 / n), fit.rms / std::sqrt(n), n / std::max(open, 1),
           open >= rays / 3};
    return out;
}

}  // namespace otf::vision
