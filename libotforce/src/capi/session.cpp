// C entry points of otforce/session.h.
#include <cmath>
#include <cstring>
#include <string>

#include "capi/guard.hpp"
#include "capi/handles.hpp"
#include "capi/tick_flat.hpp"
#include "capi/records.hpp"
#include "guidance/governor.hpp"
#include "otforce/session.h"
#include "session/session.hpp"
#include "trap/trap_model.hpp"
#include "vision/detect.hpp"

struct otf_session {
    otf::session::Session session;
    otf::HandleError error;
};

namespace {

using otf::session::Session;

constexpr const char* options_name = "otf_session_options";
constexpr const char* input_name = "otf_session_input";
constexpr const char* output_name = "otf_session_output";
constexpr const char* event_name = "otf_session_event";
constexpr const char* summary_name = "otf_session_summary";
constexpr const char* sphere_name = "otf_sphere";

template <class Body>
int on_session(const char* function, const otf_session* handle, Body&& body) noexcept {
    return otf::capi::guard(function, otf::capi::error_of(handle), [&] {
        body(const_cast<otf_session*>(otf::capi::require("session", handle))->session);
    });
}

// A flat summary: the values into the caller's array of out_capacity.
template <std::size_t N>
void put_flat(double* out_values, std::size_t out_capacity, const double (&values)[N],
              const char* count_name) {
    otf::capi::require("out_values", out_values);
    otf::capi::require_capacity(out_capacity, N, count_name);
    std::memcpy(out_values, values, sizeof values);
}

// The escape calibration's speed limit, checked (session.h).
double escape_speed(const otf_escape_result* escape) {
    otf::capi::require("escape", escape);
    if (escape->converged != 1)
        throw otf::Error(OTF_E_DOMAIN, "the escape calibration did not converge: its speed "
                                       "limit must not be used");
    if (!(escape->governor_velocity_um_s > 0) || !std::isfinite(escape->governor_velocity_um_s))
        throw otf::Error(OTF_E_DOMAIN, "the escape calibration's governor_velocity_um_s is not a "
                                       "positive speed");
    return escape->governor_velocity_um_s;
}

// One tick, shared by the struct and flat forms: the input is built inside the guard so
// that a bad one takes the same fail-safe path as a failing tick.
template <class InputOf>
int tick(const char* function, otf_session_output* out, otf_session* session, InputOf&& input_of) {
    if (out == nullptr) return otf::capi::fail(otf::capi::error_of(session), function, OTF_E_NULL, "out is NULL");
    otf_session_output result{};
    const int status = otf::capi::guard(function, otf::capi::error_of(session), [&] {
        otf::check_struct_size(output_name, out->struct_size, Session::output_fields());
        otf::capi::require("session", session);
        session->session.tick(&result, input_of());
    });
    if (status == OTF_E_STRUCT_SIZE && session == nullptr) return status;
    if (status != OTF_OK) {
        // The safety rule: a tick that fails sends no force and holds the stage.
        if (session != nullptr) session->session.fail_safe(&result, status);
        else result = otf_session_output{};
    }
    if (otf::capi::guard(function, otf::capi::error_of(session), [&] {
            otf::write_options(output_name, out, out->struct_size, result, Session::output_fields());
        }) != OTF_OK)
        return OTF_E_STRUCT_SIZE;
    return status;
}

// A frame of width x height pixels in a row-major array of pixel_count (LabVIEW's 2-D array).
template <class Pixel>
int contiguous_frame(const char* function, size_t* out_count, otf_session* session,
                     const Pixel* pixels, size_t pixel_count, int32_t width, int32_t height,
                     double exposure_time_s, const double* stage_um) {
    return on_session(function, session, [&](Session& s) {
        otf::capi::require("out_count", out_count);
        if (width < 1 || height < 1 ||
            pixel_count != static_cast<size_t>(width) * static_cast<size_t>(height))
            throw otf::Error(OTF_E_INVALID_ARG, "pixel_count is " + std::to_string(pixel_count) +
                                                    "; it must be width x height");
        *out_count = s.frame({otf::capi::require("pixels", pixels), width, height,
                              sizeof(Pixel) * static_cast<size_t>(width),
                              sizeof(Pixel) == 1 ? OTF_PIXEL_GRAY8 : OTF_PIXEL_GRAY16},
                             exposure_time_s, stage_um);
    });
}

otf_sphere empty_sphere() {
    otf_sphere s{};
    s.struct_size = sizeof s;
    return s;
}

}  // namespace

