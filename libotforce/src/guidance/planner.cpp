#include "guidance/planner.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <string>

#include "core/error.hpp"

namespace otf {

otf_plan_options plan_defaults() {
    otf_plan_options o{};
    o.struct_size = sizeof o;
    o.fallback = OTF_PLAN_FALLBACK_ASTAR;
    o.max_step_um = 0.5;
    o.min_step_um = 1e-4;
    o.goal_tolerance_um = 1.0;
    o.vertex_spacing_um = 0.25;
    o.max_iterations = 200000;
    o.astar_cell_um = 0.0;
    return o;
}

const std::array<FieldSpan, 8>& plan_option_fields() {
    static const std::array<FieldSpan, 8> table = {
        OTF_FIELD(otf_plan_options, struct_size),     OTF_FIELD(otf_plan_options, fallback),
        OTF_FIELD(otf_plan_options, max_step_um),     OTF_FIELD(otf_plan_options, min_step_um),
        OTF_FIELD(otf_plan_options, goal_tolerance_um), OTF_FIELD(otf_plan_options, vertex_spacing_um),
        OTF_FIELD(otf_plan_options, max_iterations),  OTF_FIELD(otf_plan_options, astar_cell_um),
    };
    return table;
}

const std::array<FieldSpan, 6>& plan_result_fields() {
    static const std::array<FieldSpan, 6> table = {
        OTF_FIELD(otf_plan_result, struct_size),  OTF_FIELD(otf_plan_result, outcome),
        OTF_FIELD(otf_plan_result, vertex_count), OTF_FIELD(otf_plan_result, iterations),
        OTF_FIELD(otf_plan_result, length_um),    OTF_FIELD(otf_plan_result, end_um),
    };
    return table;
}

namespace {

// Contact is a hard constraint of the plan, whatever the gains: far from the goal the
// parabolic pull exceeds the bounded repulsion of the cubic kernel, so a pure descent could
// cross an obstacle. A step that would touch an object loses its component into it and
// slides along the surface instead.
class Planner {
public:
    Planner(Guidance& guidance, const otf_plan_options& options)
        : guidance_(guidance), scene_(guidance.snapshot()), options_(options) {
        if (!scene_.has_trapped) throw Error(OTF_E_INVALID_ARG, "the committed scene has no trapped sphere");
        if (!scene_.has_goal) throw Error(OTF_E_INVALID_ARG, "the committed scene has no goal");
        r_t_ = scene_.trapped_radius_um;
        clearance_um_ = 0.02 * r_t_;
    }

    Plan run(const Eigen::Vector3d& start_um) {
        Plan plan;
        Eigen::Vector3d p = start_um;
        plan.vertices_um.push_back(p);
        // The field at p, kept across passes: a refused step only shortens the next try.
        FieldSample here = guidance_.field_of(scene_, p);
        double step = options_.max_step_um;
        bool stalled = false;
        plan.outcome = OTF_PLAN_STEP_LIMIT;
        for (; plan.iterations < options_.max_iterations; ++plan.iterations) {
            if ((p - scene_.goal_um).norm() <= options_.goal_tolerance_um) {
                plan.outcome = OTF_PLAN_REACHED;
                break;
            }
            const Eigen::Vector3d force = here.force_N;
            const double f = force.norm();
            Eigen::Vector3d q;
            FieldSample next;
            if (f > 0 && slide(p, step * force / f, &q) &&
                (next = guidance_.field_of(scene_, q)).potential_N_mm < here.potential_N_mm) {
                p = q;
                here = next;
                step = std::min(1.5 * step, options_.max_step_um);
                if ((p - plan.vertices_um.back()).norm() >= options_.vertex_spacing_um)
                    plan.vertices_um.push_back(p);
                continue;
            }
            step *= 0.5;
            if (f == 0 || step < options_.min_step_um) {
                stalled = true;
                break;
            }
        }
        if (plan.vertices_um.back() != p) plan.vertices_um.push_back(p);
        if (stalled) {
            plan.outcome = OTF_PLAN_STALLED;
            if (options_.fallback == OTF_PLAN_FALLBACK_ASTAR && detour(p, &plan.vertices_um))
                plan.outcome = OTF_PLAN_DETOURED;
        }
        return plan;
    }

private:
    // Whether a sphere of the trapped radius at p keeps clearance_um from everything. If
    // not, *normal and *depth describe one object it comes too near. The clearance covers
    // the chords the polyline cuts across curved surfaces between vertices.
    bool free_at(const Eigen::Vector3d& p, Eigen::Vector3d* normal = nullptr,
                 double* depth = nullptr) const {
        bool free = true;
        scene_.grid.visit(p, r_t_ + scene_.max_obstacle_radius_um, [&](std::uint32_t i) {
            const Obstacle& o = scene_.obstacles[i];
            Proximity near;
            const double keep_um = r_t_ + o.radius_um + clearance_um_;
            if (free && proximity(o, p, keep_um, &near)) {
                free = false;
                if (normal) *normal = near.away;
                if (depth) *depth = keep_um - near.core_distance_um;
            }
        });
        return free;
    }

    // The step from p, its end lifted out onto the surface of whatever it would penetrate:
    // the sphere slides along obstacles instead of entering them. False if nothing of the
    // step is left, or it is wedged between objects.
    bool slide(const Eigen::Vector3d& p, const Eigen::Vector3d& move, Eigen::Vector3d* q) const {
        *q = p + move;
        for (int attempt = 0; attempt < 4; ++attempt) {
            Eigen::Vector3d normal;
            double depth = 0;
            if (free_at(*q, &normal, &depth)) return (*q - p).norm() >= options_.min_step_um;
            *q += (depth + 1e-9 * r_t_) * normal;
        }
        return false;
    }

