#include "fit/minimize.hpp"

#include <cmath>
#include <exception>
#include <limits>
#include <memory>

#include <nlopt.h>

#include "core/error.hpp"

namespace otf::fit {

namespace {

struct Context {
    const Objective* objective;
    std::exception_ptr error;
};

double trampoline(unsigned n, const double* x, double* gradient, void* data) {
    (void)gradient;  // derivative-free algorithm
    auto* context = static_cast<Context*>(data);
    try {
        const double value = (*context->objective)(std::vector<double>(x, x + n));
        return std::isfinite(value) ? value : std::numeric_limits<double>::max() / 4;
    } catch (...) {
        context->error = std::current_exception();
        return std::numeric_limits<double>::max() / 4;
    }
}

}  // namespace

Minimum minimize(const Objective& objective, std::vector<double> x0, const Bounds& bounds,
                 double xtol_rel, int max_evaluations, double ftol_abs) {
    const unsigned n = static_cast<unsigned>(x0.size());
    // BOBYQA needs at least two dimensions; a one-parameter problem uses Sbplx.
    const nlopt_algorithm algorithm = n >= 2 ? NLOPT_LN_BOBYQA : NLOPT_LN_SBPLX;
    const std::unique_ptr<nlopt_opt_s, decltype(&nlopt_destroy)> opt(
        nlopt_create(algorithm, n), nlopt_destroy);
    if (!opt) throw Error(OTF_E_NO_MEMORY, "NLopt could not create an optimiser");
    Context context{&objective, nullptr};
    nlopt_set_min_objective(opt.get(), trampoline, &context);
    nlopt_set_lower_bounds(opt.get(), bounds.lower.data());
    nlopt_set_upper_bounds(opt.get(), bounds.upper.data());
    nlopt_set_xtol_rel(opt.get(), xtol_rel);
    nlopt_set_xtol_abs1(opt.get(), xtol_rel * 1e-3);  // parameters that sit near zero
    nlopt_set_ftol_rel(opt.get(), 1e-15);
    if (ftol_abs > 0.0) nlopt_set_ftol_abs(opt.get(), ftol_abs);
    nlopt_set_maxeval(opt.get(), max_evaluations);
    for (unsigned i = 0; i < n; ++i) {  // start strictly inside the box
        if (x0[i] < bounds.lower[i]) x0[i] = bounds.lower[i];
        if (x0[i] > bounds.upper[i]) x0[i] = bounds.upper[i];
    }
    Minimum result;
    double value = 0.0;
    const nlopt_result status = nlopt_optimize(opt.get(), x0.data(), &value);
    if (context.error) std::rethrow_exception(context.error);
    if (status == NLOPT_OUT_OF_MEMORY) throw Error(OTF_E_NO_MEMORY, "NLopt ran out of memory");
    result.x = x0;
    result.value = value;
    result.converged = status == NLOPT_SUCCESS || status == NLOPT_FTOL_REACHED ||
                       status == NLOPT_XTOL_REACHED;
    for (unsigned i = 0; i < n; ++i) {
        const double span = bounds.upper[i] - bounds.lower[i];
        if (x0[i] - bounds.lower[i] <= 1e-9 * span || bounds.upper[i] - x0[i] <= 1e-9 * span)
            result.converged = false;
    }
    return result;
}

Eigen::MatrixXd hessian(const Objective& f, const std::vector<double>& x) {
    const std::size_t n = x.size();
    Eigen::MatrixXd h(n, n);
    std::vector<double> steps(n);
    for (std::size_t i = 0; i < n; ++i) steps[i] = 1e-4 * std::max(std::fabs(x[i]), 1e-3);
    auto at = [&](std::size_t i, double di, std::size_t j, double dj) {
        std::vector<double> p = x;
        p[i] += di;
        p[j] += dj;
        return f(p);
    };
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i; j < n; ++j) {
            const double hi = steps[i], hj = steps[j];
            const double value = (at(i, hi, j, hj) - at(i, hi, j, -hj) - at(i, -hi, j, hj) +
                                  at(i, -hi, j, -hj)) /
                                 (4.0 * hi * hj);
            h(i, j) = h(j, i) = value;
        }
    }
    return h;
}

bool standard_errors(Eigen::VectorXd& errors, Eigen::MatrixXd& covariance,
                     const Eigen::MatrixXd& information) {
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(information);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
        (ldlt.vectorD().array() <= 0.0).any())
        return false;
    covariance = ldlt.solve(Eigen::MatrixXd::Identity(information.rows(), information.cols()));
    errors = covariance.diagonal().array().sqrt();
    return errors.allFinite();
}

}  // namespace otf::fit