extern "C" {

OTF_API int otf_session_options_init(otf_session_options* opts, uint32_t struct_size) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::write_options(options_name, otf::capi::require("opts", opts), struct_size,
                           Session::defaults(), Session::fields());
    });
}

OTF_API int otf_session_options_from_escape(otf_session_options* opts,
                                            const otf_escape_result* escape) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf_session_options o = otf::read_options(options_name, otf::capi::require("opts", opts),
                                                  Session::defaults(), Session::fields());
        o.max_speed_um_s = escape_speed(escape);
        if (!(escape->haptic_damping_Ns_per_mm > 0) || !std::isfinite(escape->haptic_damping_Ns_per_mm))
            throw otf::Error(OTF_E_DOMAIN, "the escape calibration's haptic_damping_Ns_per_mm is "
                                           "not a positive damping");
        o.damping_N_s_per_mm = escape->haptic_damping_Ns_per_mm;
        otf::write_options(options_name, opts, opts->struct_size, o, Session::fields());
    });
}

OTF_API int otf_session_options_from_trap(otf_session_options* opts, const otf_trap_options* trap) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf_session_options o = otf::read_options(options_name, otf::capi::require("opts", opts),
                                                  Session::defaults(), Session::fields());
        const otf_trap_options t =
            otf::read_options("otf_trap_options", otf::capi::require("trap", trap),
                              otf::trap::TrapModel::defaults(), otf::trap::TrapModel::fields());
        otf::trap::TrapModel checked(t);  // refuses what the model cannot use
        otf::feedback::set_trap(&o, t);
        otf::write_options(options_name, opts, opts->struct_size, o, Session::fields());
    });
}

OTF_API int otf_governor_options_from_escape(otf_governor_options* opts,
                                             const otf_escape_result* escape) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf_governor_options o =
            otf::read_options("otf_governor_options", otf::capi::require("opts", opts),
                              otf::Governor::defaults(), otf::Governor::fields());
        o.max_speed_um_s = escape_speed(escape);
        otf::write_options("otf_governor_options", opts, opts->struct_size, o, otf::Governor::fields());
    });
}

OTF_API int otf_session_new(otf_session** out, const double stage_um[3],
                            const otf_session_options* opts) {
    return otf::capi::guard(__func__, nullptr, [&] {
        otf::capi::require("out", out);
        const Eigen::Vector3d stage = otf::require_point("stage_um", stage_um);
        const otf_session_options options =
            otf::read_options(options_name, opts, Session::defaults(), Session::fields());
        *out = new otf_session{Session(stage, options), {}};
    });
}

OTF_API int otf_session_new_flat(otf_session** out, const double stage_um[3],
                                 const double beam_camera_um[3], double pixel_size_um,
                                 const double travel_min_um[3], const double travel_max_um[3],
                                 double max_speed_um_s, double force_max_N,
                                 double damping_N_s_per_mm) {
    otf_session_options o = Session::defaults();
    const int status = otf::capi::guard(__func__, nullptr, [&] {
        std::memcpy(o.beam_camera_um, otf::capi::require("beam_camera_um", beam_camera_um),
                    sizeof o.beam_camera_um);
        std::memcpy(o.travel_min_um, otf::capi::require("travel_min_um", travel_min_um),
                    sizeof o.travel_min_um);
        std::memcpy(o.travel_max_um, otf::capi::require("travel_max_um", travel_max_um),
                    sizeof o.travel_max_um);
        o.pixel_size_um = pixel_size_um;
        o.max_speed_um_s = max_speed_um_s;
        o.force_max_N = force_max_N;
        o.damping_N_s_per_mm = damping_N_s_per_mm;
    });
    return status != OTF_OK ? status : otf_session_new(out, stage_um, &o);
}