    // A* over a grid in the plane of `from`, 8-connected, through cells where the trapped
    // sphere touches nothing; appends the path (shortened by line of sight) to `path`.
    bool detour(const Eigen::Vector3d& from, std::vector<Eigen::Vector3d>* path) const {
        double cell = options_.astar_cell_um > 0 ? options_.astar_cell_um : 0.25 * r_t_;
        const Eigen::Vector3d goal(scene_.goal_um.x(), scene_.goal_um.y(), from.z());
        const double margin = 4.0 * (r_t_ + scene_.max_obstacle_radius_um) + options_.goal_tolerance_um;
        const Eigen::Vector2d lo = from.head<2>().cwiseMin(goal.head<2>()).array() - margin;
        const Eigen::Vector2d hi = from.head<2>().cwiseMax(goal.head<2>()).array() + margin;
        constexpr double max_cells = 1e6;  // bounds the detour's time and memory
        while (std::ceil((hi.x() - lo.x()) / cell) * std::ceil((hi.y() - lo.y()) / cell) > max_cells)
            cell *= 2;
        const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell));
        const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell));
        auto centre = [&](int ix, int iy) {
            return Eigen::Vector3d(lo.x() + (ix + 0.5) * cell, lo.y() + (iy + 0.5) * cell, from.z());
        };
        auto index_of = [&](const Eigen::Vector3d& p) {
            const int ix = std::clamp(static_cast<int>((p.x() - lo.x()) / cell), 0, nx - 1);
            const int iy = std::clamp(static_cast<int>((p.y() - lo.y()) / cell), 0, ny - 1);
            return iy * nx + ix;
        };
        const int start = index_of(from), target = index_of(goal);
        const std::size_t n = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
        std::vector<signed char> blocked(n, -1);  // -1 unknown, 0 free, 1 blocked
        auto is_free = [&](int c) {
            if (c == target || c == start) return true;
            if (blocked[c] < 0) blocked[c] = free_at(centre(c % nx, c / nx)) ? 0 : 1;
            return blocked[c] == 0;
        };
        std::vector<double> cost(n, HUGE_VAL);
        std::vector<int> parent(n, -1);
        using Entry = std::pair<double, int>;
        std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
        auto heuristic = [&](int c) { return (centre(c % nx, c / nx) - centre(target % nx, target / nx)).norm(); };
        cost[start] = 0;
        open.push({heuristic(start), start});
        while (!open.empty()) {
            const auto [estimate, c] = open.top();
            open.pop();
            if (c == target) break;
            if (estimate - heuristic(c) > cost[c] + 1e-12) continue;  // stale entry
            const int cx = c % nx, cy = c / nx;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int x = cx + dx, y = cy + dy;
                    if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= nx || y >= ny) continue;
                    const int next = y * nx + x;
                    if (!is_free(next)) continue;
                    const double c2 = cost[c] + cell * std::sqrt(double(dx * dx + dy * dy));
                    if (c2 < cost[next]) {
                        cost[next] = c2;
                        parent[next] = c;
                        open.push({c2 + heuristic(next), next});
                    }
                }
        }
        if (parent[target] < 0 && target != start) return false;
        std::vector<Eigen::Vector3d> cells;
        for (int c = target; c != start; c = parent[c]) cells.push_back(centre(c % nx, c / nx));
        std::reverse(cells.begin(), cells.end());
        cells.push_back(scene_.goal_um);
        // Line-of-sight shortcuts: keep a vertex only where the straight way is blocked.
        Eigen::Vector3d anchor = from;
        for (std::size_t k = 0; k + 1 < cells.size(); ++k)
            if (!visible(anchor, cells[k + 1], 0.5 * cell)) {
                path->push_back(cells[k]);
                anchor = cells[k];
            }
        path->push_back(scene_.goal_um);
        return true;
    }

    bool visible(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double spacing) const {
        const int samples = static_cast<int>(std::ceil((b - a).norm() / spacing));
        // The last sample is the goal, which touches its anchor by design.
        for (int k = 1; k < samples; ++k)
            if (!free_at(a + (b - a) * (double(k) / samples))) return false;
        return true;
    }

    Guidance& guidance_;
    const SceneSnapshot& scene_;
    const otf_plan_options& options_;
    double r_t_ = 0;
    double clearance_um_ = 0;
};

void validate(const otf_plan_options& o) {
    if (o.fallback != OTF_PLAN_FALLBACK_NONE && o.fallback != OTF_PLAN_FALLBACK_ASTAR)
        throw Error(OTF_E_INVALID_ARG, "fallback is " + std::to_string(o.fallback) + "; it must be an otf_plan_fallback");
    require_positive("max_step_um", o.max_step_um);
    require_positive("min_step_um", o.min_step_um);
    if (o.min_step_um > o.max_step_um) throw Error(OTF_E_DOMAIN, "min_step_um exceeds max_step_um");
    require_positive("goal_tolerance_um", o.goal_tolerance_um);
    require_non_negative("vertex_spacing_um", o.vertex_spacing_um);
    require_non_negative("astar_cell_um", o.astar_cell_um);
}

}  // namespace

Plan plan_path(Guidance& guidance, const Eigen::Vector3d& start_um, const otf_plan_options& options) {
    validate(options);
    return Planner(guidance, options).run(start_um);
}

}  // namespace otf
