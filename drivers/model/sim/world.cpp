#include "sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace otf::sim {

namespace {

void check(int status) {
    if (status != OTF_OK) throw std::runtime_error(otf_last_error());
}

constexpr double boltzmann_pN_um_per_K = 1.380649e-5;  // k_B in pN um / K (exact, SI 2019)

// Free diffusion is exact for any step, and a free sphere moves ~0.03 um in 10 ms near the
// glass: stepping the free spheres that often, not every trap step, keeps a large specimen
// cheap without changing what the bead meets.
constexpr double free_diffusion_step_s = 0.01;

// A bead binds while its surface is within reach of the anchor's: the biotin-streptavidin
// link and its spacer span about 10 nm, so a thermal gap of a few nm does not break contact.
constexpr double link_reach_um = 0.01;

}  // namespace

World::World(std::vector<WorldSphere> spheres, const Eigen::Vector3d& beam_camera_um, std::uint64_t seed,
             const WorldPhysics& physics)
    : beam_camera_um_(beam_camera_um), physics_(physics), rng_(seed) {
    check(otf_physics_water_viscosity(&viscosity_pa_s_, physics_.temperature_c));
    for (const WorldSphere& s : spheres) add(s);
}

World::~World() { otf_trap_free(trap_); }

WorldSphere* World::find(std::int32_t id) {
    for (WorldSphere& s : spheres_)
        if (s.id == id) return &s;
    return nullptr;
}

const WorldSphere* World::find(std::int32_t id) const {
    for (const WorldSphere& s : spheres_)
        if (s.id == id) return &s;
    return nullptr;
}

// Stokes-Einstein: D = k_B T / gamma, gamma with Faxen's factor at the sphere's height
// (physics.md section 6).
double World::diffusion_um2_s(const WorldSphere& s) const {
    double gamma = 0, faxen = 1;
    check(otf_physics_stokes_drag(&gamma, s.radius_um, viscosity_pa_s_));
    if (s.position_um.z() > s.radius_um * 1.0001)
        check(otf_physics_wall_factor(&faxen, OTF_WALL_PARALLEL, s.radius_um, s.position_um.z()));
    return boltzmann_pN_um_per_K * (physics_.temperature_c + 273.15) / (gamma * faxen);
}

void World::add(const WorldSphere& sphere) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (sphere.id < 1 || find(sphere.id) != nullptr)
        throw std::invalid_argument("sphere id " + std::to_string(sphere.id) +
                                    (sphere.id < 1 ? " must be at least 1" : " is taken"));
    if (!(sphere.radius_um > 0) || !(sphere.position_um.z() >= sphere.radius_um) || !sphere.position_um.allFinite())
        throw std::invalid_argument("sphere " + std::to_string(sphere.id) +
                                    " needs a positive radius and a centre at least its radius above the glass");
    spheres_.push_back(sphere);
    diffusion_um2_s_.push_back(diffusion_um2_s(sphere));
}

void World::place(std::int32_t id, const Eigen::Vector3d& position_um) {
    std::lock_guard<std::mutex> lock(mutex_);
    WorldSphere* s = find(id);
    if (s == nullptr) throw std::invalid_argument("the specimen has no sphere " + std::to_string(id));
    if (s->anchor || s->bound_to != 0)
        throw std::invalid_argument("sphere " + std::to_string(id) + " is fixed to the glass or an anchor");
    if (!(position_um.z() >= s->radius_um) || !position_um.allFinite())
        throw std::invalid_argument("sphere " + std::to_string(id) + " needs a centre at least its radius above the glass");
    if (trapped_ == id) trapped_ = 0;
    s->position_um = position_um;
    diffusion_um2_s_[static_cast<std::size_t>(s - spheres_.data())] = diffusion_um2_s(*s);
}

