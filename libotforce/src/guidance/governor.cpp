#include "guidance/governor.hpp"

#include <string>

#include "core/constants.hpp"
#include "core/error.hpp"

namespace otf {

otf_governor_options Governor::defaults() {
    otf_governor_options o{};
    o.struct_size = sizeof o;
    o.max_speed_um_s = constants::default_max_speed_um_s;  // physics.md section 4
    for (int i = 0; i < 3; ++i) {
        o.travel_min_um[i] = 0.0;
        o.travel_max_um[i] = 80.0;
    }
    o.max_dt_s = 0.01;
    return o;
}

const std::array<FieldSpan, 5>& Governor::fields() {
    static const std::array<FieldSpan, 5> table = {
        OTF_FIELD(otf_governor_options, struct_size),
        OTF_FIELD(otf_governor_options, max_speed_um_s),
        OTF_FIELD(otf_governor_options, travel_min_um),
        OTF_FIELD(otf_governor_options, travel_max_um),
        OTF_FIELD(otf_governor_options, max_dt_s),
    };
    return table;
}

Governor::Governor(const Eigen::Vector3d& start_um, const otf_governor_options& options)
    : options_(options),
      lo_um_(Eigen::Map<const Eigen::Vector3d>(options.travel_min_um)),
      hi_um_(Eigen::Map<const Eigen::Vector3d>(options.travel_max_um)) {
    require_positive("max_speed_um_s", options.max_speed_um_s);
    require_positive("max_dt_s", options.max_dt_s);
    if (!lo_um_.allFinite() || !hi_um_.allFinite())
        throw Error(OTF_E_INVALID_ARG, "the travel holds a NaN or Inf");
    if (!(lo_um_.array() < hi_um_.array()).all())
        throw Error(OTF_E_DOMAIN, "travel_min_um must be below travel_max_um on every axis");
    position_um_ = inside_travel("start_um", start_um);
}

Eigen::Vector3d Governor::inside_travel(const char* name, const Eigen::Vector3d& p) const {
    if (!((p.array() >= lo_um_.array()).all() && (p.array() <= hi_um_.array()).all()))
        throw Error(OTF_E_DOMAIN, std::string(name) + " lies outside the stage travel");
    return p;
}

void Governor::reset(const Eigen::Vector3d& position_um) {
    position_um_ = inside_travel("position_um", position_um);
}

std::uint32_t Governor::step(const Eigen::Vector3d& target_um, double dt_s) {
    require_non_negative("dt_s", dt_s);
    std::uint32_t flags = 0;
    const Eigen::Vector3d target = target_um.cwiseMax(lo_um_).cwiseMin(hi_um_);
    if (target != target_um) flags |= OTF_GOVERNOR_TRAVEL_CLAMPED;
    if (dt_s > options_.max_dt_s) {
        dt_s = options_.max_dt_s;
        flags |= OTF_GOVERNOR_DT_CLAMPED;
    }
    Eigen::Vector3d move = target - position_um_;
    const double length = move.norm();
    const double allowed = options_.max_speed_um_s * dt_s;
    if (length > allowed) {
        move *= allowed / length;
        flags |= OTF_GOVERNOR_SPEED_LIMITED;
    }
    // Both ends lie in the (convex) travel box, so every point between them does; the
    // clamp only absorbs rounding.
    position_um_ = (position_um_ + move).cwiseMax(lo_um_).cwiseMin(hi_um_);
    return flags;
}

}  // namespace otf
