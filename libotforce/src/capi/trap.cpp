// C entry points of otforce/trap.h.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>
#include <string>

#include "capi/guard.hpp"
#include "otforce/trap.h"
#include "trap/trap_model.hpp"

struct otf_trap {
    explicit otf_trap(const otf_trap_options& options) : model(options) {}
    otf::trap::TrapModel model;
    otf::HandleError error;
};

namespace {

constexpr const char* options_name = "otf_trap_options";

otf::trap::Vec3 point(const double* xyz, std::size_t i) {
    return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
}

// Applies `map` to count points, after checking the arrays; writes only if all succeed.
template <class Map>
void map_points(double* out, std::size_t out_capacity, const double* in, std::size_t count,
                const char* in_name, Map&& map) {
    if (count == 0) return;
    otf::capi::require("out", out);
    otf::capi::require(in_name, in);
    if (count > static_cast<std::size_t>(PTRDIFF_MAX) / (3 * sizeof(double)))
        throw otf::Error(OTF_E_INVALID_ARG,
                         "count " + std::to_string(count) + " is larger than any array can be");
    if (out_capacity < count)
        throw otf::Error(OTF_E_CAPACITY, "out_capacity is " + std::to_string(out_capacity) +
                                             " points; " + std::to_string(count) + " are needed");
    std::vector<double> result(3 * count);
    for (std::size_t i = 0; i < count; ++i) {
        const otf::trap::Vec3 v = map(point(in, i));
        for (int k = 0; k < 3; ++k) result[3 * i + k] = v[k];
    }
    std::copy(result.begin(), result.end(), out);
}

}  // namespace

extern "C" {

OTF_API int otf_trap_options_init(otf_trap_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(options_name, otf::capi::require("opts", opts), struct_size,
                           otf::trap::TrapModel::defaults(), otf::trap::TrapModel::fields());
    });
}

OTF_API int otf_trap_new(otf_trap** out, const otf_trap_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        *out = new otf_trap(otf::read_options(options_name, opts, otf::trap::TrapModel::defaults(),
                                              otf::trap::TrapModel::fields()));
    });
}

OTF_API void otf_trap_free(otf_trap* trap) { delete trap; }

OTF_API int otf_trap_get_options(otf_trap_options* opts, const otf_trap* trap) {
    return otf::capi::guard(__func__, otf::capi::error_of(trap), [&] {
        otf::capi::require("trap", trap);
        otf::capi::require("opts", opts);
        otf::write_options(options_name, opts, opts->struct_size, trap->model.options(),
                           otf::trap::TrapModel::fields());
    });
}

OTF_API int otf_trap_restoring_force(double* out_force_pN, size_t out_capacity,
                                     const otf_trap* trap, const double* offset_um,
                                     size_t count) {
    return otf::capi::guard(__func__, otf::capi::error_of(trap), [&] {
        const auto& model = otf::capi::require("trap", trap)->model;
        map_points(out_force_pN, out_capacity, offset_um, count, "offset_um",
                   [&](const otf::trap::Vec3& d) { return model.restoring_force_pN(d); });
    });
}

OTF_API int otf_trap_drag(double* out_force_pN, size_t out_capacity, const otf_trap* trap,
                          const double* stage_velocity_um_s, size_t count) {
    return otf::capi::guard(__func__, otf::capi::error_of(trap), [&] {
        const auto& model = otf::capi::require("trap", trap)->model;
        map_points(out_force_pN, out_capacity, stage_velocity_um_s, count, "stage_velocity_um_s",
                   [&](const otf::trap::Vec3& v) { return model.drag_pN(v); });
    });
}

OTF_API int otf_trap_seed(otf_trap* trap, uint64_t seed) {
    return otf::capi::guard(__func__, otf::capi::error_of(trap), [&] {
        otf::capi::require("trap", trap)->model.seed(seed);
    });
}

OTF_API int otf_trap_step(double* out_offset_um, size_t out_capacity, otf_trap* trap,
                          const double* offset_um, const double* stage_velocity_um_s,
                          double dt_s) {
    return otf::capi::guard(__func__, otf::capi::error_of(trap), [&] {
        auto& model = otf::capi::require("trap", trap)->model;
        otf::capi::require("out_offset_um", out_offset_um);
        otf::capi::require("offset_um", offset_um);
        otf::capi::require("stage_velocity_um_s", stage_velocity_um_s);
        if (out_capacity < 1)
            throw otf::Error(OTF_E_CAPACITY, "out_capacity is 0 points; 1 is needed");
        const otf::trap::Vec3 next =
            model.step(point(offset_um, 0), point(stage_velocity_um_s, 0), dt_s);
        for (int k = 0; k < 3; ++k) out_offset_um[k] = next[k];
    });
}

OTF_API int otf_trap_escaped(int32_t* out_escaped, const otf_trap* trap, const double* offset_um) {
    return otf::capi::guard(__func__, otf::capi::error_of(trap), [&] {
        otf::capi::require("out_escaped", out_escaped);
        const auto& model = otf::capi::require("trap", trap)->model;
        *out_escaped = model.escaped(point(otf::capi::require("offset_um", offset_um), 0)) ? 1 : 0;
    });
}

OTF_API int otf_trap_last_error_copy(char* buf, size_t buf_len, const otf_trap* trap) {
    if (trap == nullptr) return OTF_E_NULL;
    return trap->error.copy_to(buf, buf_len);
}

}  // extern "C"