OTF_API void otf_session_free(otf_session* session) { delete session; }

OTF_API int otf_session_get_options(otf_session_options* opts, const otf_session* session) {
    return on_session(__func__, session, [&](Session& s) {
        otf::capi::require("opts", opts);
        otf::write_options(options_name, opts, opts->struct_size, s.options(), Session::fields());
    });
}

OTF_API int otf_session_frame(size_t* out_count, otf_session* session, const void* pixels,
                              int32_t width, int32_t height, size_t stride_bytes,
                              int32_t pixel_format, double exposure_time_s,
                              const double* stage_um) {
    return on_session(__func__, session, [&](Session& s) {
        otf::capi::require("out_count", out_count);
        *out_count = s.frame({otf::capi::require("pixels", pixels), width, height, stride_bytes, pixel_format},
                             exposure_time_s, stage_um);
    });
}

OTF_API int otf_session_frame_gray8(size_t* out_count, otf_session* session,
                                    const uint8_t* pixels, size_t pixel_count, int32_t width,
                                    int32_t height, double exposure_time_s,
                                    const double stage_um[3]) {
    return contiguous_frame(__func__, out_count, session, pixels, pixel_count, width, height,
                            exposure_time_s, stage_um);
}

OTF_API int otf_session_frame_gray16(size_t* out_count, otf_session* session,
                                     const uint16_t* pixels, size_t pixel_count, int32_t width,
                                     int32_t height, double exposure_time_s,
                                     const double stage_um[3]) {
    return contiguous_frame(__func__, out_count, session, pixels, pixel_count, width, height,
                            exposure_time_s, stage_um);
}

OTF_API int otf_session_detections(size_t* out_count, otf_session* session,
                                   const otf_sphere* spheres, size_t count, uint32_t sphere_size,
                                   int32_t width, int32_t height, double exposure_time_s,
                                   const double* stage_um) {
    return on_session(__func__, session, [&](Session& s) {
        otf::capi::require("out_count", out_count);
        std::vector<otf_sphere> found;
        if (count > 0)
            found = otf::capi::read_records(sphere_name, otf::capi::require("spheres", spheres), count,
                                            sphere_size, empty_sphere(),
                                            otf::vision::Detector::sphere_fields());
        *out_count = s.detections(found, width, height, exposure_time_s, stage_um);
    });
}

OTF_API int otf_session_detections_flat(size_t* out_count, otf_session* session,
                                        const double* x_px, const double* y_px,
                                        const double* radius_px, const int32_t* kind,
                                        size_t count, int32_t width, int32_t height,
                                        double exposure_time_s, const double stage_um[3]) {
    return on_session(__func__, session, [&](Session& s) {
        otf::capi::require("out_count", out_count);
        if (count > 1000000) throw otf::Error(OTF_E_INVALID_ARG, "count is larger than 10^6 spheres");
        std::vector<otf_sphere> found(count, empty_sphere());
        if (count > 0) {
            otf::capi::require("x_px", x_px);
            otf::capi::require("y_px", y_px);
            otf::capi::require("radius_px", radius_px);
            otf::capi::require("kind", kind);
        }
        for (size_t i = 0; i < count; ++i) {
            found[i].x_px = x_px[i];
            found[i].y_px = y_px[i];
            found[i].radius_px = radius_px[i];
            found[i].kind = kind[i];
        }
        *out_count = s.detections(found, width, height, exposure_time_s, stage_um);
    });
}

