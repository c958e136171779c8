#include "scene/grid.hpp"

#include <algorithm>
#include <cmath>

namespace otf {

namespace {
// Half the xy diagonal of an object's bounds: how far its core reaches from its centre.
double half_extent_xy(const Obstacle& o) {
    Eigen::Vector3d lo, hi;
    o.core_bounds(&lo, &hi);
    return 0.5 * (hi - lo).head<2>().norm();
}
}  // namespace

int Grid::first_cell(double lo, double origin, int n) const {
    const double c = std::floor((lo - origin) / cell_um_);
    if (!(c < n)) return n;  // beyond the grid, or NaN
    return c < 0 ? 0 : static_cast<int>(c);
}

int Grid::last_cell(double hi, double origin, int n) const {
    const double c = std::floor((hi - origin) / cell_um_);
    if (!(c >= 0)) return -1;  // before the grid, or NaN
    return c > n - 1 ? n - 1 : static_cast<int>(c);
}

void Grid::build(const std::vector<Obstacle>& objects, double cell_um) {
    cell_start_.clear();
    items_.clear();
    large_.clear();
    max_extent_um_ = 0;
    cell_um_ = cell_um;
    std::vector<std::uint32_t> small;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(HUGE_VAL), hi = -lo;
    for (std::uint32_t i = 0; i < objects.size(); ++i) {
        const double extent = half_extent_xy(objects[i]);
        if (extent > cell_um) {
            large_.push_back(i);
            continue;
        }
        small.push_back(i);
        max_extent_um_ = std::max(max_extent_um_, extent);
        const Eigen::Vector2d c = objects[i].centre_um().head<2>();
        lo = lo.cwiseMin(c);
        hi = hi.cwiseMax(c);
    }
    if (small.empty()) return;
    // Keep the cell count within a few times the object count, whatever the spread.
    const double cells_max = 4.0 * static_cast<double>(small.size()) + 16.0;
    const Eigen::Vector2d span = hi - lo;
    while ((std::floor(span.x() / cell_um_) + 1) * (std::floor(span.y() / cell_um_) + 1) > cells_max)
        cell_um_ *= 2;
    origin_x_ = lo.x();
    origin_y_ = lo.y();
    nx_ = static_cast<int>(std::floor(span.x() / cell_um_)) + 1;
    ny_ = static_cast<int>(std::floor(span.y() / cell_um_)) + 1;
    const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
    std::vector<std::uint32_t> cell_of_item(small.size());
    cell_start_.assign(cells + 1, 0);
    for (std::size_t k = 0; k < small.size(); ++k) {
        const Eigen::Vector2d c = objects[small[k]].centre_um().head<2>();
        const auto ix = std::min<std::size_t>(nx_ - 1, static_cast<std::size_t>((c.x() - origin_x_) / cell_um_));
        const auto iy = std::min<std::size_t>(ny_ - 1, static_cast<std::size_t>((c.y() - origin_y_) / cell_um_));
        cell_of_item[k] = static_cast<std::uint32_t>(iy * nx_ + ix);
        ++cell_start_[cell_of_item[k] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
    items_.resize(small.size());
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t k = 0; k < small.size(); ++k) items_[fill[cell_of_item[k]]++] = small[k];
}

}  // namespace otf
