#include "sim/experiments.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

#include "otforce/otforce.h"
#include "sim/world.hpp"

namespace otf::sim {

namespace {

constexpr double dt_s = 0.001;  // the 1 kHz haptic period
constexpr double pi = 3.14159265358979323846;

void check(int status) {
    if (status != OTF_OK) throw std::runtime_error(otf_last_error());
}

struct Free {
    void operator()(otf_scene* p) const { otf_scene_free(p); }
    void operator()(otf_frames* p) const { otf_frames_free(p); }
    void operator()(otf_guidance* p) const { otf_guidance_free(p); }
    void operator()(otf_governor* p) const { otf_governor_free(p); }
    void operator()(otf_teleop* p) const { otf_teleop_free(p); }
    void operator()(otf_session* p) const { otf_session_free(p); }
};
template <class T>
using Owned = std::unique_ptr<T, Free>;

template <class T, class New, class... Args>
Owned<T> make(New make_fn, Args... args) {
    T* raw = nullptr;
    check(make_fn(&raw, args...));
    return Owned<T>(raw);
}

// The rig of one steering task: the committed scene's guidance, a governor over the
// stage's travel and the teleoperation tick, with the beam's camera position chosen so the
// stage starts inside its travel.
struct Loop {
    Owned<otf_frames> frames;
    Owned<otf_guidance> guidance;
    Owned<otf_governor> governor;
    Owned<otf_teleop> teleop;
    Eigen::Vector3d beam_um;

    Loop(const otf_scene* scene, const Eigen::Vector3d& sphere_um, const Eigen::Vector3d& beam) : beam_um(beam) {
        frames = make<otf_frames>(otf_frames_new, static_cast<const otf_frames_options*>(nullptr));
        guidance = make<otf_guidance>(otf_guidance_new, scene, static_cast<const otf_frames*>(frames.get()),
                                      static_cast<const otf_guidance_options*>(nullptr));
        otf_governor_options g;
        check(otf_governor_options_init(&g, sizeof g));
        for (int i = 0; i < 3; ++i) g.travel_max_um[i] = 100.0;
        // The paper's own speed limit (section 5: 100 / 2.36 um/s), not the library's safer
        // default (80 % of it, physics.md section 4), so that Experiments I and II
        // reproduce the paper's rig.
        g.max_speed_um_s = 42.4;
        const Eigen::Vector3d stage = beam_um - sphere_um;
        governor = make<otf_governor>(otf_governor_new, stage.data(), static_cast<const otf_governor_options*>(&g));
        otf_teleop_options t;
        check(otf_teleop_options_init(&t, sizeof t));
        for (int i = 0; i < 3; ++i) t.beam_camera_um[i] = beam_um[i];
        teleop = make<otf_teleop>(otf_teleop_new, guidance.get(), governor.get(),
                                  static_cast<const otf_frames*>(frames.get()),
                                  static_cast<const otf_teleop_options*>(&t));
    }

