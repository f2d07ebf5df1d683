#include "gausshand/core/assignment.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>

namespace gausshand {

namespace {

void Search(const std::vector<std::vector<double>>& cost, double gate, size_t r, std::vector<int>* current,
            std::vector<uint8_t>* used, double sum, double* best_sum, std::vector<int>* best) {
  if (sum >= *best_sum) return;
  if (r == cost.size()) {
    *best_sum = sum;
    *best = *current;
    return;
  }
  (*current)[r] = -1;
  Search(cost, gate, r + 1, current, used, sum + gate, best_sum, best);
  for (size_t c = 0; c < cost[r].size(); ++c) {
    if ((*used)[c] || !(cost[r][c] < gate)) continue;
    (*used)[c] = 1;
    (*current)[r] = static_cast<int>(c);
    Search(cost, gate, r + 1, current, used, sum + cost[r][c], best_sum, best);
    (*used)[c] = 0;
  }
  (*current)[r] = -1;
}

}  // namespace

std::vector<int> GatedAssignment(const std::vector<std::vector<double>>& cost, double gate) {
  const size_t rows = cost.size(), cols = rows == 0 ? 0 : cost[0].size();
  std::vector<int> best(rows, -1);
  if (rows == 0 || cols == 0) return best;
  if (rows <= 6 && cols <= 6) {
    std::vector<int> current(rows, -1);
    std::vector<uint8_t> used(cols, 0);
    double best_sum = std::numeric_limits<double>::infinity();
    Search(cost, gate, 0, &current, &used, 0.0, &best_sum, &best);
    return best;
  }
  std::vector<std::pair<double, std::pair<int, int>>> pairs;
  for (size_t r = 0; r < rows; ++r)
    for (size_t c = 0; c < cols; ++c)
      if (cost[r][c] < gate) pairs.push_back({cost[r][c], {static_cast<int>(r), static_cast<int>(c)}});
  std::sort(pairs.begin(), pairs.end());
  std::vector<uint8_t> used(cols, 0);
  for (const auto& p : pairs) {
    const int r = p.second.first, c = p.second.second;
    if (best[r] >= 0 || used[c]) continue;
    best[r] = c;
    used[c] = 1;
  }
  return best;
}

}  // namespace gausshand
