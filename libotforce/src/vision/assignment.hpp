// Optimal one-to-one matching of tracks to detections (the linear assignment problem).
#pragma once

#include <vector>

namespace otf::vision {

// cost[i][j] >= 0 for pairing row i with column j; a pair may instead be left unmatched at
// `unmatched` per side. Returns, for each row, its column or -1. The Hungarian method
// (Kuhn-Munkres with potentials), O(n^3) in rows + columns.
std::vector<int> assign(const std::vector<std::vector<double>>& cost, double unmatched);

}  // namespace otf::vision
