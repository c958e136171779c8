#include "sim/rig.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>

#include "clock.hpp"
#include "core/error.hpp"
#include "otforce/sim.h"
#include "sim/specimen.hpp"
#include "uri/uri.hpp"

namespace otf::drivers {

namespace {

// The trap's Langevin step must resolve its relaxation time (otforce/trap.h).
constexpr double step_s = 0.0005;
// A world nobody touched for longer replays only this much in full (otforce/sim.h).
constexpr double replay_window_s = 2.0;
constexpr std::size_t max_events = 1024;
constexpr std::size_t exposures_kept = 4;
// The simulated person: a press lasts 0.1 s, and it waits until the screen has shown the
// devices healthy and itself disengaged for 0.2 s before pressing (otforce/sim.h).
constexpr double press_s = 0.1, healthy_wait_s = 0.2;



Eigen::Vector3d vec(const std::array<double, 3>& a) { return Eigen::Vector3d(a[0], a[1], a[2]); }

// A world's operator keeps its hand on the stylus: the model of otf-sim's experiments, on
// the rig, where the camera shows x and y only.
otf::sim::OperatorParams rig_operator() {
    otf::sim::OperatorParams p;
    p.sees_z = false;
    return p;
}

}  // namespace

Rig::Rig(std::string name, std::vector<otf::sim::WorldSphere> spheres, const RigOptions& options)
    : name_(std::move(name)),
      options_(options),
      world_(std::move(spheres), options.beam_camera_um, options.seed, options.physics),
      time_s_(options.manual_clock ? 0.0 : monotonic_s()),
      manual_now_s_(0.0),
      stage_(StageParams{}, {options.stage_start_um.x(), options.stage_start_um.y(), options.stage_start_um.z()},
             time_s_) {
    world_.step(options.stage_start_um, 0.0);
}

double Rig::now() const {
    if (!options_.manual_clock) return monotonic_s();
    std::lock_guard<PiMutex> lock(mutex_);
    return now_locked();
}

double Rig::now_locked() const { return options_.manual_clock ? manual_now_s_ : monotonic_s(); }

double Rig::time() {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    return t;
}

void Rig::advance(double dt_s) {
    if (!options_.manual_clock)
        throw Error(OTF_E_INVALID_ARG, "world '" + name_ + "' runs on CLOCK_MONOTONIC: it cannot be advanced");
    std::lock_guard<PiMutex> lock(mutex_);
    manual_now_s_ += dt_s;
    step_to(manual_now_s_);
}

Eigen::Vector3d Rig::stage_at(double time_s) const { return vec(stage_.position_at(time_s)); }

Eigen::Vector3d Rig::held_position() const {
    const std::int32_t id = world_.trapped_id();
    if (id != 0) return world_.position_um(id);
    return options_.beam_camera_um - stage_at(time_s_);
}

void Rig::push_event(double time_s, std::int32_t kind, std::int32_t sphere, std::int32_t anchor,
                     const Eigen::Vector3d& at) {
    if (events_.size() == max_events) {
        events_.pop_front();
        ++events_dropped_;
    }
    events_.push_back(RigEvent{kind, sphere, anchor, time_s, at});
}

// The state after a step stands for the physics' time within half a step of it: each
// exposure window [mid - E/2, mid + E/2] takes every state weighted by that cell's overlap
// with the window, so a frame shows where the spheres were on average while it was
// exposed (the camera-averaging of Wong and Halvorsen, Opt. Express 14, 12517 (2006),
// physics.md section 6) and a zero exposure the state nearest its instant.
void Rig::record_exposures() {
    const double cell_start = time_s_ - 0.5 * step_s, cell_end = time_s_ + 0.5 * step_s;
    std::vector<otf::sim::WorldSphere> now;  // read once, for every camera that needs it
    for (Camera& c : cameras_) {
        if (!c.attached) continue;
        for (;;) {
            const double mid = c.first_s + static_cast<double>(c.next_index) * c.period_s;
            const double start = mid - 0.5 * c.exposure_s, end = mid + 0.5 * c.exposure_s;
            const double overlap = std::min(cell_end, end) - std::max({cell_start, c.covered_s, start});
            if (overlap > 0 || (c.exposure_s == 0 && mid <= cell_end)) {
                if (now.empty()) now = world_.spheres();
                // A sphere added during the exposure: it is the part from here on.
                if (c.centre_sums.size() != now.size()) {
                    c.centre_sums.assign(now.size(), Eigen::Vector3d::Zero());
                    c.stage_sum.setZero();
                    c.weight_s = 0;
                }
                const double w = std::max(overlap, 0.0);
                for (std::size_t i = 0; i < now.size(); ++i) c.centre_sums[i] += w * now[i].position_um;
                c.stage_sum += w * stage_at(time_s_);
                c.weight_s += w;
            }
            if (end > cell_end) break;
            // The exposure is over: its average (the state itself if it had no weight).
            if (now.empty()) now = world_.spheres();
            Exposure e{c.next_index, mid, stage_at(time_s_), now};
            if (c.weight_s > 0 && c.centre_sums.size() == now.size()) {
                e.stage_um = c.stage_sum / c.weight_s;
                for (std::size_t i = 0; i < now.size(); ++i) e.spheres[i].position_um = c.centre_sums[i] / c.weight_s;
            }
            c.recorded.push_back(std::move(e));
            if (c.recorded.size() > exposures_kept) c.recorded.pop_front();
            ++c.next_index;
            c.centre_sums.clear();
            c.stage_sum.setZero();
            c.weight_s = 0;
        }
        c.covered_s = std::max(c.covered_s, cell_end);
    }
}

// The operator's eyes and hand, for one step ending at time_s (otforce/sim.h, Operator).
void Rig::step_hand(double time_s) {
    Hand& h = *hand_;
    if (h.pressing && time_s >= h.press_end_s) h.pressing = false;
    const bool healthy = !std::isnan(h.healthy_since_s) && time_s - h.healthy_since_s >= healthy_wait_s;
    if (h.presses && goal_um_ && !h.engaged && !h.pressing && healthy && time_s - h.last_press_s >= press_s + healthy_wait_s) {
        h.pressing = true;
        h.press_end_s = time_s + press_s;
        h.last_press_s = time_s;
        h.engaged = true;
        aim_hand();
        push_event(time_s, OTF_SIM_EVENT_PRESSED, 0, 0, held_position());
    }
    h.model.step(h.reach_mm, h.felt_N, step_s);
}

// Where the stylus must go for the held sphere to reach the goal, from where it is now:
// the scale of physics.md section 2. Without a goal the hand holds still.
void Rig::aim_hand() {
    Hand& h = *hand_;
    h.reach_mm = h.model.position_mm();
    if (goal_um_) h.reach_mm += (*goal_um_ - held_position()) / options_.operator_um_per_mm;
}

void Rig::step_to(double time_s) {
    if (time_s - time_s_ > replay_window_s + step_s) {
        // Nobody looked: the free spheres diffuse over the gap; the rest waits.
        const double skipped = std::floor((time_s - time_s_ - replay_window_s) / step_s) * step_s;
        world_.diffuse_free(skipped);
        time_s_ += skipped;
        for (Camera& c : cameras_)
            if (c.attached && time_s_ > c.first_s) {
                const auto next = static_cast<std::uint64_t>(std::ceil((time_s_ - c.first_s) / c.period_s));
                if (next > c.next_index) {  // the exposures skipped, and the open one with them
                    c.next_index = next;
                    c.centre_sums.clear();
                    c.stage_sum.setZero();
                    c.weight_s = 0;
                }
            }
    }
    while (time_s_ + step_s <= time_s + 1e-9) {
        record_exposures();
        const double next = time_s_ + step_s;
        if (hand_) step_hand(next);
        const std::int32_t bead = world_.trapped_id();
        const otf::sim::WorldEvent event = world_.step(stage_at(next), step_s);
        time_s_ = next;
        if (event == otf::sim::WorldEvent::none) continue;
        const otf::sim::WorldSphere s = world_.sphere(bead);
        push_event(time_s_, event == otf::sim::WorldEvent::bound ? OTF_SIM_EVENT_BOUND : OTF_SIM_EVENT_ESCAPED, bead, s.bound_to,
                   s.position_um);
    }
    record_exposures();
}

void Rig::attach_stage(const StageParams& params) {
    std::lock_guard<PiMutex> lock(mutex_);
    if (stage_attached_) throw Error(OTF_E_INVALID_ARG, "sim: world '" + name_ + "' has a stage already");
    const double t = now_locked();
    step_to(t);
    std::array<double, 3> start = stage_.position_at(t);
    for (double& v : start) v = std::clamp(v, 0.0, params.travel_um);
    stage_ = StageModel(params, start, t);
    stage_attached_ = true;
}

void Rig::detach_stage() {
    std::lock_guard<PiMutex> lock(mutex_);
    stage_attached_ = false;
}

std::array<double, 3> Rig::stage_position() {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    return stage_.position_at(t);
}

void Rig::stage_command(const std::array<double, 3>& setpoint_um, int axes) {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    stage_.command(setpoint_um, axes, t);
}

void Rig::attach_operator(bool presses_to_engage) {
    std::lock_guard<PiMutex> lock(mutex_);
    if (hand_) throw Error(OTF_E_INVALID_ARG, "sim: world '" + name_ + "' has a haptic device already");
    step_to(now_locked());
    hand_.emplace(Hand{otf::sim::Operator(rig_operator(), Eigen::Vector3d::Zero(), static_cast<unsigned>(options_.seed)),
                       presses_to_engage});
    hand_->healthy_since_s = time_s_;
}

void Rig::detach_operator() {
    std::lock_guard<PiMutex> lock(mutex_);
    hand_.reset();
}

StylusSample Rig::stylus() {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    StylusSample s;
    s.position_mm = hand_->model.position_mm();
    s.velocity_mm_s = hand_->model.velocity_mm_s();
    s.buttons = hand_->pressing ? 1 : 0;
    return s;
}

void Rig::feel(const Eigen::Vector3d& force_N) {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    hand_->felt_N = force_N;
}

int Rig::attach_camera(double fps, double exposure_s) {
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(now_locked());
    Camera c;
    c.attached = true;
    c.period_s = 1.0 / fps;
    c.exposure_s = exposure_s;
    // Frame 0's exposure starts now: its middle lies half an exposure on (at least one step,
    // so that it is recorded by a step still to come).
    c.first_s = time_s_ + std::max(0.5 * exposure_s, step_s);
    c.covered_s = time_s_;
    for (std::size_t slot = 0; slot < cameras_.size(); ++slot)
        if (!cameras_[slot].attached) {
            cameras_[slot] = std::move(c);
            return static_cast<int>(slot);
        }
    cameras_.push_back(std::move(c));
    return static_cast<int>(cameras_.size() - 1);
}

void Rig::detach_camera(int slot) {
    std::lock_guard<PiMutex> lock(mutex_);
    cameras_[static_cast<std::size_t>(slot)] = Camera{};
}

Exposure Rig::next_exposure(int slot, std::optional<std::uint64_t> after, double deadline_s) {
    std::unique_lock<PiMutex> lock(mutex_);
    for (;;) {
        const double t = now_locked();
        step_to(t);
        const Camera& c = cameras_[static_cast<std::size_t>(slot)];
        for (auto e = c.recorded.rbegin(); e != c.recorded.rend(); ++e)
            if ((!after || e->index > *after) && e->time_s + 0.5 * c.exposure_s <= t + 1e-9) return *e;
        // The next exposure after `after` to finish: the oldest recorded one, else the next
        // to be recorded.
        const std::uint64_t newer = after ? *after + 1 : 0;
        std::uint64_t wanted = std::max(newer, c.next_index);
        for (const Exposure& e : c.recorded)
            if (e.index >= newer) {
                wanted = e.index;
                break;
            }
        const double end_s = c.first_s + static_cast<double>(wanted) * c.period_s + 0.5 * c.exposure_s;
        if (options_.manual_clock) {
            manual_now_s_ = std::max(manual_now_s_, end_s + 0.5 * step_s);
            continue;
        }
        if (t >= deadline_s)
            throw Error(OTF_E_TIMEOUT, "sim: world '" + name_ + "' gave its camera no frame in time");
        lock.unlock();
        sleep_until(std::min(end_s + 0.5 * step_s, deadline_s));
        lock.lock();
    }
}

void Rig::add_sphere(const otf::sim::WorldSphere& sphere) {
    check_specimen_sphere(sphere, "sim: sphere " + std::to_string(sphere.id));
    std::lock_guard<PiMutex> lock(mutex_);
    try {
        world_.add(sphere);
    } catch (const std::invalid_argument& e) {
        throw Error(OTF_E_INVALID_ARG, std::string("sim: ") + e.what());
    }
}

void Rig::place_sphere(std::int32_t id, const Eigen::Vector3d& position_um) {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    try {
        const otf::sim::WorldSphere s = world_.sphere(id);
        check_specimen_sphere(otf::sim::WorldSphere{id, s.anchor, position_um, s.radius_um, 0},
                              "sim: sphere " + std::to_string(id));
        const bool held = world_.trapped_id() == id;
        world_.place(id, position_um);
        if (held) push_event(time_s_, OTF_SIM_EVENT_RELEASED, id, 0, position_um);
    } catch (const std::invalid_argument& e) {
        throw Error(OTF_E_INVALID_ARG, std::string("sim: ") + e.what());
    }
}

std::int32_t Rig::trap() {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    const std::int32_t before = world_.trapped_id();
    const std::int32_t id = world_.trap(stage_at(time_s_));
    if (id != 0 && id != before) push_event(time_s_, OTF_SIM_EVENT_TRAPPED, id, 0, world_.position_um(id));
    return id;
}

void Rig::release() {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    const std::int32_t id = world_.release();
    if (id != 0) push_event(time_s_, OTF_SIM_EVENT_RELEASED, id, 0, world_.position_um(id));
}

void Rig::set_goal(const Eigen::Vector3d& goal_um) {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    goal_um_ = goal_um;
    if (hand_ && hand_->engaged) aim_hand();
}

void Rig::show(std::uint32_t screen) {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    if (!hand_) return;
    Hand& h = *hand_;
    if (screen & OTF_SIM_SCREEN_FAULT) {
        h.healthy_since_s = std::numeric_limits<double>::quiet_NaN();
        h.engaged = false;
        h.reach_mm = h.model.position_mm();  // the force is gone: the hand stops
        return;
    }
    if (std::isnan(h.healthy_since_s)) h.healthy_since_s = time_s_;
    if (screen & OTF_SIM_SCREEN_ENGAGED) {
        if (!h.engaged) aim_hand();  // engaged by someone else (a key): reach from here
        h.engaged = true;
    } else if (h.engaged && time_s_ - h.last_press_s >= press_s + healthy_wait_s) {
        // The screen still says disengaged well after the press: it did not take.
        h.engaged = false;
        h.reach_mm = h.model.position_mm();
    }
}

Rig::BeadOffset Rig::bead_offset() {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    BeadOffset out{time_s_, std::nullopt};
    const std::int32_t id = world_.trapped_id();
    if (id != 0) out.offset_um = world_.position_um(id) - (options_.beam_camera_um - stage_at(time_s_));
    return out;
}

std::optional<std::pair<std::int32_t, Eigen::Vector3d>> Rig::bead() {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    const std::int32_t id = world_.trapped_id();
    if (id == 0) return std::nullopt;
    return std::make_pair(id, world_.position_um(id));
}

otf::sim::WorldSphere Rig::sphere(std::int32_t id) {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    try {
        return world_.sphere(id);
    } catch (const std::invalid_argument& e) {
        throw Error(OTF_E_INVALID_ARG, std::string("sim: ") + e.what());
    }
}

std::size_t Rig::take_events(RigEvent* out, std::size_t capacity, std::uint64_t* dropped) {
    const double t = now();
    std::lock_guard<PiMutex> lock(mutex_);
    step_to(t);
    std::size_t n = 0;
    for (; n < capacity && !events_.empty(); ++n) {
        out[n] = events_.front();
        events_.pop_front();
    }
    if (dropped != nullptr) *dropped = events_dropped_;
    return n;
}

// --- the registry ---------------------------------------------------------------------

namespace {

struct Registry {
    std::mutex mutex;
    std::map<std::string, std::weak_ptr<Rig>> worlds;
};

Registry& registry() {
    static Registry r;
    return r;
}

}  // namespace

std::string checked_world_name(const std::string& name) {
    bool ok = !name.empty() && name.size() <= 64;
    for (char c : name) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.');
    if (!ok)
        throw Error(OTF_E_INVALID_ARG, "sim: the world name '" + name +
                                           "' must be 1 to 64 letters, digits, '-', '_' or '.'");
    return name;
}

std::string world_name(const Uri& uri) { return checked_world_name(uri.text("world", "default")); }

std::shared_ptr<Rig> create_world(const std::string& name, std::vector<otf::sim::WorldSphere> spheres,
                                  const RigOptions& options) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    auto& slot = r.worlds[checked_world_name(name)];
    if (slot.lock()) throw Error(OTF_E_INVALID_ARG, "sim: a world called '" + name + "' exists already");
    auto made = std::make_shared<Rig>(name, std::move(spheres), options);
    slot = made;
    return made;
}

std::shared_ptr<Rig> find_world(const std::string& name) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    const auto it = r.worlds.find(checked_world_name(name));
    return it == r.worlds.end() ? nullptr : it->second.lock();
}

std::shared_ptr<Rig> open_world(const Uri& uri) {
    const std::string name = world_name(uri);
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    auto& slot = r.worlds[name];
    if (auto found = slot.lock()) return found;
    auto made = std::make_shared<Rig>(name, default_specimen(), RigOptions{});
    slot = made;
    return made;
}

}  // namespace otf::drivers