OTF_API int otf_session_set_binding(otf_session* session, int32_t trapped_id, int32_t anchor_id,
                                    const double* angles_deg, size_t count, size_t site) {
    return on_session(__func__, session, [&](Session& s) {
        if (count > 360) throw otf::Error(OTF_E_INVALID_ARG, "count is larger than 360 angles");
        std::vector<double> angles;
        if (count > 0) {
            otf::capi::require("angles_deg", angles_deg);
            angles.assign(angles_deg, angles_deg + count);
        }
        s.set_binding(trapped_id, anchor_id, std::move(angles), site);
    });
}

OTF_API int otf_session_set_goal(otf_session* session, int32_t trapped_id, const double goal_um[3]) {
    return on_session(__func__, session, [&](Session& s) {
        s.set_goal(trapped_id, Eigen::Map<const Eigen::Vector3d>(otf::capi::require("goal_um", goal_um)));
    });
}

OTF_API int otf_session_engage(otf_session* session) {
    return on_session(__func__, session, [&](Session& s) { s.request_engage(); });
}

OTF_API int otf_session_disengage(otf_session* session) {
    return on_session(__func__, session, [&](Session& s) { s.request_disengage(); });
}

OTF_API int otf_session_tick(otf_session_output* out, otf_session* session,
                             const otf_session_input* in) {
    return tick(__func__, out, session, [&] {
        return otf::read_options(input_name, otf::capi::require("in", in), otf_session_input{},
                                 Session::input_fields());
    });
}

OTF_API int otf_session_tick_flat(double* out_values, size_t out_capacity, uint32_t* out_flags,
                                  otf_session* session, int32_t buttons, double time_s,
                                  const double stylus_mm[3], const double stylus_velocity_mm_s[3],
                                  double haptic_age_s, double stage_age_s,
                                  const double stage_measured_um[3], double stage_measured_age_s,
                                  int32_t stage_measured, int32_t haptic_status,
                                  int32_t stage_status, int32_t camera_status) {
    const int status = otf::capi::guard(__func__, otf::capi::error_of(session), [&] {
        otf::capi::require("out_values", out_values);
        otf::capi::require("out_flags", out_flags);
        otf::capi::require_capacity(out_capacity, OTF_SESSION_FLAT_COUNT, "OTF_SESSION_FLAT_COUNT");
    });
    if (status != OTF_OK) return status;  // nowhere safe to write
    otf_session_output out{};
    out.struct_size = sizeof out;
    const int ticked = tick(__func__, &out, session, [&] {
        otf_session_input in{};
        in.struct_size = sizeof in;
        in.buttons = buttons;
        in.time_s = time_s;
        std::memcpy(in.stylus_mm, otf::capi::require("stylus_mm", stylus_mm), sizeof in.stylus_mm);
        std::memcpy(in.stylus_velocity_mm_s,
                    otf::capi::require("stylus_velocity_mm_s", stylus_velocity_mm_s),
                    sizeof in.stylus_velocity_mm_s);
        in.haptic_age_s = haptic_age_s;
        in.stage_age_s = stage_age_s;
        if (stage_measured != 0)
            std::memcpy(in.stage_measured_um, otf::capi::require("stage_measured_um", stage_measured_um),
                        sizeof in.stage_measured_um);
        in.stage_measured_age_s = stage_measured_age_s;
        in.stage_measured = stage_measured;
        in.haptic_status = haptic_status;
        in.stage_status = stage_status;
        in.camera_status = camera_status;
        return in;
    });
    otf::capi::put_tick_vectors(out_values, out);
    out_values[OTF_SESSION_FLAT_LOST_PERIODS] = static_cast<double>(out.lost_periods);
    if (out_capacity >= OTF_SESSION_FLAT_FEEDBACK_COUNT) {
        std::memcpy(out_values + OTF_SESSION_FLAT_TRAP_FORCE, out.trap_force_pN, sizeof out.trap_force_pN);
        std::memcpy(out_values + OTF_SESSION_FLAT_FEEDBACK, out.feedback_N, sizeof out.feedback_N);
    }
    *out_flags = out.flags;
    return ticked;
}

