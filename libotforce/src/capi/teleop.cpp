// C entry points of otforce/teleop.h.
#include "capi/guard.hpp"
#include "capi/handles.hpp"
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
        otf::Guidance& g = otf::capi::guidance_of(otf::capi::require("guidance", guidance));
        otf::Governor& gov = otf::capi::governor_of(otf::capi::require("governor", governor));
        const double um_per_mm = otf::capi::frames_of(otf::capi::require("frames", frames))
                                     .scale(OTF_FRAME_HAPTIC_MM, OTF_FRAME_SAMPLE_UM);
        const otf_teleop_options options =
            otf::read_options(options_name, opts, otf::Teleop::defaults(), otf::Teleop::fields());
        *out = new otf_teleop{otf::Teleop(g, gov, um_per_mm, options), {}};
    });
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
    if (out == nullptr) return otf::capi::fail(otf::capi::error_of(teleop), __func__, OTF_E_NULL, "out is NULL");
    otf_teleop_output result{};
    const int status = otf::capi::guard(__func__, otf::capi::error_of(teleop), [&] {
        otf::check_struct_size(output_name, out->struct_size, otf::Teleop::output_fields());
        otf::capi::require("teleop", teleop);
        otf_teleop_input input{};
        const otf_teleop_input blank = input;
        input = otf::read_options(input_name, otf::capi::require("in", in), blank,
                                  otf::Teleop::input_fields());
        teleop->teleop.tick(&result, input);
    });
    if (status == OTF_E_STRUCT_SIZE && teleop == nullptr) return status;
    if (status != OTF_OK) {
        // The safety rule: a tick that fails sends no force and holds the stage.
        if (teleop != nullptr) teleop->teleop.fail_safe(&result);
        else result = otf_teleop_output{};
    }
    if (otf::capi::guard(__func__, otf::capi::error_of(teleop), [&] {
            otf::write_options(output_name, out, out->struct_size, result,
                               otf::Teleop::output_fields());
        }) != OTF_OK)
        return OTF_E_STRUCT_SIZE;
    return status;
}

OTF_API int otf_teleop_last_error_copy(char* buf, size_t buf_len, const otf_teleop* teleop) {
    if (teleop == nullptr) return OTF_E_NULL;
    return teleop->error.copy_to(buf, buf_len);
}

}  // extern "C"