    otf_teleop_output tick(double time_s, const Operator& hand) {
        otf_teleop_input in{};
        in.struct_size = sizeof in;
        in.time_s = time_s;
        for (int i = 0; i < 3; ++i) {
            in.stylus_mm[i] = hand.position_mm()[i];
            in.stylus_velocity_mm_s[i] = hand.velocity_mm_s()[i];
        }
        otf_teleop_output out{};
        out.struct_size = sizeof out;
        check(otf_teleop_tick(&out, teleop.get(), &in));
        return out;
    }
};

// Where the stylus must go for the sphere to reach `target_um`: the scale of physics.md section
// 2 from the engage point.
Eigen::Vector3d stylus_goal(const Eigen::Vector3d& sphere_start_um, const Eigen::Vector3d& target_um) {
    return (target_um - sphere_start_um) / 0.6;
}

Eigen::Vector3d displayed(Condition condition, const otf_teleop_output& out) {
    return condition == Condition::visual_haptic ? Eigen::Vector3d(out.force_N[0], out.force_N[1], out.force_N[2])
                                                 : Eigen::Vector3d::Zero();
}

// Experiment I's scene (paper Fig. 9): 4 um spheres; mobile ones at the corners of a 100 um
// field, the anchor at the centre, obstacles in between, binding sites facing the corners.
constexpr double fig9_radius_um = 2.0;
constexpr double fig9_corners[4][2] = {{10, 10}, {90, 10}, {10, 90}, {90, 90}};
constexpr double fig9_obstacles[8][2] = {{31, 33}, {68, 31}, {33, 69}, {71, 66}, {52, 27}, {26, 48}, {76, 53}, {47, 76}};
constexpr std::int32_t fig9_anchor_id = 100;

Owned<otf_scene> figure_nine_scene() {
    const double r = fig9_radius_um;
    const double angles[4] = {225, 315, 135, 45};
    Owned<otf_scene> scene = make<otf_scene>(otf_scene_new, static_cast<const otf_scene_options*>(nullptr));
    const double anchor[3] = {50, 50, r};
    check(otf_scene_add_sphere(scene.get(), fig9_anchor_id, OTF_ROLE_ANCHOR, anchor, r));
    for (int k = 0; k < 4; ++k) {
        const double c[3] = {fig9_corners[k][0], fig9_corners[k][1], r};
        check(otf_scene_add_sphere(scene.get(), 1 + k, OTF_ROLE_MOBILE, c, r));
    }
    for (int k = 0; k < 8; ++k) {
        const double c[3] = {fig9_obstacles[k][0], fig9_obstacles[k][1], r};
        check(otf_scene_add_sphere(scene.get(), 10 + k, OTF_ROLE_OBSTACLE, c, r));
    }
    check(otf_scene_set_pattern(scene.get(), fig9_anchor_id, angles, 4));
    return scene;
}

// Sphere k's turn: it is the trapped one, steered to site k; returns the site.
Eigen::Vector3d select_sphere(otf_scene* scene, int k) {
    check(otf_scene_set_trapped(scene, 1 + k));
    check(otf_scene_select_site(scene, static_cast<std::size_t>(k)));
    check(otf_scene_commit(scene));
    double sites[12];
    std::size_t n = 0;
    check(otf_scene_binding_sites(sites, 4, &n, scene));
    return {sites[3 * k], sites[3 * k + 1], sites[3 * k + 2]};
}

// Adds one sphere's run (or a part of it) to a trial: sums of durations, maxima of depths
// and angles.
void add_run(ExperimentOneTrial* trial, const ExperimentOneTrial& m) {
    trial->completion_time_s += m.completion_time_s;
    trial->steering_contact_s += m.steering_contact_s;
    trial->steering_max_penetration_um = std::max(trial->steering_max_penetration_um, m.steering_max_penetration_um);
    trial->binding_contact_s += m.binding_contact_s;
    trial->binding_max_penetration_um = std::max(trial->binding_max_penetration_um, m.binding_max_penetration_um);
    trial->binding_max_angle_deg = std::max(trial->binding_max_angle_deg, m.binding_max_angle_deg);
}

void add_run(ExperimentOneTrial* trial, const otf_trial_metrics& m) {
    add_run(trial, ExperimentOneTrial{m.completion_time_s, m.steering_contact_s, m.steering_max_penetration_um,
                                      m.binding_contact_s, m.binding_max_penetration_um, m.binding_max_angle_deg});
}

}  // namespace

RigRun::RigRun(otf_scene* scene, std::int32_t trapped_id) : scene_(scene), trapped_id_(trapped_id) {}

void RigRun::sample(double t_s, const Eigen::Vector3d& trap_um, const Eigen::Vector3d& bead_um,
                    const std::vector<WorldSphere>& specimen) {
    std::vector<const WorldSphere*> moved;
    for (const WorldSphere& s : specimen) {
        if (s.anchor || s.id == trapped_id_) continue;
        auto known = std::find_if(known_.begin(), known_.end(), [&](const auto& k) { return k.first == s.id; });
        if (known == known_.end()) known = known_.insert(known_.end(), {s.id, Eigen::Vector3d::Constant(NAN)});
        if (known->second != s.position_um) moved.push_back(&s), known->second = s.position_um;
    }
    if (!moved.empty()) {
        flush(t_s);
        for (const WorldSphere* s : moved) check(otf_scene_move(scene_, s->id, s->position_um.data()));
        check(otf_scene_commit(scene_));
    }
    if (std::isnan(first_s_)) first_s_ = t_s;
    last_s_ = t_s;
    times_.push_back(t_s);
    trap_path_.insert(trap_path_.end(), trap_um.data(), trap_um.data() + 3);
    bead_path_.insert(bead_path_.end(), bead_um.data(), bead_um.data() + 3);
}

ExperimentOneTrial RigRun::measured(const ExperimentOneTrial& body) {
    flush(-HUGE_VAL);
    ExperimentOneTrial m = body;
    m.completion_time_s = empty() ? 0.0 : last_s_ - first_s_;
    return m;
}

void RigRun::flush(double until_s) {
    if (times_.empty()) return;
    if (until_s > times_.back()) {
        times_.push_back(until_s);
        for (std::vector<double>* path : {&trap_path_, &bead_path_})
            path->insert(path->end(), path->end() - 3, path->end());
    }
    const std::pair<std::vector<double>*, ExperimentOneTrial*> bodies[2] = {{&trap_path_, &trap_}, {&bead_path_, &bead_}};
    for (const auto& body : bodies) {
        otf_trial_metrics m{};
        m.struct_size = sizeof m;
        check(otf_metrics_trial(&m, scene_, times_.data(), body.first->data(), times_.size()));
        add_run(body.second, m);
        body.first->clear();
    }
    times_.clear();
}

namespace {

// The deepest penetration of a sphere of radius_um at p_um into the specimen's spheres
// other than `self` and the anchor (depth > 0 is contact, as otforce/metrics.h counts it),
// and the sphere it is.
std::pair<double, std::int32_t> deepest(const std::vector<WorldSphere>& specimen, std::int32_t self,
                                        const Eigen::Vector3d& p_um, double radius_um) {
    std::pair<double, std::int32_t> d{-HUGE_VAL, 0};
    for (const WorldSphere& s : specimen)
        if (s.id != self && !s.anchor)
            d = std::max(d, {radius_um + s.radius_um - (p_um - s.position_um).norm(), s.id});
    return d;
}

// The operator drops the sphere when it sits on the goal (within 0.5 um, what the image
// shows at 0.2 um per pixel), or when it has come to rest within 1.5 um.
bool dropped(const Eigen::Vector3d& sphere, const Eigen::Vector3d& site, double settled_s) {
    const double off_goal = (sphere - site).norm();
    return off_goal < 0.5 || (off_goal < 1.5 && settled_s > 0.5);
}

}  // namespace

ExperimentOneTrial run_experiment_one(Condition condition, std::uint64_t seed, const OperatorParams& hand_params) {
    Owned<otf_scene> scene = figure_nine_scene();
    const double r = fig9_radius_um;
    ExperimentOneTrial trial;
    for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d site = select_sphere(scene.get(), k);
        const Eigen::Vector3d start(fig9_corners[k][0], fig9_corners[k][1], r);
        Loop loop(scene.get(), start, Eigen::Vector3d(100, 100, r));
        Operator hand(hand_params, Eigen::Vector3d::Zero(), static_cast<unsigned>(seed * 4 + k));
        check(otf_teleop_engage(loop.teleop.get(), hand.position_mm().data(), 0.0));
        const Eigen::Vector3d goal_mm = stylus_goal(start, site);
        std::vector<double> times, path;
        Eigen::Vector3d sphere = start, force = Eigen::Vector3d::Zero();
        double settled_s = 0;
        for (double t = 0; t < 60.0; t += dt_s) {
            hand.step(goal_mm, force, dt_s);
            const otf_teleop_output out = loop.tick(t, hand);
            const Eigen::Vector3d next(out.trapped_um[0], out.trapped_um[1], out.trapped_um[2]);
            settled_s = (next - sphere).norm() / dt_s < 1.0 ? settled_s + dt_s : 0.0;
            sphere = next;
            force = displayed(condition, out);
            times.push_back(t);
            path.insert(path.end(), sphere.data(), sphere.data() + 3);
            if (dropped(sphere, site, settled_s)) break;
        }
        otf_trial_metrics m{};
        m.struct_size = sizeof m;
        check(otf_metrics_trial(&m, scene.get(), times.data(), path.data(), times.size()));
        add_run(&trial, m);
        // The dropped sphere stays where it was left, an obstacle for the next one.
        check(otf_scene_move(scene.get(), 1 + k, sphere.data()));
    }
    return trial;
}