OTF_API int otf_session_bead_offset(otf_session* session, const double offset_um[3], double time_s) {
    return on_session(__func__, session, [&](Session& s) {
        s.bead_offset(time_s, Eigen::Map<const Eigen::Vector3d>(otf::capi::require("offset_um", offset_um)));
    });
}

OTF_API int otf_session_set_feedback(otf_session* session, int32_t mode, double gain_N_per_pN) {
    return on_session(__func__, session, [&](Session& s) { s.set_feedback(mode, gain_N_per_pN); });
}

OTF_API int otf_session_get_feedback_flat(double* out_values, size_t out_capacity,
                                          const otf_session* session) {
    return on_session(__func__, session, [&](Session& s) {
        const otf_session_summary m = s.summary();
        const double values[OTF_FEEDBACK_FLAT_COUNT] = {
            static_cast<double>(m.bead_offsets),    static_cast<double>(m.bead_offsets_refused),
            static_cast<double>(m.passivity_ticks), static_cast<double>(m.escape_warnings),
            m.filter_delay_s,                       m.filter_noise_pN,
            m.brownian_force_pN,                    m.passivity_energy_mJ,
            m.passivity_min_energy_mJ};
        put_flat(out_values, out_capacity, values, "OTF_FEEDBACK_FLAT_COUNT");
    });
}

OTF_API int otf_session_events(otf_session_event* out, size_t capacity, size_t* out_count,
                               otf_session* session, uint32_t event_size) {
    return on_session(__func__, session, [&](Session& s) {
        otf::capi::require("out_count", out_count);
        otf::check_struct_size(event_name, event_size, Session::event_fields());
        if (capacity > 0) otf::capi::require("out", out);
        std::size_t n = 0;
        otf_session_event e;
        unsigned char* bytes = reinterpret_cast<unsigned char*>(out);
        while (n < capacity && s.pop_event(&e)) {
            otf::write_options(event_name, reinterpret_cast<otf_session_event*>(bytes + n * event_size),
                               event_size, e, Session::event_fields());
            ++n;
        }
        *out_count = n;
    });
}

OTF_API int otf_session_events_flat(int32_t* out_kind, int32_t* out_device, int32_t* out_status,
                                    int32_t* out_sphere_id, double* out_time_s, size_t capacity,
                                    size_t* out_count, otf_session* session) {
    return on_session(__func__, session, [&](Session& s) {
        otf::capi::require("out_count", out_count);
        std::size_t n = 0;
        otf_session_event e;
        while (n < capacity && s.pop_event(&e)) {
            if (out_kind != nullptr) out_kind[n] = e.kind;
            if (out_device != nullptr) out_device[n] = e.device;
            if (out_status != nullptr) out_status[n] = e.status;
            if (out_sphere_id != nullptr) out_sphere_id[n] = e.sphere_id;
            if (out_time_s != nullptr) out_time_s[n] = e.time_s;
            ++n;
        }
        *out_count = n;
    });
}

OTF_API int otf_session_finish(otf_session* session, int32_t reason) {
    return on_session(__func__, session, [&](Session& s) { s.finish(reason); });
}

OTF_API int otf_session_get_summary(otf_session_summary* out, const otf_session* session) {
    return on_session(__func__, session, [&](Session& s) {
        otf::capi::require("out", out);
        otf::write_options(summary_name, out, out->struct_size, s.summary(), Session::summary_fields());
    });
}

