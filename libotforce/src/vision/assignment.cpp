#include "vision/assignment.hpp"

#include <algorithm>
#include <limits>

namespace otf::vision {

std::vector<int> assign(const std::vector<std::vector<double>>& cost, double unmatched) {
    const int rows = static_cast<int>(cost.size());
    const int cols = rows == 0 ? 0 : static_cast<int>(cost[0].size());
    // Square problem of size rows + cols: row i may take column j, or its own dummy column
    // cols + i at `unmatched`; a column's dummy row takes it at `unmatched`; dummies pair
    // with dummies at no cost.
    const int n = rows + cols;
    // Forbidden pairs (an infinite or huge cost) cost `big`, more than leaving every row
    // and column unmatched, so they are never chosen and the arithmetic stays finite.
    const double big = 4.0 * (n + 1) * (unmatched + 1.0);
    auto at = [&](int i, int j) {
        if (i < rows && j < cols) return std::min(cost[i][j], big);
        if (i < rows) return j - cols == i ? unmatched : big;
        if (j < cols) return i - rows == j ? unmatched : big;
        return 0.0;
    };
    const double inf = std::numeric_limits<double>::max();
    // 1-based potentials u (rows), v (columns); match[j] is the row of column j.
    std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
    std::vector<int> match(n + 1, 0), way(n + 1, 0);
    std::vector<double> minv(n + 1);
    std::vector<char> used(n + 1);
    for (int i = 1; i <= n; ++i) {
        match[0] = i;
        int j0 = 0;
        std::fill(minv.begin(), minv.end(), inf);
        std::fill(used.begin(), used.end(), 0);
        do {
            used[j0] = 1;
            const int i0 = match[j0];
            double delta = inf;
            int j1 = 0;
            for (int j = 1; j <= n; ++j) {
                if (used[j]) continue;
                const double c = at(i0 - 1, j - 1) - u[i0] - v[j];
                if (c < minv[j]) {
                    minv[j] = c;
                    way[j] = j0;
                }
                if (minv[j] < delta) {
                    delta = minv[j];
                    j1 = j;
                }
            }
            for (int j = 0; j <= n; ++j) {
                if (used[j]) {
                    u[match[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
        } while (match[j0] != 0);
        do {
            const int j1 = way[j0];
            match[j0] = match[j1];
            j0 = j1;
        } while (j0 != 0);
    }
    std::vector<int> result(static_cast<std::size_t>(rows), -1);
    for (int j = 1; j <= cols; ++j)
        if (match[j] >= 1 && match[j] <= rows && cost[match[j] - 1][j - 1] < big)
            result[match[j] - 1] = j - 1;
    return result;
}

}  // namespace otf::vision
