// The root of i in a union-find forest (with path halving), for grouping detections.
#pragma once

#include <vector>

namespace otf::vision {

inline int find_root(std::vector<int>& parent, int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
}

}  // namespace otf::vision