std::int32_t World::trap(const Eigen::Vector3d& stage_um, double capture_um) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (trapped_ != 0) return trapped_;
    const Eigen::Vector3d beam = beam_camera_um_ - stage_um;
    WorldSphere* nearest = nullptr;
    for (WorldSphere& s : spheres_) {
        if (s.anchor || s.bound_to != 0) continue;
        const double d = (s.position_um - beam).head<2>().norm();
        if (d < capture_um && (nearest == nullptr || d < (nearest->position_um - beam).head<2>().norm()))
            nearest = &s;
    }
    if (nearest == nullptr) return 0;
    otf_trap_options o;
    check(otf_trap_options_init(&o, sizeof o));
    o.radius_um = nearest->radius_um;
    o.temperature_c = physics_.temperature_c;
    o.stiffness_x_pN_per_um = physics_.stiffness_pN_per_um.x();
    o.stiffness_y_pN_per_um = physics_.stiffness_pN_per_um.y();
    o.stiffness_z_pN_per_um = physics_.stiffness_pN_per_um.z();
    o.escape_force_pN = physics_.escape_force_pN;
    // The trap's drag and Brownian force use the wall factor where it holds the bead.
    o.height_um = std::max(beam.z(), 1.01 * nearest->radius_um);
    otf_trap* made = nullptr;
    check(otf_trap_new(&made, &o));
    otf_trap_free(trap_);
    trap_ = made;
    const Eigen::Vector3d unit_velocity(1, 1, 1);  // the wall-corrected drag per axis, pN s/um
    check(otf_trap_drag(trap_drag_pN_s_per_um_.data(), 1, trap_, unit_velocity.data(), 1));
    trapped_ = nearest->id;
    offset_um_ = nearest->position_um - beam;
    contact_s_ = 0;
    return trapped_;
}

std::int32_t World::release() {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::int32_t id = trapped_;
    trapped_ = 0;
    if (WorldSphere* s = find(id)) diffusion_um2_s_[static_cast<std::size_t>(s - spheres_.data())] = diffusion_um2_s(*s);
    return id;
}

std::int32_t World::trapped_id() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return trapped_;
}

Eigen::Vector3d World::stage_um() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_stage_um_;
}

WorldSphere World::sphere(std::int32_t id) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const WorldSphere* s = find(id);
    if (s == nullptr) throw std::invalid_argument("the specimen has no sphere " + std::to_string(id));
    return *s;
}

std::vector<WorldSphere> World::spheres() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return spheres_;
}

// The exact Ornstein-Uhlenbeck update of gamma d' = -kappa d + gamma v + sqrt(2 kT gamma) xi
// over dt (Gillespie, Phys. Rev. E 54, 2084 (1996); physics.md section 6): with
// a = dt kappa / gamma,
//   d' = d e^-a + v dt (1 - e^-a)/a + sqrt(kT/kappa (1 - e^-2a)) N(0, 1),
// so a sampled trace has exactly the variance kT/kappa and the corner frequency
// kappa/(2 pi gamma) at any step, where Euler-Maruyama's 0.5 ms step gave 8 % too much
// variance and f_c 7 % high. The Gaussian well is linearised by its secant stiffness
// kappa exp(-s^2/(2 s_max^2)) at the step's start (F = -K d times that profile), exact
// near the centre and an exponential Euler step near escape.
void World::trap_step(const Eigen::Vector3d& stage_velocity_um_s, double dt_s) {
    Eigen::Vector3d force_pN;
    check(otf_trap_restoring_force(force_pN.data(), 1, trap_, offset_um_.data(), 1));
    const Eigen::Vector3d linear_pN = -physics_.stiffness_pN_per_um.cwiseProduct(offset_um_);
    const double s2 = linear_pN.squaredNorm();
    const double profile = s2 > 0 ? force_pN.dot(linear_pN) / s2 : 1.0;
    const double kT_pN_um = boltzmann_pN_um_per_K * (physics_.temperature_c + 273.15);
    for (int i = 0; i < 3; ++i) {
        const double gamma = trap_drag_pN_s_per_um_[i];
        const double a = dt_s * physics_.stiffness_pN_per_um[i] * profile / gamma;
        // (1 - e^-a)/a and (1 - e^-2a)/(2a), finite as a -> 0 (a force-free bead diffuses).
        const double relax = a > 0 ? -std::expm1(-a) / a : 1.0;
        const double spread = a > 0 ? -std::expm1(-2 * a) / (2 * a) : 1.0;
        offset_um_[i] = offset_um_[i] * std::exp(-a) + stage_velocity_um_s[i] * dt_s * relax +
                        std::sqrt(2 * kT_pN_um / gamma * dt_s * spread) * normal_(rng_);
    }
}

void World::diffuse(double dt_s) {
    for (std::size_t i = 0; i < spheres_.size(); ++i) {
        WorldSphere& s = spheres_[i];
        if (s.anchor || s.bound_to != 0 || s.id == trapped_) continue;
        const double step = std::sqrt(2 * diffusion_um2_s_[i] * dt_s);
        s.position_um.x() += step * normal_(rng_);
        s.position_um.y() += step * normal_(rng_);
    }
}

