// Every fit in libotforce minimises through NLopt (the project's fitting dependency). This
// wrapper owns the nlopt_opt, turns C++ exceptions inside the objective into a clean stop,
// and reports honestly whether the optimiser converged.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Dense>

namespace otf::fit {

struct Bounds {
    std::vector<double> lower;
    std::vector<double> upper;
};

struct Minimum {
    std::vector<double> x;
    double value = 0.0;
    // True when NLopt stopped on a tolerance (not on the evaluation limit or a failure)
    // and no parameter sits on a bound, where the minimum is not a stationary point.
    bool converged = false;
};

using Objective = std::function<double(const std::vector<double>&)>;

// Derivative-free local minimisation (NLopt's BOBYQA) from x0 within bounds, to a
// relative parameter tolerance xtol_rel. The objective must return a finite value;
// a non-finite value is treated as +huge so the optimiser backs away from it.
// ftol_abs > 0 also stops once a step improves the objective by less than it: for a
// negative log-likelihood, a change far below 1/2 (one standard error) is no information,
// and a parameter the data cannot pin down is then not chased along its flat valley.
Minimum minimize(const Objective& objective, std::vector<double> x0, const Bounds& bounds,
                 double xtol_rel, int max_evaluations, double ftol_abs = 0.0);

// Central-difference Hessian of f at x with relative steps; used for the Fisher
// information of likelihood fits (inverse Hessian of the negative log-likelihood).
Eigen::MatrixXd hessian(const Objective& f, const std::vector<double>& x);

// Standard errors from an information matrix; returns false if it is not positive
// definite (the fit does not pin the parameters down).
bool standard_errors(Eigen::VectorXd& errors, Eigen::MatrixXd& covariance,
                     const Eigen::MatrixXd& information);

}  // namespace otf::fit
