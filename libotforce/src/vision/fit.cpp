#include "vision/fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "vision/model.hpp"

namespace otf::vision {

namespace {

constexpr int per_disc = 5;  // x, y, radius, amplitude, sigma
constexpr double min_sigma = 0.3, max_sigma = 6.0, min_radius = 1.0;

struct Pixel {
    float x, y, value;
};

// The disc's u = (R - rho)/s - s/(2R) (vision/model.hpp), or the dome's chord factor.
double dome_factor(double radius, double sigma, double rho) {
    return std::sqrt(sigma * std::max(radius + rho, 0.0)) / radius;
}

// Parameters: [background, then per disc x, y, radius, amplitude, sigma].
using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

struct Pass {
    double ssr = 0.0;
    Matrix normal;  // J^T J
    Vector gradient;  // J^T r
    Vector residuals;  // per pixel, for each disc's R^2
};

// One pass over the pixels at parameters p: the residual sum of squares, J^T J and J^T r.
// The Jacobian goes row by row into a dense column-major matrix (`jacobian`, kept between
// the passes of a fit), then each entry of J^T J is the dot product of two contiguous
// columns: accumulating the normal matrix pixel by pixel was a read-modify-write chain
// that took most of a fit's time, and Eigen's blocked rank update of a row-major matrix
// spent a quarter of a fit packing its 6-21 columns. A row is sparse (a disc far from the
// pixel contributes nothing): each disc's entries are zeroed, then written where it reaches.
// A trial step whose residual passes `ssr_limit` (the current one's) is rejected whatever the
// rest of the pixels say: the pass stops there, its ssr partial and above the limit, with
// no J^T J. On the crowded real frames 17-44 % of the trials are rejected (most in the fits
// that take many passes).
Pass evaluate(const std::vector<Pixel>& pixels, const Vector& p, int discs,
              const std::vector<bool>& shapes, Matrix& jacobian,
              double ssr_limit = std::numeric_limits<double>::infinity()) {
    const int n = 1 + per_disc * discs;
    const Eigen::Index count = static_cast<Eigen::Index>(pixels.size());
    jacobian.resize(count, n);  // each row zeroed as it is reached
    Pass pass;
    pass.residuals.resize(count);
    Eigen::Index at = 0;
    // Per disc, the constants of u = (R - rho)/s - s/(2R) and of its derivatives, so the
    // pixel loop has one division (1/rho).
    struct Constants {
        double x, y, r, a, s, inv_s, curvature, du_dr, half_inv_r, inv_r;
        bool dome;
        double reach2;  // (R + 9 s)^2: beyond it the disc contributes nothing
    };
    std::vector<Constants> disc(static_cast<std::size_t>(discs));
    for (int k = 0; k < discs; ++k) {
        const int o = 1 + per_disc * k;
        const double r = p[o + 2], s = p[o + 4];
        disc[k] = {p[o], p[o + 1], r, p[o + 3], s, 1.0 / s, s / (2.0 * r),
                   1.0 / s + s / (2.0 * r * r), 1.0 / (2.0 * r), 1.0 / r, shapes[k], (r + 9.0 * s) * (r + 9.0 * s)};
    }
    double ssr = 0.0;
    const Eigen::Index column = jacobian.outerStride();
    using Entries = Eigen::Map<Eigen::Matrix<double, per_disc, 1>, 0, Eigen::InnerStride<>>;
    for (const Pixel& px : pixels) {
        double model = p[0];
        double* line = jacobian.data() + at;  // row `at`: its entries `column` apart
        line[0] = 1.0;
        for (int k = 0; k < discs; ++k) {
            const Constants& c = disc[k];
            Entries d(line + column * (1 + per_disc * k), Eigen::InnerStride<>(column));  // x, y, radius, amplitude, sigma
            d.setZero();
            const double dx = px.x - c.x, dy = px.y - c.y;
            if (dx * dx + dy * dy > c.reach2) continue;  // no sqrt, no profile: nothing here
            const double rho = std::max(std::sqrt(dx * dx + dy * dy), 1e-9);
            if (c.dome) {
                // P = C g(v), v = (R - rho)/s - s/(2R) (the disc's curvature shift of the
                // edge), C = sqrt(s (R + rho))/R (vision/model.hpp).
                const double v = (c.r - rho) * c.inv_s - c.curvature;
                const DomeEdge e = dome_edge(v);
                if (e.g == 0.0 && e.slope == 0.0) continue;
                // dome_factor's C with the divisions taken out of the pixel loop: two
                // divisions a pixel, not five (they bound this loop's speed).
                const double C = std::sqrt(c.s * (c.r + rho)) * c.inv_r, P = C * e.g;
                const double half_inv = 0.5 / (c.r + rho);
                const double dP_drho = C * (e.g * half_inv - e.slope * c.inv_s);
                const double dv_ds = -(c.r - rho) * c.inv_s * c.inv_s - c.half_inv_r;
                const double slope_rho = -c.a * dP_drho / rho;
                model += c.a * P;
                d[0] = slope_rho * dx;
                d[1] = slope_rho * dy;
                d[2] = c.a * C * (e.g * (half_inv - c.inv_r) + e.slope * c.du_dr);
                d[3] = P;
                d[4] = c.a * C * (0.5 * e.g * c.inv_s + e.slope * dv_ds);
                continue;
            }
            const NormalAt phi = normal_at((c.r - rho) * c.inv_s - c.curvature);
            model += c.a * phi.cdf;
            d[3] = phi.cdf;
            if (phi.pdf == 0.0) continue;  // in the tail or on the plateau: only the amplitude acts
            const double g = c.a * phi.pdf, g_rho = g * c.inv_s / rho;
            d[0] = g_rho * dx;
            d[1] = g_rho * dy;
            d[2] = g * c.du_dr;
            d[4] = -g * ((c.r - rho) * c.inv_s * c.inv_s + c.half_inv_r);
        }
        const double residual = px.value - model;
        ssr += residual * residual;
        if (ssr > ssr_limit) {
            pass.ssr = ssr;
            return pass;
        }
        pass.residuals[at] = residual;
        ++at;
    }
    pass.ssr = ssr;
    pass.normal.resize(n, n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) pass.normal(i, j) = pass.normal(j, i) = jacobian.col(i).dot(jacobian.col(j));
    pass.gradient.noalias() = jacobian.transpose() * pass.residuals;
    return pass;
}

// Keeps a trial step inside the model's domain.
void clamp_parameters(Vector& p, int discs) {
    for (int k = 0; k < discs; ++k) {
        const int o = 1 + per_disc * k;
        p[o + 2] = std::max(p[o + 2], min_radius);
        p[o + 4] = std::clamp(p[o + 4], min_sigma, max_sigma);
    }
}

}  // namespace

double profile_at(const Disc& d, double rho) {
    const double u = (d.radius - rho) / d.sigma - d.sigma / (2.0 * d.radius);
    if (d.dome) {
        prepare_dome_table();
        return dome_factor(d.radius, d.sigma, rho) * dome_edge(u).g;
    }
    return normal_at(u).cdf;
}

GroupFit fit_discs(const FrameView& frame, const std::vector<Disc>& start,
                   const std::vector<double>& window_px, double background,
                   const std::vector<Disc>& fixed, const std::vector<Exclusion>& excluded,
                   const std::function<bool(const Disc&)>& plausible) {
    const int discs = static_cast<int>(start.size());
    std::vector<bool> shapes;
    for (const Disc& d : start) shapes.push_back(d.dome);
    // For dome_edge in the passes; a frame of discs never fills the table (10 ms, the first
    // frame's cost otherwise).
    if (std::find(shapes.begin(), shapes.end(), true) != shapes.end()) prepare_dome_table();
    const int n = 1 + per_disc * discs;

    // The pixels of the window: within window_px[k] of any starting centre.
    double x0 = frame.width, x1 = -1, y0 = frame.height, y1 = -1;
    for (int k = 0; k < discs; ++k) {
        x0 = std::min(x0, start[k].x - window_px[k]);
        x1 = std::max(x1, start[k].x + window_px[k]);
        y0 = std::min(y0, start[k].y - window_px[k]);
        y1 = std::max(y1, start[k].y + window_px[k]);
    }
    const int c0 = std::max(0, static_cast<int>(std::floor(x0)));
    const int c1 = std::min(frame.width - 1, static_cast<int>(std::ceil(x1)));
    const int r0 = std::max(0, static_cast<int>(std::floor(y0)));
    const int r1 = std::min(frame.height - 1, static_cast<int>(std::ceil(y1)));
    std::vector<Pixel> pixels;
    for (int r = r0; r <= r1; ++r) {
        for (int c = c0; c <= c1; ++c) {
            for (int k = 0; k < discs; ++k) {
                const double dx = c - start[k].x, dy = r - start[k].y;
                if (dx * dx + dy * dy <= window_px[k] * window_px[k]) {
                    bool out = false;
                    for (const Exclusion& e : excluded)
                        out = out || (c - e.x) * (c - e.x) + (r - e.y) * (r - e.y) < e.radius * e.radius;
                    if (out) break;
                    double value = pixel_at(frame, c, r);
                    for (const Disc& f : fixed)
                        value -= f.amplitude * profile_at(f, std::hypot(c - f.x, r - f.y));
                    pixels.push_back({static_cast<float>(c), static_cast<float>(r), static_cast<float>(value)});
                    break;
                }
            }
        }
    }

    Vector p(n);
    p[0] = background;
    for (int k = 0; k < discs; ++k) {
        const int o = 1 + per_disc * k;
        p.segment(o, per_disc) << start[k].x, start[k].y, start[k].radius, start[k].amplitude,
            start[k].sigma;
    }
    clamp_parameters(p, discs);

    GroupFit fit;
    fit.converged = false;
    fit.ssr = 0.0;
    if (static_cast<int>(pixels.size()) <= 2 * n) {
        fit.background = background;
        return fit;  // too few pixels to fit at all: not converged
    }

    Matrix jacobian;
    Pass current = evaluate(pixels, p, discs, shapes, jacobian);
    double lambda = 1e-3;
    // A known blur leaves the system: its row and column become the identity's and its
    // gradient zero, so its step is zero and the others are the constrained solution.
    auto without_fixed = [&](Matrix& m, Vector* g) {
        for (int k = 0; k < discs; ++k) {
            if (!start[k].fixed_sigma) continue;
            const int o = 1 + per_disc * k + 4;
            m.row(o).setZero();
            m.col(o).setZero();
            m(o, o) = 1.0;
            if (g != nullptr) (*g)[o] = 0.0;
        }
    };
    int passes = 0;
    for (int iteration = 0; iteration < 30 && !fit.converged; ++iteration) {
        // A fit not converged after 12 passes (a sphere's takes 3-5 on synthetic frames, 5-9
        // on real ones) whose disc has left the plausible is noise, a fragment or a second
        // seed on one sphere: no more passes are spent on it. Left the plausible: faded
        // below a twentieth of its seed's height or through zero (the neck between two
        // touching spheres seeds a disc that fades to 1-8 % and took 30 passes), grown past
        // its window, or failing the caller's `plausible` (on a crowded real frame most
        // passes went to dim specks that end too faint to be a sphere).
        if (++passes > 12) {
            bool hopeless = false;
            for (int k = 0; k < discs; ++k) {
                const int o = 1 + per_disc * k;
                hopeless = hopeless || p[o + 3] / start[k].amplitude < 0.05 || p[o + 2] > 2.0 * window_px[k] ||
                           (plausible && !plausible({p[o], p[o + 1], p[o + 2], p[o + 3], p[o + 4], shapes[k]}));
            }
            if (hopeless) break;
        }
        Matrix damped = current.normal;
        Vector gradient = current.gradient;
        without_fixed(damped, &gradient);
        damped.diagonal() += lambda * damped.diagonal().cwiseMax(1e-12);
        const Eigen::LDLT<Matrix> solver(damped);
        if (solver.info() != Eigen::Success) break;
        const Vector step = solver.solve(gradient);
        if (!step.allFinite()) break;
        Vector trial = p + step;
        clamp_parameters(trial, discs);
        double largest_move = 0.0;  // in pixels: centres, radii and blur
        for (int k = 0; k < discs; ++k) {
            const int o = 1 + per_disc * k;
            for (int i : {0, 1, 2, 4})
                largest_move = std::max(largest_move, std::fabs(trial[o + i] - p[o + i]));
        }
        // A Gauss-Newton step this short (a seventh of the best centre s.d.; the next one,
        // Gauss-Newton converging quadratically, would be far shorter still) is the
        // minimum; the last pass's Jacobian serves for the covariance. Damping shortens a
        // step by at most 1 + lambda, so the undamped one is bounded too.
        if (largest_move * (1.0 + lambda) < 3e-3) {
            p = trial;
            fit.converged = true;
            break;
        }
        Pass next = evaluate(pixels, trial, discs, shapes, jacobian, current.ssr);
        if (next.ssr <= current.ssr) {
            // A step that lowers the residual by less than a part in 10^7 is at the minimum
            // too: where the profile does not fit exactly (a real bead's halo) the steps
            // wander along a flat valley otherwise, at the cost of a pass each.
            fit.converged = current.ssr - next.ssr < 1e-7 * current.ssr && largest_move < 0.01;
            p = trial;
            current = std::move(next);
            lambda = std::max(lambda * 0.2, 1e-9);
        } else {
            lambda *= 10.0;
            // No step, however short, lowers the residual: p is the minimum. (At lambda 1e3
            // the step is a thousandth of the gradient's; a shorter one moves nothing.)
            fit.converged = lambda > 1e3;
        }
    }

    // Covariance s^2 (J^T J)^-1, with s^2 the residual variance: the standard errors. A
    // singular or indefinite information matrix (a parameter the pixels do not determine)
    // gives no standard error at all, not 0 or 1e10: NaN, which the detector flags.
    const double dof = static_cast<double>(pixels.size()) - n;
    const double variance = current.ssr / dof;
    Matrix normal = current.normal;
    without_fixed(normal, nullptr);
    const Eigen::LDLT<Matrix> information(normal);
    const bool definite = information.info() == Eigen::Success && information.isPositive() &&
                          (information.vectorD().array() > 1e-12 * information.vectorD().cwiseAbs().maxCoeff()).all();
    const Matrix covariance = information.solve(Matrix::Identity(n, n)) * variance;
    fit.background = p[0];
    fit.ssr = current.ssr;
    // R^2 per disc over the pixels nearest it (relative to its radius), from the residuals
    // of the last pass (a converging step moves the model by less than 3e-3 px).
    std::vector<double> ss_res(discs, 0.0), sum(discs, 0.0), sum2(discs, 0.0), count(discs, 0.0);
    for (std::size_t i = 0; i < pixels.size(); ++i) {
        const Pixel& px = pixels[i];
        double nearest = 1e300;
        int owner = 0;
        for (int k = 0; k < discs && discs > 1; ++k) {
            const int o = 1 + per_disc * k;
            const double dx = px.x - p[o], dy = px.y - p[o + 1];
            const double relative = (dx * dx + dy * dy) / (p[o + 2] * p[o + 2]);
            if (relative < nearest) nearest = relative, owner = k;
        }
        const double residual = current.residuals[static_cast<Eigen::Index>(i)];
        ss_res[owner] += residual * residual;
        sum[owner] += px.value;
        sum2[owner] += static_cast<double>(px.value) * px.value;
        count[owner] += 1.0;
    }
    for (int k = 0; k < discs; ++k) {
        const int o = 1 + per_disc * k;
        DiscFit d;
        d.disc = {p[o], p[o + 1], p[o + 2], p[o + 3], p[o + 4], shapes[k], start[k].fixed_sigma};
        const double nan = std::numeric_limits<double>::quiet_NaN();
        auto sd = [&](int i) {
            const double v = covariance(o + i, o + i);
            return definite && std::isfinite(v) && v > 0.0 ? std::sqrt(v) : nan;
        };
        d.sd_x = sd(0);
        d.sd_y = sd(1);
        // A radius or blur held at its bound was not measured: the pixels could not tell
        // them apart (a disc smaller than its blur), so the radius has no standard error.
        const bool pinned = p[o + 2] <= min_radius + 1e-9 ||
                            (!start[k].fixed_sigma && (p[o + 4] <= min_sigma + 1e-9 || p[o + 4] >= max_sigma - 1e-9));
        d.sd_radius = pinned ? nan : sd(2);
        d.sd_amplitude = sd(3);
        const double total = count[k] > 0 ? sum2[k] - sum[k] * sum[k] / count[k] : 0.0;
        d.quality = total > 0.0 ? std::clamp(1.0 - ss_res[k] / total, 0.0, 1.0) : 0.0;
        fit.discs.push_back(d);
    }
    if (!p.allFinite()) fit.converged = false;
    return fit;
}

}  // namespace otf::vision