const char* const experiment_three_trace_header =
    "condition,seed,sphere,attempt,time_s,since_engage_s,trap_x_um,trap_y_um,trap_z_um,bead_x_um,bead_y_um,"
    "bead_z_um,trap_depth_um,touched_id,bead_depth_um,force_x_N,force_y_N,force_z_N,feedback_x_N,feedback_y_N,"
    "feedback_z_N,field_x_N,field_y_N,field_z_N,hand_vx_mm_s,hand_vy_mm_s,hand_vz_mm_s,flags,event\n";

ExperimentThreeTrial run_experiment_three(bool feel_trap, std::uint64_t seed, const OperatorParams& hand_params,
                                          std::FILE* trace) {
    constexpr double pixel_um = 0.2, detector_noise_um = 0.005;
    constexpr int frame_every = 10;  // the camera at 100 Hz
    const double r = fig9_radius_um;
    Owned<otf_scene> scene = figure_nine_scene();
    // The trap holds the bead 10 % of its radius above contact with the glass, where the
    // paper calibrated (h/r = 1.1), as in Experiment II, with the stage in the middle of
    // its z travel: the trap can follow the hand up as well as down. (At the end of its
    // travel it could not: a bead pressed against a sphere climbs it, since the axial
    // stiffness is a quarter of the lateral, and the hand, which feels it pulled down,
    // would push up in vain; README, Experiment III.)
    constexpr double stage_z_um = 50.0;
    const Eigen::Vector3d beam(100, 100, 1.1 * r + stage_z_um);
    std::vector<WorldSphere> spheres = {{fig9_anchor_id, true, {50, 50, r}, r, 0}};
    for (int k = 0; k < 4; ++k) spheres.push_back({1 + k, false, {fig9_corners[k][0], fig9_corners[k][1], r}, r, 0});
    for (int k = 0; k < 8; ++k) spheres.push_back({10 + k, false, {fig9_obstacles[k][0], fig9_obstacles[k][1], r}, r, 0});
    World world(spheres, beam, seed * 4 + 1);
    // The stage's speed limit for these 4 um spheres at h/r = 1.1 (physics.md section 4:
    // the bulk escape speed over Faxen's factor), 20 % below it: the paper's 42.4 um/s is
    // for its 3.5 um spheres, and would drag these out of the trap by itself.
    double viscosity = 0, gamma0 = 0, v_max = 0;
    check(otf_physics_water_viscosity(&viscosity, 20.0));
    check(otf_physics_stokes_drag(&gamma0, r, viscosity));
    check(otf_physics_max_safe_speed(&v_max, WorldPhysics().escape_force_pN / gamma0, r, 1.1 * r));
    std::mt19937_64 rng(seed * 4 + 2);
    std::normal_distribution<double> noise(0.0, detector_noise_um);
    const double angles[4] = {225, 315, 135, 45};
    ExperimentThreeTrial trial;
    for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d site = select_sphere(scene.get(), k);
        const Eigen::Vector3d start = world.position_um(1 + k);
        int attempt = 0;
        const Eigen::Vector3d goal_mm = stylus_goal(start, site);
        Operator hand(hand_params, Eigen::Vector3d::Zero(), static_cast<unsigned>(seed * 4 + k));
        RigRun run(scene.get(), 1 + k);
        Eigen::Vector3d sphere = start, force = Eigen::Vector3d::Zero();
        double t = 0, settled_s = 0;
        bool done = false;
        // One attempt per trapping: after an escape the operator traps the sphere again
        // where it is (the beam moved onto it) and goes on, in a new session.
        while (!done && t < 60.0) {
            // The focus 0.1 r above the sphere's centre, where it is: an escape can leave it
            // resting on another sphere, not on the glass.
            const Eigen::Vector3d stage = beam - world.position_um(1 + k) - Eigen::Vector3d(0, 0, 0.1 * r);
            // A sphere that escaped beyond the stage's reach is lost: not placed.
            if ((stage.array() < 0.0).any() || (stage.array() > 100.0).any()) break;
            world.step(stage, dt_s);  // the stage moves onto the sphere with none trapped
            if (world.trap(stage) != 1 + k) throw std::logic_error("sphere " + std::to_string(1 + k) + " is not under the beam");
            otf_session_options o;
            check(otf_session_options_init(&o, sizeof o));
            for (int i = 0; i < 3; ++i) o.beam_camera_um[i] = beam[i], o.travel_max_um[i] = 100.0;
            o.pixel_size_um = pixel_um;
            o.max_speed_um_s = 0.8 * v_max;
            o.feedback_mode = feel_trap ? OTF_FEEDBACK_BOTH : OTF_FEEDBACK_GUIDANCE;
            o.trap_radius_um = r;
            o.trap_height_um = 1.1 * r;
            o.detector_noise_um = detector_noise_um;
            otf_session* raw = nullptr;
            check(otf_session_new(&raw, stage.data(), &o));
            Owned<otf_session> session(raw);
            auto frame = [&](double exposure_s) {
                const std::vector<otf_sphere> seen =
                    camera_view(world.spheres(), world.stage_um(), pixel_um, Eigen::Vector2d::Zero());
                std::size_t known = 0;
                check(otf_session_detections(&known, session.get(), seen.data(), seen.size(), sizeof(otf_sphere), 500,
                                             500, exposure_s, nullptr));
            };
            otf_session_output out{};
            auto tick = [&] {
                otf_session_input in{};
                in.struct_size = sizeof in;
                in.time_s = t;
                for (int i = 0; i < 3; ++i) {
                    in.stylus_mm[i] = hand.position_mm()[i];
                    in.stylus_velocity_mm_s[i] = hand.velocity_mm_s()[i];
                }
                // The detector: the bead's true offset from the beam, plus its noise.
                const Eigen::Vector3d offset = world.position_um(1 + k) - (beam - world.stage_um());
                for (int i = 0; i < 3; ++i) in.bead_offset_um[i] = offset[i] + noise(rng);
                in.bead_offset_time_s = t;
                in.bead_offset_measured = 1;
                out = otf_session_output{};
                out.struct_size = sizeof out;
                check(otf_session_tick(&out, session.get(), &in));
                const WorldEvent event = world.step(Eigen::Map<const Eigen::Vector3d>(out.stage_target_um), dt_s);
                return event;
            };
            // The camera's first frames, then the task and the engage.
            for (int n = 0; n < 3 * frame_every; ++n, t += dt_s) {
                tick();
                if (n % frame_every == 0) frame(t);
            }
            int32_t ids[32], roles[32];
            std::size_t count = 0;
            check(otf_session_spheres(ids, roles, nullptr, nullptr, nullptr, 32, &count, session.get()));
            int32_t anchor_id = 0;
            for (std::size_t i = 0; i < count; ++i)
                if (roles[i] == OTF_ROLE_ANCHOR) anchor_id = ids[i];
            check(otf_session_set_binding(session.get(), 0, anchor_id, angles, 4, static_cast<std::size_t>(k)));
            check(otf_session_engage(session.get()));
            force.setZero();
            ++attempt;
            const double engaged_s = t;
            for (int n = 0; t < 60.0; ++n, t += dt_s) {
                hand.step(goal_mm, force, dt_s);
                const WorldEvent event = tick();
                const Eigen::Vector3d next = Eigen::Map<const Eigen::Vector3d>(out.trapped_um);
                settled_s = (next - sphere).norm() / dt_s < 1.0 ? settled_s + dt_s : 0.0;
                sphere = next;
                force = Eigen::Map<const Eigen::Vector3d>(out.force_N);
                const std::vector<WorldSphere> specimen = world.spheres();
                const Eigen::Vector3d bead = world.position_um(1 + k);
                run.sample(t, sphere, bead, specimen);
                if (trace != nullptr) {
                    const auto trap_depth = deepest(specimen, 1 + k, sphere, r);
                    std::fprintf(trace, "%s,%llu,%d,%d,%.3f,%.3f", feel_trap ? "V+H+F" : "V+H",
                                 static_cast<unsigned long long>(seed), 1 + k, attempt, t, t - engaged_s);
                    for (const Eigen::Vector3d* p : {&std::as_const(sphere), &bead})
                        std::fprintf(trace, ",%.4f,%.4f,%.4f", p->x(), p->y(), p->z());
                    // The depths keep their sign and size however small: contact is depth > 0.
                    std::fprintf(trace, ",%.6g,%d,%.6g", trap_depth.first, trap_depth.second,
                                 deepest(specimen, 1 + k, bead, r).first);
                    for (const double* f : {out.force_N, out.feedback_N, out.field_N})
                        std::fprintf(trace, ",%.5f,%.5f,%.5f", f[0], f[1], f[2]);
                    const Eigen::Vector3d& hv = hand.velocity_mm_s();
                    std::fprintf(trace, ",%.3f,%.3f,%.3f,%u,%s\n", hv.x(), hv.y(), hv.z(), out.flags,
                                 event == WorldEvent::escaped || (out.flags & OTF_SESSION_ESCAPED) ? "escaped"
                                 : event == WorldEvent::bound                                   ? "bound"
                                                                                                : "none");
                }
                if (n % frame_every == 0) frame(t);
                if (event == WorldEvent::escaped || (out.flags & OTF_SESSION_ESCAPED)) {
                    ++trial.escapes;
                    run.end_attempt(t + dt_s);
                    world.release();
                    break;
                }
                done = event == WorldEvent::bound || (out.flags & OTF_SESSION_FINISHED) || dropped(sphere, site, settled_s);
                if (done) break;
            }
        }
        if (!run.empty()) {  // else pushed out of reach before its turn
            add_run(&trial.measures, run.trap());
            const ExperimentOneTrial bead = run.bead();
            trial.bead_max_penetration_um = std::max(
                {trial.bead_max_penetration_um, bead.steering_max_penetration_um, bead.binding_max_penetration_um});
        }
        if (done) ++trial.placed;
        // The dropped sphere stays where it is, an obstacle for the next one.
        world.release();
        const Eigen::Vector3d left = world.position_um(1 + k);
        check(otf_scene_move(scene.get(), 1 + k, left.data()));
    }
    return trial;
}

