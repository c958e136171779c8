#include "vision/track.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>

#include "core/error.hpp"
#include "vision/assignment.hpp"
#include "vision/union_find.hpp"

namespace otf::vision {

otf_tracker_options Tracker::defaults() {
    otf_tracker_options o{};
    o.struct_size = sizeof o;
    o.max_missed_frames = 5;
    // A stage at its 42 um/s limit (physics.md section 4) moves 210 px/s: 6 px per frame at 35 fps.
    o.max_step_px = 6.0;
    o.trap_capture_px = 3.0;
    return o;
}

const std::array<FieldSpan, 4>& Tracker::fields() {
    static const std::array<FieldSpan, 4> table = {
        OTF_FIELD(otf_tracker_options, struct_size),
        OTF_FIELD(otf_tracker_options, max_missed_frames),
        OTF_FIELD(otf_tracker_options, max_step_px),
        OTF_FIELD(otf_tracker_options, trap_capture_px),
    };
    return table;
}

const std::array<FieldSpan, 13>& Tracker::track_fields() {
    static const std::array<FieldSpan, 13> table = {
        OTF_FIELD(otf_track, struct_size),     OTF_FIELD(otf_track, id),
        OTF_FIELD(otf_track, kind),            OTF_FIELD(otf_track, trapped),
        OTF_FIELD(otf_track, frames_seen),     OTF_FIELD(otf_track, frames_missed),
        OTF_FIELD(otf_track, detection),       OTF_FIELD(otf_track, reserved0),
        OTF_FIELD(otf_track, x_px),            OTF_FIELD(otf_track, y_px),
        OTF_FIELD(otf_track, radius_px),       OTF_FIELD(otf_track, vx_px_per_frame),
        OTF_FIELD(otf_track, vy_px_per_frame),
    };
    return table;
}

Tracker::Tracker(const otf_tracker_options& o) : options_(o) {
    if (o.max_missed_frames < 0 || o.max_missed_frames > 10000)
        throw Error(OTF_E_DOMAIN, "max_missed_frames is " + std::to_string(o.max_missed_frames) +
                                      "; it must be 0 to 10000");
    require_positive("max_step_px", o.max_step_px);
    require_positive("trap_capture_px", o.trap_capture_px);
}

int32_t Tracker::trapped_id() const {
    for (const otf_track& t : tracks_)
        if (t.trapped) return t.id;
    return 0;
}

namespace {


double distance(double x0, double y0, double x1, double y1) {
    return std::hypot(x1 - x0, y1 - y0);
}

}  // namespace

std::size_t Tracker::update(const std::vector<otf_sphere>& detections, const Beam& beam) {
    for (std::size_t i = 0; i < detections.size(); ++i) {
        const otf_sphere& d = detections[i];
        const std::string at = " (detection " + std::to_string(i) + ")";
        require_finite(("x_px" + at).c_str(), d.x_px);
        require_finite(("y_px" + at).c_str(), d.y_px);
        require_non_negative(("radius_px" + at).c_str(), d.radius_px);
        if (d.kind < OTF_SPHERE_UNKNOWN || d.kind > OTF_SPHERE_MOBILE)
            throw Error(OTF_E_INVALID_ARG, "kind" + at + " is " + std::to_string(d.kind) +
                                               "; it must be an otf_sphere_kind");
    }
    if (beam.on) {
        require_finite("beam_x_px", beam.x_px);
        require_finite("beam_y_px", beam.y_px);
    }

    // Predictions: the trapped sphere is where the beam is; the rest move on as they moved.
    const int nt = static_cast<int>(tracks_.size()), nd = static_cast<int>(detections.size());
    std::vector<double> px(nt), py(nt);
    for (int i = 0; i < nt; ++i) {
        const otf_track& t = tracks_[i];
        const bool held = t.trapped && beam.on;
        px[i] = held ? beam.x_px : t.x_px + t.vx_px_per_frame;
        py[i] = held ? beam.y_px : t.y_px + t.vy_px_per_frame;
    }

    // Gated pairs, and the independent clusters they form: each cluster is one small
    // assignment problem, so a crowded frame costs no more than its clusters.
    const double gate = options_.max_step_px;
    std::vector<int> parent(static_cast<std::size_t>(nt + nd));
    std::iota(parent.begin(), parent.end(), 0);
    // The detections by cells of the gate's size: a track's candidates are in its own cell
    // and the 8 around it, so gating is O(tracks + detections), not their product (600
    // spheres a frame took 360 000 distances).
    auto cell_of = [gate](double v) { return static_cast<long long>(std::floor(std::clamp(v / gate, -1e15, 1e15))); };
    std::unordered_map<long long, std::vector<int>> cells;
    auto key = [](long long cx, long long cy) { return cx * 2000003LL + cy; };
    for (int j = 0; j < nd; ++j) cells[key(cell_of(detections[j].x_px), cell_of(detections[j].y_px))].push_back(j);
    for (int i = 0; i < nt; ++i) {
        const long long cx = cell_of(px[i]), cy = cell_of(py[i]);
        for (long long y = cy - 1; y <= cy + 1; ++y)
            for (long long x = cx - 1; x <= cx + 1; ++x) {
                const auto it = cells.find(key(x, y));
                if (it == cells.end()) continue;
                for (int j : it->second)
                    if (distance(px[i], py[i], detections[j].x_px, detections[j].y_px) <= gate)
                        parent[find_root(parent, i)] = find_root(parent, nt + j);
            }
    }
    std::vector<int> match(static_cast<std::size_t>(nt), -1);
    std::vector<char> claimed(static_cast<std::size_t>(nd), 0);
    std::vector<std::vector<int>> cluster_rows(nt + nd), cluster_cols(nt + nd);
    for (int i = 0; i < nt; ++i) cluster_rows[find_root(parent, i)].push_back(i);
    for (int j = 0; j < nd; ++j) cluster_cols[find_root(parent, nt + j)].push_back(j);
    for (int c = 0; c < nt + nd; ++c) {
        const std::vector<int>& rows = cluster_rows[c];
        const std::vector<int>& cols = cluster_cols[c];
        if (rows.empty() || cols.empty()) continue;
        std::vector<std::vector<double>> cost(rows.size(), std::vector<double>(cols.size()));
        for (std::size_t a = 0; a < rows.size(); ++a)
            for (std::size_t b = 0; b < cols.size(); ++b) {
                const double d = distance(px[rows[a]], py[rows[a]], detections[cols[b]].x_px,
                                          detections[cols[b]].y_px);
                cost[a][b] = d <= gate ? d * d : std::numeric_limits<double>::infinity();
            }
        const std::vector<int> chosen = assign(cost, gate * gate);
        for (std::size_t a = 0; a < rows.size(); ++a)
            if (chosen[a] >= 0) {
                match[rows[a]] = cols[chosen[a]];
                claimed[cols[chosen[a]]] = 1;
            }
    }

    std::vector<otf_track> next;
    std::vector<std::array<int, 3>> votes;
    for (int i = 0; i < nt; ++i) {
        otf_track t = tracks_[i];
        if (match[i] >= 0) {
            const otf_sphere& d = detections[match[i]];
            // Velocity: a running mean of the steps (half weight on the newest).
            t.vx_px_per_frame = 0.5 * t.vx_px_per_frame + 0.5 * (d.x_px - t.x_px);
            t.vy_px_per_frame = 0.5 * t.vy_px_per_frame + 0.5 * (d.y_px - t.y_px);
            t.x_px = d.x_px;
            t.y_px = d.y_px;
            t.radius_px = d.radius_px;
            t.frames_seen += 1;
            t.frames_missed = 0;
            t.detection = match[i];
            kind_votes_[i][d.kind] += 1;
        } else {
            t.x_px = px[i];
            t.y_px = py[i];
            t.frames_missed += 1;
            t.detection = -1;
            if (t.frames_missed > options_.max_missed_frames) continue;
        }
        next.push_back(t);
        votes.push_back(kind_votes_[i]);
    }
    for (int j = 0; j < nd; ++j) {
        if (claimed[j]) continue;
        const otf_sphere& d = detections[j];
        otf_track t{};
        t.struct_size = sizeof t;
        t.id = next_id_++;
        t.frames_seen = 1;
        t.detection = j;
        t.x_px = d.x_px;
        t.y_px = d.y_px;
        t.radius_px = d.radius_px;
        next.push_back(t);
        std::array<int, 3> v{0, 0, 0};
        v[d.kind] = 1;
        votes.push_back(v);
    }

    // The trapped sphere: the one the beam holds, kept while it stays within capture; when
    // none is held, the track nearest the beam within capture is caught.
    int trapped = -1;
    double best = options_.trap_capture_px;
    for (std::size_t i = 0; i < next.size(); ++i) {
        otf_track& t = next[i];
        const bool was = t.trapped != 0;
        t.trapped = 0;
        if (!beam.on) continue;
        const double d = distance(t.x_px, t.y_px, beam.x_px, beam.y_px);
        if (was && d <= options_.trap_capture_px) {
            trapped = static_cast<int>(i);
            best = -1.0;  // a held sphere keeps the trap
        } else if (d <= best) {
            trapped = static_cast<int>(i);
            best = d;
        }
    }
    if (trapped >= 0) {
        next[trapped].trapped = 1;
        next[trapped].vx_px_per_frame = 0.0;  // it moves with the beam, not with the stage
        next[trapped].vy_px_per_frame = 0.0;
    }

    for (std::size_t i = 0; i < next.size(); ++i) {
        const std::array<int, 3>& v = votes[i];
        // The kind seen most often; unknown loses ties to a real kind.
        int kind = OTF_SPHERE_UNKNOWN;
        if (v[OTF_SPHERE_ANCHOR] > 0 || v[OTF_SPHERE_MOBILE] > 0)
            kind = v[OTF_SPHERE_ANCHOR] >= v[OTF_SPHERE_MOBILE] ? OTF_SPHERE_ANCHOR
                                                                : OTF_SPHERE_MOBILE;
        next[i].kind = kind;
    }
    // Old tracks keep their order and new ones have larger ids: the list stays sorted by id.
    tracks_ = std::move(next);
    kind_votes_ = std::move(votes);
    return tracks_.size();
}

}  // namespace otf::vision
