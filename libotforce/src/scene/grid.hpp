// A uniform grid over the coverslip plane, so that a haptic tick visits only the objects
// near the trapped sphere: the cost per tick stays almost flat as the scene grows.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "scene/obstacle.hpp"

namespace otf {

class Grid {
public:
    // Bins every object whose extent fits in one cell by its centre; larger objects (walls,
    // long rods) go on a short list that every query visits. `cell_um` is a lower bound:
    // the grid grows its cells to keep its memory proportional to the object count.
    void build(const std::vector<Obstacle>& objects, double cell_um);

    // Calls visit(index) once for every object whose core may lie within reach_um of p
    // (reach_um excludes the object's own extent, which the grid adds).
    template <class Visit>
    void visit(const Eigen::Vector3d& p, double reach_um, Visit&& visit) const {
        for (std::uint32_t i : large_) visit(i);
        if (cell_start_.empty()) return;
        const double q = reach_um + max_extent_um_;
        const int ix0 = first_cell(p.x() - q, origin_x_, nx_);
        const int ix1 = last_cell(p.x() + q, origin_x_, nx_);
        const int iy0 = first_cell(p.y() - q, origin_y_, ny_);
        const int iy1 = last_cell(p.y() + q, origin_y_, ny_);
        if (ix0 > ix1 || iy0 > iy1) return;
        for (int iy = iy0; iy <= iy1; ++iy) {
            const std::size_t row = static_cast<std::size_t>(iy) * nx_;
            for (std::uint32_t k = cell_start_[row + ix0]; k < cell_start_[row + ix1 + 1]; ++k)
                visit(items_[k]);
        }
    }

private:
    // The cells a query range [lo, hi] covers along one axis, clamped to the grid. A range
    // wholly outside gives first > last, and so does NaN.
    int first_cell(double lo, double origin, int n) const;
    int last_cell(double hi, double origin, int n) const;

    double origin_x_ = 0, origin_y_ = 0, cell_um_ = 1, max_extent_um_ = 0;
    int nx_ = 0, ny_ = 0;
    std::vector<std::uint32_t> cell_start_;  // CSR: objects of cell c are items_[start[c]..start[c+1])
    std::vector<std::uint32_t> items_;
    std::vector<std::uint32_t> large_;
};

}  // namespace otf