std::vector<ExperimentTwoSphere> run_experiment_two(Condition condition, std::uint64_t seed,
                                                    const OperatorParams& hand_params) {
    // Section 8.2: a 3.69 um streptavidin anchor on the glass; biotin spheres of 3-3.9 um
    // bound to its left (180 degrees) and right (0 degrees) to form a horizontal line.
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> diameter(3.0, 3.9), lateral(-3.0, 3.0), depth(-0.4, 0.4);
    const double r_a = 3.69 / 2;
    const Eigen::Vector3d anchor(50, 50, r_a);
    const double sides[2] = {180, 0};
    std::vector<ExperimentTwoSphere> result;
    for (int k = 0; k < 2; ++k) {
        const double r_b = diameter(rng) / 2;
        // The trap holds the bead 10 % of its radius above contact with the glass, where the
        // paper calibrated (h/r = 1.1); where the operator thinks it is in z he cannot see.
        const double focus_um = 1.1 * r_b;
        const double side = sides[k] * pi / 180;
        const Eigen::Vector3d direction(std::cos(side), std::sin(side), 0);
        Eigen::Vector3d start = anchor + direction * 14.0 + Eigen::Vector3d(0, lateral(rng), focus_um - r_a + depth(rng));
        start.z() = std::max(start.z(), r_b);  // the glass is solid
        Owned<otf_scene> scene = make<otf_scene>(otf_scene_new, static_cast<const otf_scene_options*>(nullptr));
        check(otf_scene_add_sphere(scene.get(), 1, OTF_ROLE_MOBILE, start.data(), r_b));
        check(otf_scene_add_sphere(scene.get(), 2, OTF_ROLE_ANCHOR, anchor.data(), r_a));
        check(otf_scene_set_trapped(scene.get(), 1));
        check(otf_scene_set_pattern(scene.get(), 2, &sides[k], 1));
        check(otf_scene_select_site(scene.get(), 0));
        check(otf_scene_commit(scene.get()));
        const Eigen::Vector3d site = anchor + (r_a + r_b) * direction;

        Loop loop(scene.get(), start, Eigen::Vector3d(100, 100, 50));
        WorldSphere bead{1, false, start, r_b, false}, fixed{2, true, anchor, r_a, false};
        World world({bead, fixed}, loop.beam_um, seed * 2 + static_cast<std::uint64_t>(k));
        if (world.trap(loop.beam_um - start) != 1) throw std::logic_error("the bead is not under the beam");
        // The camera shows x and y only: the operator aims at the site's image, not its z.
        OperatorParams blind_z = hand_params;
        blind_z.sees_z = false;
        Operator hand(blind_z, Eigen::Vector3d::Zero(), static_cast<unsigned>(seed * 2 + k));
        check(otf_teleop_engage(loop.teleop.get(), hand.position_mm().data(), 0.0));
        const Eigen::Vector3d goal_mm = stylus_goal(start, site);

        ExperimentTwoSphere sphere;
        Eigen::Vector3d force = Eigen::Vector3d::Zero();
        for (double t = 0; t < 60.0; t += dt_s) {
            hand.step(goal_mm, force, dt_s);
            const otf_teleop_output out = loop.tick(t, hand);
            force = displayed(condition, out);
            const WorldEvent event =
                world.step(Eigen::Vector3d(out.stage_target_um[0], out.stage_target_um[1], out.stage_target_um[2]), dt_s);
            if (event == WorldEvent::none) continue;
            sphere.time_s = t;
            sphere.escaped = event == WorldEvent::escaped;
            sphere.bound = event == WorldEvent::bound;
            if (sphere.bound) {
                const Eigen::Vector3d bound = world.position_um(1) - anchor;
                sphere.angle_deviation_deg = std::fabs(std::atan2(direction.x() * bound.y() - direction.y() * bound.x(),
                                                                  direction.x() * bound.x() + direction.y() * bound.y())) *
                                             180 / pi;
                sphere.elevation_difference_um = std::fabs(bound.z());
            }
            break;
        }
        result.push_back(sphere);
    }
    return result;
}

}  // namespace otf::sim
