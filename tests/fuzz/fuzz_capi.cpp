// libFuzzer target: random sequences of C API calls with random arguments, on valid, NULL
// and freed-then-recreated handles, the rig session's included. Besides crashes and
// sanitizer reports, it checks the safety invariants on every call: forces finite and
// within the cap, stage commands within the travel and the speed limit.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "otforce/otforce.h"

namespace {

// Reads the fuzz input as a stream of typed values; past its end everything reads as 0.
class Input {
public:
    Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
    bool more() const { return pos_ < size_; }
    std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
    std::int32_t small_int() { return static_cast<std::int32_t>(byte() % 16) - 4; }
    // Mostly plausible numbers, sometimes the values that break naive code.
    double number() {
        static const double specials[] = {0.0, -0.0, 1e-300, -1.0, 1e300, NAN, INFINITY,
                                          -INFINITY, 1.75, 2e6, 4e-324};
        const std::uint8_t kind = byte();
        if (kind < 40) return specials[kind % (sizeof specials / sizeof specials[0])];
        std::int16_t raw = static_cast<std::int16_t>(byte() | (byte() << 8));
        return raw / 256.0;
    }
    void point(double out[3]) {
        for (int i = 0; i < 3; ++i) out[i] = number();
    }

private:
    const std::uint8_t* data_;
    std::size_t size_, pos_ = 0;
};

void require(bool condition, const char* what) {
    if (!condition) {
        std::fprintf(stderr, "invariant broken: %s\n", what);
        std::abort();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    Input in(data, size);
    otf_scene* scene = nullptr;
    otf_frames* frames = nullptr;
    otf_guidance* guidance = nullptr;
    otf_governor* governor = nullptr;
    otf_session* session = nullptr;
    double last_stage[3] = {0, 0, 0}, session_stage[3] = {0, 0, 0}, session_t = 0;
    for (int step = 0; step < 256 && in.more(); ++step) {
        double a[3], b[3], out[3 * 8];
        otf_guidance_options gopts;
        switch (in.byte() % 20) {
            case 0:
                otf_scene_free(scene);
                scene = nullptr;
                otf_scene_new(in.byte() & 1 ? &scene : nullptr, nullptr);
                break;
            case 1:
                in.point(a);
                otf_scene_add_sphere(scene, in.small_int(), in.small_int(), a, in.number());
                break;
            case 2:
                in.point(a);
                in.point(b);
                if (in.byte() & 1) otf_scene_add_capsule(scene, in.small_int(), a, b, in.number());
                else otf_scene_add_box(scene, in.small_int(), a, b);
                break;
            case 3:
                in.point(a);
                otf_scene_move(scene, in.small_int(), a);
                break;
            case 4:
                if (in.byte() & 1) otf_scene_set_trapped(scene, in.small_int());
                else otf_scene_remove(scene, in.small_int());
                break;
            case 5: {
                in.point(a);
                const std::size_t n = in.byte() % 4;
                if (in.byte() & 1) otf_scene_set_goal(scene, a);
                else otf_scene_set_pattern(scene, in.small_int(), n ? a : nullptr, n);
                otf_scene_select_site(scene, in.byte() % 4);
                break;
            }
            case 6:
                otf_scene_commit(scene);
                break;
            case 7: {
                otf_frames_free(frames);
                frames = nullptr;
                // Room for any struct_size a byte can claim, as a newer header's struct would
                // have; its tail is sometimes zero, sometimes not.
                union {
                    otf_frames_options options;
                    unsigned char bytes[256];
                } buffer;
                std::memset(buffer.bytes, in.byte() & 1 ? 0 : in.byte(), sizeof buffer.bytes);
                otf_frames_options_init(&buffer.options, sizeof buffer.options);
                buffer.options.pixel_size_um = in.byte() & 1 ? in.number() : 0.2;
                if ((in.byte() & 7) == 0) buffer.options.struct_size = in.byte();
                otf_frames_new(&frames, &buffer.options);
                break;
            }
            case 8:
                otf_guidance_free(guidance);
                guidance = nullptr;
                otf_guidance_options_init(&gopts, sizeof gopts);
                gopts.goal_kernel = in.small_int();
                gopts.obstacle_kernel = in.small_int();
                if (in.byte() & 1) gopts.beta_mm2_per_N = in.number();
                if (in.byte() & 1) gopts.force_max_N = in.number();
                otf_guidance_new(&guidance, scene, frames, in.byte() & 1 ? &gopts : nullptr);
                if (guidance) otf_guidance_engage(guidance, in.number());
                break;
            case 9: {
                otf_guidance_forces forces;
                std::memset(&forces, 0, sizeof forces);
                forces.struct_size = sizeof forces;
                // A stale value a failing call would leave behind if it wrote nothing.
                for (double& v : forces.total_N) v = 7.0;
                in.point(a);
                in.point(b);
                const int status = otf_guidance_evaluate(&forces, guidance, a, b, in.number());
                require(status == OTF_OK || (forces.total_N[0] == 0 && forces.total_N[1] == 0 &&
                                             forces.total_N[2] == 0 && (forces.flags & OTF_GUIDANCE_ZEROED)),
                        "an error gives zero force, flagged OTF_GUIDANCE_ZEROED");
                if (guidance == nullptr) break;
                double cap = 2.0;
                otf_guidance_options used;
                used.struct_size = sizeof used;
                if (otf_guidance_get_options(&used, guidance) == OTF_OK) cap = used.force_max_N;
                const double f = std::sqrt(forces.total_N[0] * forces.total_N[0] +
                                           forces.total_N[1] * forces.total_N[1] +
                                           forces.total_N[2] * forces.total_N[2]);
                require(std::isfinite(f) && f <= cap * (1 + 1e-12), "|F| finite and <= force_max_N");
                break;
            }
            case 10:
                if (guidance) {
                    in.point(a);
                    otf_guidance_field(out, out + 3, guidance, a);
                }
                break;
            case 11: {
                otf_governor_free(governor);
                governor = nullptr;
                in.point(a);
                otf_governor_new(&governor, a, nullptr);
                if (governor) otf_governor_position(last_stage, governor);
                break;
            }
            case 12:
                if (governor) {
                    std::uint32_t flags = 0;
                    in.point(a);
                    const double dt = in.number();
                    if (otf_governor_step(out, &flags, governor, a, dt) == OTF_OK) {
                        const double dx = out[0] - last_stage[0], dy = out[1] - last_stage[1],
                                     dz = out[2] - last_stage[2];
                        for (int i = 0; i < 3; ++i) require(out[i] >= 0 && out[i] <= 80, "inside the travel");
                        require(std::sqrt(dx * dx + dy * dy + dz * dz) <= 33.92 * std::fmin(dt, 0.01) * (1 + 1e-9) + 1e-12,
                                "no faster than v_max");
                        std::memcpy(last_stage, out, sizeof last_stage);
                    }
                }
                break;
            case 13: {
                std::size_t n = 0;
                std::int32_t ids[8];
                in.point(a);
                otf_scene_binding_sites(out, in.byte() % 9, &n, scene);
                otf_scene_contacts(ids, out, out + 8, in.byte() % 9, &n, scene, a, in.number());
                break;
            }
            case 14:
                if (guidance) {
                    static double path[3 * 64];
                    otf_plan_options popts;
                    otf_plan_result result;
                    otf_plan_options_init(&popts, sizeof popts);
                    popts.max_iterations = 200;  // bounded work per input
                    popts.fallback = in.byte() & 1;
                    result.struct_size = sizeof result;
                    in.point(a);
                    otf_plan_path(path, 64, &result, guidance, a, &popts);
                }
                break;
            case 15: {  // a session with a fuzzed geometry
                otf_session_free(session);
                session = nullptr;
                otf_session_options so;
                otf_session_options_init(&so, sizeof so);
                in.point(so.beam_camera_um);
                if (in.byte() & 1) so.pixel_size_um = in.number();
                if (in.byte() & 1) so.max_speed_um_s = in.number();
                in.point(a);
                if (otf_session_new(&session, a, in.byte() & 1 ? &so : nullptr) == OTF_OK)
                    std::memcpy(session_stage, a, sizeof session_stage);
                break;
            }
            case 16: {  // detections, a task, an engage, a finish
                otf_sphere spheres[4];
                std::memset(spheres, 0, sizeof spheres);
                const std::size_t n = in.byte() % 5;
                for (std::size_t k = 0; k < n; ++k) {
                    spheres[k].struct_size = sizeof spheres[k];
                    spheres[k].x_px = in.number();
                    spheres[k].y_px = in.number();
                    spheres[k].radius_px = in.number();
                    spheres[k].kind = in.small_int();
                }
                std::size_t known = 0;
                in.point(a);
                otf_session_detections(&known, session, spheres, n, sizeof spheres[0], in.small_int() + 100,
                                       in.small_int() + 100, in.number(), in.byte() & 1 ? a : nullptr);
                switch (in.byte() % 4) {
                    case 0: otf_session_set_goal(session, in.small_int(), a); break;
                    case 1: otf_session_set_binding(session, in.small_int(), in.small_int(), a, in.byte() % 4, in.byte() % 3); break;
                    case 2: otf_session_engage(session); break;
                    default: otf_session_finish(session, in.small_int()); break;
                }
                break;
            }
            case 17:
            case 18: {  // a tick: the force within the cap, the stage in its travel and speed
                otf_session_input si;
                otf_session_output so;
                std::memset(&si, 0, sizeof si);
                si.struct_size = sizeof si;
                si.buttons = in.byte() & 3;
                session_t += in.byte() & 1 ? 0.001 : in.number();
                si.time_s = in.byte() & 7 ? session_t : in.number();
                in.point(si.stylus_mm);
                in.point(si.stylus_velocity_mm_s);
                si.haptic_age_s = in.byte() & 3 ? 0 : in.number();
                si.stage_age_s = in.byte() & 3 ? 0 : in.number();
                si.stage_measured = in.byte() & 1;
                in.point(si.stage_measured_um);
                si.stage_measured_age_s = in.number();
                si.stage_status = in.byte() & 7 ? OTF_OK : -in.small_int();
                so.struct_size = sizeof so;
                otf_session_tick(&so, session, &si);
                if (session == nullptr) break;
                const double f = std::sqrt(so.force_N[0] * so.force_N[0] + so.force_N[1] * so.force_N[1] +
                                           so.force_N[2] * so.force_N[2]);
                require(std::isfinite(f) && f <= 2.0 * (1 + 1e-12), "session: |F| finite and <= 2 N");
                const double dx = so.stage_target_um[0] - session_stage[0], dy = so.stage_target_um[1] - session_stage[1],
                             dz = so.stage_target_um[2] - session_stage[2];
                for (int i = 0; i < 3; ++i)
                    require(so.stage_target_um[i] >= 0 && so.stage_target_um[i] <= 80, "session: inside the travel");
                otf_session_options used;
                used.struct_size = sizeof used;
                const double v_max = otf_session_get_options(&used, session) == OTF_OK ? used.max_speed_um_s : 33.92;
                require(std::sqrt(dx * dx + dy * dy + dz * dz) <= v_max * 0.01 * (1 + 1e-9) + 1e-12,
                        "session: no faster than v_max");
                std::memcpy(session_stage, so.stage_target_um, sizeof session_stage);
                break;
            }
            case 19: {  // what the control thread reads
                otf_session_event events[4];
                otf_session_summary summary;
                std::int32_t ids[8];
                std::size_t n = 0;
                char message[64];
                summary.struct_size = sizeof summary;
                otf_session_events(events, in.byte() % 5, &n, session, sizeof events[0]);
                otf_session_get_summary(&summary, session);
                otf_session_spheres(ids, nullptr, out, nullptr, nullptr, in.byte() % 9, &n, session);
                otf_session_outcome_copy(message, in.byte() % sizeof message, session);
                otf_session_stage_at(out, session, in.number());
                break;
            }
            default: {
                char message[64];
                otf_strerror(in.small_int());
                otf_last_error_copy(message, in.byte() % sizeof message);
                otf_scene_last_error_copy(message, sizeof message, scene);
                otf_guidance_last_error_copy(message, sizeof message, guidance);
                break;
            }
        }
    }
    otf_session_free(session);
    otf_guidance_free(guidance);
    otf_governor_free(governor);
    otf_frames_free(frames);
    otf_scene_free(scene);
    return 0;
}
