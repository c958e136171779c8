// C entry points of otforce/teleop.h.
#include <cstring>
#include <string>

#include "capi/guard.hpp"
#include "capi/handles.hpp"
#include "capi/tick_flat.hpp"
#include "otforce/teleop.h"
#include "teleop/teleop.hpp"

struct otf_teleop {
    otf::Teleop teleop;
    otf::HandleError error;
};

namespace {

constexpr const char* options_name = "otf_teleop_options";
constexpr const char* input_name = "otf_teleop_input";
constexpr const char* output_name = "otf_teleop_output";

// One tick, shared by the struct and the flat entry points: input_of() builds the input
// inside the guard, so a bad input takes the same fail-safe path as a failing tick.
template <class InputOf>
int tick(const char* function, otf_teleop_output* out, otf_teleop* teleop, InputOf&& input_of) {
    if (out == nullptr) return otf::capi::fail(otf::capi::error_of(teleop), function, OTF_E_NULL, "out is NULL");
    otf_teleop_output result{};
    const int status = otf::capi::guard(function, otf::capi::error_of(teleop), [&] {
        otf::check_struct_size(output_name, out->struct_size, otf::Teleop::output_fields());
        otf::capi::require("teleop", teleop);
        teleop->teleop.tick(&result, input_of());
    });
    if (status == OTF_E_STRUCT_SIZE && teleop == nullptr) return status;
    if (status != OTF_OK) {
        // The safety rule: a tick that fails sends no force and holds the stage.
        if (teleop != nullptr) teleop->teleop.fail_safe(&result);
        else result = otf_teleop_output{};
    }
    if (otf::capi::guard(function, otf::capi::error_of(teleop), [&] {
            otf::write_options(output_name, out, out->struct_size, result,
                               otf::Teleop::output_fields());
        }) != OTF_OK)
        return OTF_E_STRUCT_SIZE;
    return status;
}

}  // namespace

extern "C" {

OTF_API int otf_teleop_options_init(otf_teleop_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(options_name, otf::capi::require("opts", opts), struct_size,
                           otf::Teleop::defaults(), otf::Teleop::fields());
    });
}

OTF_API int otf_teleop_new(otf_teleop** out, otf_guidance* guidance, otf_governor* governor,
                           const otf_frames* frames, const otf_teleop_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        const auto& g = otf::capi::guidance_of(otf::capi::require("guidance", guidance));
        const auto& gov = otf::capi::governor_of(otf::capi::require("governor", governor));
        const double um_per_mm = otf::capi::frames_of(otf::capi::require("frames", frames))
                                     .scale(OTF_FRAME_HAPTIC_MM, OTF_FRAME_SAMPLE_UM);
        const otf_teleop_options options =
            otf::read_options(options_name, opts, otf::Teleop::defaults(), otf::Teleop::fields());
        *out = new otf_teleop{otf::Teleop(g, gov, um_per_mm, options), {}};
    });
}

OTF_API int otf_teleop_new_flat(otf_teleop** out, otf_guidance* guidance, otf_governor* governor,
                                const otf_frames* frames, const double beam_camera_um[3]) {
    if (beam_camera_um == nullptr)
        return otf::capi::fail(nullptr, __func__, OTF_E_NULL, "beam_camera_um is NULL");
    otf_teleop_options options = otf::Teleop::defaults();
    std::memcpy(options.beam_camera_um, beam_camera_um, sizeof options.beam_camera_um);
    return otf_teleop_new(out, guidance, governor, frames, &options);
}

OTF_API void otf_teleop_free(otf_teleop* teleop) { delete teleop; }

OTF_API int otf_teleop_engage(otf_teleop* teleop, const double stylus_mm[3], double time_s) {
    return otf::capi::guard(__func__, otf::capi::error_of(teleop), [&] {
        otf::capi::require("teleop", teleop);
        otf::capi::require("stylus_mm", stylus_mm);
        teleop->teleop.engage(Eigen::Map<const Eigen::Vector3d>(stylus_mm), time_s);
    });
}

OTF_API int otf_teleop_disengage(otf_teleop* teleop) {
    return otf::capi::guard(__func__, otf::capi::error_of(teleop), [&] {
        otf::capi::require("teleop", teleop)->teleop.disengage();
    });
}

OTF_API int otf_teleop_tick(otf_teleop_output* out, otf_teleop* teleop, const otf_teleop_input* in) {
    return tick(__func__, out, teleop, [&] {
        return otf::read_options(input_name, otf::capi::require("in", in), otf_teleop_input{},
                                 otf::Teleop::input_fields());
    });
}

OTF_API int otf_teleop_tick_flat(double* out_values, size_t out_capacity, uint32_t* out_flags,
                                 otf_teleop* teleop, uint32_t faults, double time_s,
                                 const double stylus_mm[3], const double stylus_velocity_mm_s[3],
                                 double haptic_age_s, double stage_age_s, double camera_age_s) {
    const int status = otf::capi::guard(__func__, otf::capi::error_of(teleop), [&] {
        otf::capi::require("out_values", out_values);
        otf::capi::require("out_flags", out_flags);
        otf::capi::require_capacity(out_capacity, OTF_TELEOP_FLAT_COUNT, "OTF_TELEOP_FLAT_COUNT");
    });
    if (status != OTF_OK) return status;  // nowhere safe to write
    otf_teleop_output out{};
    out.struct_size = sizeof out;
    const int ticked = tick(__func__, &out, teleop, [&] {
        otf_teleop_input input{};
        input.struct_size = sizeof input;
        input.faults = faults;
        input.time_s = time_s;
        std::memcpy(input.stylus_mm, otf::capi::require("stylus_mm", stylus_mm), sizeof input.stylus_mm);
        std::memcpy(input.stylus_velocity_mm_s,
                    otf::capi::require("stylus_velocity_mm_s", stylus_velocity_mm_s),
                    sizeof input.stylus_velocity_mm_s);
        input.haptic_age_s = haptic_age_s;
        input.stage_age_s = stage_age_s;
        input.camera_age_s = camera_age_s;
        return input;
    });
    otf::capi::put_tick_vectors(out_values, out);
    *out_flags = out.flags;
    return ticked;
}

OTF_API int otf_teleop_last_error_copy(char* buf, size_t buf_len, const otf_teleop* teleop) {
    if (teleop == nullptr) return OTF_E_NULL;
    return teleop->error.copy_to(buf, buf_len);
}

}  // extern "C"