void World::diffuse_free(double dt_s) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (dt_s > 0) diffuse(dt_s);
}

WorldEvent World::step(const Eigen::Vector3d& stage_um, double dt_s) {
    std::lock_guard<std::mutex> lock(mutex_);
    const Eigen::Vector3d stage_velocity =
        has_last_stage_ && dt_s > 0 ? Eigen::Vector3d((stage_um - last_stage_um_) / dt_s) : Eigen::Vector3d::Zero();
    last_stage_um_ = stage_um;
    has_last_stage_ = true;
    if (dt_s > 0) undiffused_s_ += dt_s;
    if (undiffused_s_ >= free_diffusion_step_s) {
        diffuse(undiffused_s_);
        undiffused_s_ = 0;
    }
    WorldSphere* bead = trapped_ != 0 ? find(trapped_) : nullptr;
    if (bead == nullptr || dt_s <= 0) return WorldEvent::none;
    // A late tick is several steps of the trap: the Langevin step must resolve its
    // relaxation time (otforce/trap.h), so no step is longer than 0.5 ms.
    const int substeps = static_cast<int>(std::ceil(dt_s / 0.0005));
    for (int k = 0; k < substeps; ++k) trap_step(stage_velocity, dt_s / substeps);
    const Eigen::Vector3d beam = beam_camera_um_ - stage_um;
    Eigen::Vector3d p = beam + offset_um_;
    p.z() = std::max(p.z(), bead->radius_um);  // the glass is solid
    const WorldSphere* anchor_touched = nullptr;
    for (const WorldSphere& other : spheres_) {
        if (other.id == bead->id) continue;
        const Eigen::Vector3d from = p - other.position_um;
        const double contact = other.radius_um + bead->radius_um;
        if (from.norm() >= contact + link_reach_um || from.norm() == 0) continue;
        if (other.anchor) anchor_touched = &other;
        if (from.norm() < contact) p = other.position_um + from.normalized() * contact;  // solid: pressed, not passed
    }
    offset_um_ = p - beam;
    bead->position_um = p;
    contact_s_ = anchor_touched != nullptr ? contact_s_ + dt_s : 0.0;
    if (contact_s_ >= physics_.bind_contact_s) {
        bead->bound_to = anchor_touched->id;
        trapped_ = 0;
        return WorldEvent::bound;
    }
    std::int32_t escaped = 0;
    check(otf_trap_escaped(&escaped, trap_, offset_um_.data()));
    if (escaped) {
        trapped_ = 0;
        diffusion_um2_s_[static_cast<std::size_t>(bead - spheres_.data())] = diffusion_um2_s(*bead);
        return WorldEvent::escaped;
    }
    return WorldEvent::none;
}

std::vector<otf_sphere> camera_view(const std::vector<WorldSphere>& spheres, const Eigen::Vector3d& stage_um,
                                    double pixel_size_um, const Eigen::Vector2d& origin_px) {
    std::vector<otf_sphere> drawn;
    drawn.reserve(spheres.size());
    for (const WorldSphere& s : spheres) {
        otf_sphere o{};
        o.struct_size = sizeof o;
        const Eigen::Vector3d camera_um = s.position_um + stage_um;
        o.x_px = camera_um.x() / pixel_size_um - origin_px.x();
        o.y_px = camera_um.y() / pixel_size_um - origin_px.y();
        o.radius_px = s.radius_um / pixel_size_um;
        o.kind = s.anchor ? OTF_SPHERE_ANCHOR : OTF_SPHERE_MOBILE;
        drawn.push_back(o);
    }
    return drawn;
}

void World::render(std::vector<std::uint16_t>* frame, int width, int height, double pixel_size_um,
                   const Eigen::Vector3d& stage_um, std::uint64_t frame_seed, const Eigen::Vector2d& origin_px) const {
    const std::vector<otf_sphere> drawn = camera_view(spheres(), stage_um, pixel_size_um, origin_px);
    otf_render_options options;
    check(otf_render_options_init(&options, sizeof options));
    options.seed = frame_seed;
    frame->assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
    check(otf_vision_render(frame->data(), frame->size() * sizeof(std::uint16_t), width, height,
                            static_cast<std::size_t>(width) * sizeof(std::uint16_t), &options, drawn.data(),
                            drawn.size(), sizeof(otf_sphere)));
}

}  // namespace otf::sim
