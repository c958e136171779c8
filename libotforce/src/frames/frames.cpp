#include "frames/frames.hpp"

#include <Eigen/Core>
#include <string>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace otf {

otf_frames_options Frames::defaults() {
    otf_frames_options o{};
    o.struct_size = sizeof o;
    o.pixel_size_um = constants::pixel_size_um;  // physics.md section 2
    o.image_px_per_haptic_mm = constants::image_px_per_haptic_mm;  // paper section 6
    // The 3.3 pN escape force (physics.md section 6) shown at the 2 N display cap (section 2).
    o.display_N_per_pN = 0.6;
    return o;
}

const std::array<FieldSpan, 4>& Frames::fields() {
    static const std::array<FieldSpan, 4> table = {
        OTF_FIELD(otf_frames_options, struct_size),
        OTF_FIELD(otf_frames_options, pixel_size_um),
        OTF_FIELD(otf_frames_options, image_px_per_haptic_mm),
        OTF_FIELD(otf_frames_options, display_N_per_pN),
    };
    return table;
}

Frames::Frames(const otf_frames_options& options) : options_(options) {
    require_positive("pixel_size_um", options.pixel_size_um);
    require_positive("image_px_per_haptic_mm", options.image_px_per_haptic_mm);
    require_positive("display_N_per_pN", options.display_N_per_pN);
    um_per_unit_[OTF_FRAME_SAMPLE_UM] = 1.0;
    um_per_unit_[OTF_FRAME_IMAGE_PX] = options.pixel_size_um;
    um_per_unit_[OTF_FRAME_HAPTIC_MM] = options.pixel_size_um * options.image_px_per_haptic_mm;
}

otf_frame Frames::frame_from_int(const char* name, int value) {
    switch (value) {
        case OTF_FRAME_SAMPLE_UM:
        case OTF_FRAME_IMAGE_PX:
        case OTF_FRAME_HAPTIC_MM:
            return static_cast<otf_frame>(value);
        default:
            throw Error(OTF_E_INVALID_ARG,
                        std::string(name) + " is " + std::to_string(value) +
                            "; it must be an otf_frame (OTF_FRAME_SAMPLE_UM, "
                            "OTF_FRAME_IMAGE_PX or OTF_FRAME_HAPTIC_MM)");
    }
}

double Frames::scale(otf_frame from, otf_frame to) const {
    return um_per_unit_[from] / um_per_unit_[to];
}

void Frames::convert(double* out, const double* in, std::size_t count, otf_frame from,
                     otf_frame to) const {
    using Points = Eigen::Matrix<double, 3, Eigen::Dynamic>;
    const Eigen::Map<const Points> source(in, 3, static_cast<Eigen::Index>(count));
    if (!source.allFinite())
        throw Error(OTF_E_INVALID_ARG, "xyz holds a NaN or Inf coordinate; nothing was converted");
    Eigen::Map<Points> target(out, 3, static_cast<Eigen::Index>(count));
    target = source * scale(from, to);  // coefficient-wise, so safe when out aliases in
}

double Frames::display_force_N(double particle_force_pN) const {
    return require_finite("particle_force_pN", particle_force_pN) * options_.display_N_per_pN;
}

double Frames::particle_force_pN(double display_force_N) const {
    return require_finite("display_force_N", display_force_N) / options_.display_N_per_pN;
}

}  // namespace otf
