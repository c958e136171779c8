#include "session/scene_sync.hpp"

#include <algorithm>
#include <string>

#include "core/error.hpp"
#include "scene/obstacle.hpp"

namespace otf::session {

namespace {

otf_tracker_options tracker_options(const SyncOptions& o) {
    otf_tracker_options t = vision::Tracker::defaults();
    t.max_missed_frames = o.max_missed_frames;
    t.trap_capture_px = o.trap_capture_um / o.pixel_size_um;
    // On the coverslip anchors stand still and free spheres drift far less than a pixel per
    // frame; the gate matters for the trapped sphere, which must still be matched when it
    // falls behind the beam, so that an escape shows as a track released, at once.
    t.max_step_px = 2 * t.trap_capture_px;
    return t;
}

std::string id_text(std::int32_t id) { return "sphere " + std::to_string(id); }

}  // namespace

SceneSync::SceneSync(std::shared_ptr<Scene> scene, const SyncOptions& options)
    : scene_(std::move(scene)), options_(options), tracker_(tracker_options(options)) {}

std::int32_t SceneSync::role_of(std::int32_t kind) {
    if (kind == OTF_SPHERE_ANCHOR) return OTF_ROLE_ANCHOR;
    if (kind == OTF_SPHERE_MOBILE) return OTF_ROLE_MOBILE;
    return OTF_ROLE_OBSTACLE;
}

KnownSphere* SceneSync::find(std::int32_t id) {
    for (KnownSphere& s : spheres_)
        if (s.id == id) return &s;
    return nullptr;
}

bool SceneSync::inside_view(const KnownSphere& s) const {
    // Whole inside the frame: a sphere cut by the edge may be missed or misplaced.
    const Eigen::Vector2d p = s.position_um.head<2>();
    const Eigen::Vector2d margin = Eigen::Vector2d::Constant(s.radius_um);
    return ((p - view_lo_um_).array() >= margin.array()).all() &&
           ((view_hi_um_ - p).array() >= margin.array()).all();
}

void SceneSync::add(const otf_track& track, const Eigen::Vector3d& position_um, double radius_um,
                    FrameChange* change) {
    KnownSphere s;
    s.id = next_id_++;
    s.role = role_of(track.kind);
    s.position_um = position_um;
    s.radius_um = radius_um;
    s.track_id = track.id;
    s.in_view = s.seen = true;
    s.held = s.role == OTF_ROLE_ANCHOR;  // fixed to the glass (physics.md section 1)
    s.sum_um = position_um;
    s.observations = 1;
    Obstacle o;
    o.id = s.id;
    o.role = static_cast<otf_role>(s.role);
    o.a_um = position_um;
    o.radius_um = radius_um;
    scene_->add(o);
    spheres_.push_back(s);
    change->added.push_back(s.id);
}

void SceneSync::remove(std::size_t index, FrameChange* change) {
    scene_->remove(spheres_[index].id);
    change->lost.push_back(spheres_[index].id);
    spheres_.erase(spheres_.begin() + static_cast<std::ptrdiff_t>(index));
}

FrameChange SceneSync::apply(const std::vector<otf_sphere>& detections, int width, int height,
                             const Eigen::Vector3d& stage_um, const Eigen::Vector3d& beam_camera_um) {
    std::lock_guard<std::mutex> lock(mutex_);
    FrameChange change;
    const double px = options_.pixel_size_um;
    // The coverslip point x appears at x + s in the camera (teleop.h): track where the
    // spheres are, not where the stage has carried their images.
    std::vector<otf_sphere> on_slip = detections;
    for (otf_sphere& d : on_slip) {
        d.x_px -= stage_um.x() / px;
        d.y_px -= stage_um.y() / px;
    }
    const Eigen::Vector3d beam_um = beam_camera_um - stage_um;
    tracker_.update(on_slip, {true, beam_um.x() / px, beam_um.y() / px});
    // vision.h: pixel centres at integers, so the frame spans -0.5 .. width - 0.5 pixels.
    view_lo_um_ = Eigen::Vector2d(-0.5 * px, -0.5 * px) - stage_um.head<2>();
    view_hi_um_ = Eigen::Vector2d((width - 0.5) * px, (height - 0.5) * px) - stage_um.head<2>();

    const std::vector<otf_track>& tracks = tracker_.tracks();
    auto track_of = [&](std::int32_t id) -> const otf_track* {
        const auto it = std::lower_bound(tracks.begin(), tracks.end(), id,
                                         [](const otf_track& t, std::int32_t v) { return t.id < v; });
        return it != tracks.end() && it->id == id ? &*it : nullptr;
    };
    auto position_of = [&](const otf_track& t, double radius_um) {
        // The camera sees x and y; a free sphere rests near the glass, an anchor on it.
        return Eigen::Vector3d(t.x_px * px, t.y_px * px, radius_um);
    };

    // The spheres the session knows: follow their tracks, or apply the policy once a track
    // has ended.
    std::vector<char> linked(tracks.size(), 0);
    for (std::size_t i = spheres_.size(); i-- > 0;) {
        KnownSphere& s = spheres_[i];
        const otf_track* t = s.track_id != 0 ? track_of(s.track_id) : nullptr;
        if (s.track_id != 0 && t == nullptr) s.track_id = 0;  // the tracker gave it up
        if (t != nullptr) linked[static_cast<std::size_t>(t - tracks.data())] = 1;
        s.seen = t != nullptr && t->detection >= 0;
        if (s.seen && s.role != OTF_ROLE_TRAPPED) {
            // The beam holds the trapped sphere; the glass holds an anchor, which the mean
            // of its sightings places better than any one of them.
            s.radius_um = t->radius_px * px;
            const Eigen::Vector3d p = position_of(*t, s.radius_um);
            if (s.role == OTF_ROLE_ANCHOR) {
                s.sum_um += p;
                s.observations += 1;
                s.position_um = s.sum_um / s.observations;
            } else {
                s.position_um = p;
            }
            scene_->move(s.id, s.position_um);
        }
        s.in_view = inside_view(s);
        if (t != nullptr) continue;
        // Unlinked: it left the view (kept where it was last seen, for when it comes
        // back), or it vanished inside the view (gone from the scene), unless held.
        s.unseen_in_view = s.in_view ? s.unseen_in_view + 1 : 0;
        if (!s.held && s.unseen_in_view > options_.max_missed_frames) remove(i, &change);
    }

    // Tracks without a sphere: once confirmed, a sphere back in view gets its id again;
    // anything else is new.
    for (std::size_t k = 0; k < tracks.size(); ++k) {
        const otf_track& t = tracks[k];
        if (linked[k] || t.detection < 0 || t.frames_seen < options_.confirm_frames) continue;
        const double radius_um = t.radius_px * px;
        const Eigen::Vector3d p = position_of(t, radius_um);
        KnownSphere* back = nullptr;
        double best = options_.reacquire_um;
        for (KnownSphere& s : spheres_) {
            if (s.track_id != 0 || s.role == OTF_ROLE_TRAPPED) continue;
            const double d = (s.position_um - p).head<2>().norm();
            if (d <= best) best = d, back = &s;
        }
        if (back != nullptr) {
            back->track_id = t.id;
            back->seen = back->in_view = true;
            back->unseen_in_view = 0;
            continue;
        }
        add(t, p, radius_um, &change);
    }

    // The escape test (session.h): the trapped sphere's track must stay held at the beam.
    if (task_trapped_ != 0 && !escaped_) {
        const KnownSphere* s = find(task_trapped_);
        const otf_track* t = s != nullptr && s->track_id != 0 ? track_of(s->track_id) : nullptr;
        if (t == nullptr || !t->trapped || t->frames_missed >= options_.escape_missed_frames) {
            escaped_ = change.escaped = true;
            change.trapped_id = task_trapped_;
        }
    }
    scene_->commit();
    return change;
}

std::int32_t SceneSync::trapped_sphere(std::int32_t wanted) const {
    std::int32_t held = 0;
    for (const KnownSphere& s : spheres_) {
        if (s.track_id == 0) continue;
        for (const otf_track& t : tracker_.tracks())
            if (t.id == s.track_id && t.trapped) held = s.id;
    }
    if (held == 0)
        throw Error(OTF_E_INVALID_ARG, "no sphere is held at the beam: trap one and wait for "
                                       "the camera to see it there");
    if (wanted != 0 && wanted != held)
        throw Error(OTF_E_INVALID_ARG, id_text(wanted) + " is not the sphere the beam holds (" +
                                           id_text(held) + " is)");
    return held;
}

std::int32_t SceneSync::set_binding(std::int32_t trapped_id, std::int32_t anchor_id,
                                    std::vector<double> angles_deg, std::size_t site) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (task_trapped_ != 0) throw Error(OTF_E_INVALID_ARG, "the session already has a task");
    if (angles_deg.empty()) throw Error(OTF_E_INVALID_ARG, "a binding task needs at least one angle");
    const std::int32_t trapped = trapped_sphere(trapped_id);
    KnownSphere* anchor = find(anchor_id);
    if (anchor == nullptr) throw Error(OTF_E_INVALID_ARG, "the session knows no " + id_text(anchor_id));
    if (anchor->role != OTF_ROLE_ANCHOR)
        throw Error(OTF_E_INVALID_ARG, id_text(anchor_id) + " is not an anchor sphere");
    if (site >= angles_deg.size())
        throw Error(OTF_E_INVALID_ARG, "site " + std::to_string(site) + " does not exist; the pattern has " +
                                           std::to_string(angles_deg.size()));
    for (double a : angles_deg) require_finite("angles_deg", a);
    scene_->set_trapped(trapped);
    scene_->set_pattern(anchor_id, std::move(angles_deg));  // refuses a sphere not an anchor
    scene_->select_site(site);
    scene_->commit();
    KnownSphere* s = find(trapped);
    s->role = OTF_ROLE_TRAPPED;
    s->held = true;
    anchor->held = true;
    task_trapped_ = trapped;
    return trapped;
}

std::int32_t SceneSync::set_goal(std::int32_t trapped_id, const Eigen::Vector3d& goal_um) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (task_trapped_ != 0) throw Error(OTF_E_INVALID_ARG, "the session already has a task");
    const std::int32_t trapped = trapped_sphere(trapped_id);
    scene_->set_trapped(trapped);
    scene_->set_goal(goal_um);
    scene_->commit();
    KnownSphere* s = find(trapped);
    s->role = OTF_ROLE_TRAPPED;
    s->held = true;
    task_trapped_ = trapped;
    return trapped;
}

std::vector<KnownSphere> SceneSync::spheres() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return spheres_;
}

std::size_t SceneSync::count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return spheres_.size();
}

}  // namespace otf::session
