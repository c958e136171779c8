// C entry points of otforce/learning.h.
#include <array>

#include "calibration/learning_curve.hpp"
#include "capi/guard.hpp"
#include "core/options.hpp"
#include "otforce/learning.h"

namespace {

const std::array<otf::FieldSpan, 13> learning_fields = {
    OTF_FIELD(otf_learning_fit, struct_size),   OTF_FIELD(otf_learning_fit, converged),
    OTF_FIELD(otf_learning_fit, steady_state_trial), OTF_FIELD(otf_learning_fit, a),
    OTF_FIELD(otf_learning_fit, b),             OTF_FIELD(otf_learning_fit, c),
    OTF_FIELD(otf_learning_fit, a_err),         OTF_FIELD(otf_learning_fit, b_err),
    OTF_FIELD(otf_learning_fit, c_err),         OTF_FIELD(otf_learning_fit, r2),
    OTF_FIELD(otf_learning_fit, rms_residual),  OTF_FIELD(otf_learning_fit, steady_state_x),
    OTF_FIELD(otf_learning_fit, relative_tolerance)};

}  // namespace

extern "C" {

OTF_API int otf_learning_fit_curve(otf_learning_fit* out, const double* trial,
                                   const double* value, size_t count,
                                   double relative_tolerance) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        otf::check_struct_size("otf_learning_fit", out->struct_size, learning_fields);
        if (count > 0) {
            otf::capi::require("trial", trial);
            otf::capi::require("value", value);
        }
        const otf_learning_fit fit =
            otf::calibration::fit_learning_curve(trial, value, count, relative_tolerance);
        otf::write_options("otf_learning_fit", out, out->struct_size, fit, learning_fields);
    });
}

}  // extern "C"
