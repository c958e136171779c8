// Small statistics helpers shared by the calibration fits.
#pragma once

namespace otf::calibration {

// The standard normal quantile, Phi^-1(p) for 0 < p < 1 (Newton on erfc; 1e-15 relative).
double normal_quantile(double p);

// z such that a two-sided Wald interval mu +- z SE has the given coverage.
double two_sided_z(double confidence);

}  // namespace otf::calibration