OTF_API int otf_session_get_summary_flat(double* out_values, size_t out_capacity,
                                     const otf_session* session) {
    return on_session(__func__, session, [&](Session& s) {
        const otf_session_summary m = s.summary();
        const double values[OTF_SUMMARY_FLAT_COUNT] = {
            static_cast<double>(m.outcome),       static_cast<double>(m.valid),
            static_cast<double>(m.invalid_reasons), static_cast<double>(m.failed_device),
            static_cast<double>(m.failed_status), static_cast<double>(m.trapped_id),
            static_cast<double>(m.anchor_id),     static_cast<double>(m.ticks),
            static_cast<double>(m.trial_ticks),   static_cast<double>(m.faulted_ticks),
            static_cast<double>(m.lost_periods),  static_cast<double>(m.late_ticks),
            static_cast<double>(m.step_limited_ticks), static_cast<double>(m.frames),
            static_cast<double>(m.frames_refused), static_cast<double>(m.events_dropped),
            m.first_engage_s,                     m.outcome_s,
            m.last_tick_s,                        m.faulted_share,
            m.max_faulted_share,                  m.max_force_step_N,
            m.max_tick_gap_s};
        put_flat(out_values, out_capacity, values, "OTF_SUMMARY_FLAT_COUNT");
    });
}

OTF_API int otf_session_set_device_message(otf_session* session, int32_t device,
                                           const char* message) {
    return on_session(__func__, session, [&](Session& s) {
        s.set_device_message(device, otf::capi::require("message", message));
    });
}

OTF_API int otf_session_outcome_copy(char* buf, size_t buf_len, const otf_session* session) {
    int length = 0;
    const int status = on_session(__func__, session, [&](Session& s) {
        const std::string text = s.outcome_text();
        if (buf != nullptr && buf_len > 0) {
            const size_t n = std::min(text.size(), buf_len - 1);
            std::memcpy(buf, text.data(), n);
            buf[n] = '\0';
        }
        length = static_cast<int>(text.size());
    });
    return status != OTF_OK ? status : length;
}

OTF_API int otf_session_spheres(int32_t* out_ids, int32_t* out_roles, double* out_xyz_um,
                                double* out_radius_um, int32_t* out_flags, size_t capacity,
                                size_t* out_count, const otf_session* session) {
    return on_session(__func__, session, [&](Session& s) {
        otf::capi::require("out_count", out_count);
        const std::vector<otf::session::KnownSphere> spheres = s.spheres();
        if (capacity < spheres.size())
            throw otf::Error(OTF_E_CAPACITY, "capacity is " + std::to_string(capacity) + "; the session knows " +
                                                 std::to_string(spheres.size()) + " spheres");
        for (size_t i = 0; i < spheres.size(); ++i) {
            const otf::session::KnownSphere& k = spheres[i];
            if (out_ids != nullptr) out_ids[i] = k.id;
            if (out_roles != nullptr) out_roles[i] = k.role;
            if (out_xyz_um != nullptr) otf::capi::put_xyz(out_xyz_um + 3 * i, k.position_um);
            if (out_radius_um != nullptr) out_radius_um[i] = k.radius_um;
            if (out_flags != nullptr)
                out_flags[i] = (k.in_view ? OTF_SPHERE_IN_VIEW : 0) | (k.seen ? OTF_SPHERE_SEEN : 0) |
                               (k.held ? OTF_SPHERE_HELD : 0);
        }
        *out_count = spheres.size();
    });
}

OTF_API int otf_session_scene(otf_scene** out, const otf_session* session) {
    return on_session(__func__, session, [&](Session& s) {
        otf::capi::require("out", out);
        *out = otf::capi::scene_handle(s.scene());
    });
}

OTF_API int otf_session_stage_at(double* out_stage_um, const otf_session* session, double time_s) {
    return on_session(__func__, session, [&](Session& s) {
        otf::capi::require("out_stage_um", out_stage_um);
        otf::capi::put_xyz(out_stage_um, s.stage_at(time_s));
    });
}

OTF_API int otf_session_last_error_copy(char* buf, size_t buf_len, const otf_session* session) {
    if (session == nullptr) return OTF_E_NULL;
    return session->error.copy_to(buf, buf_len);
}

}  // extern "C"
