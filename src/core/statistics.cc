#include "gausshand/core/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gausshand {

double QuantileInPlace(std::vector<double>* values, double q) {
  std::vector<double>& v = *values;
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = (v.size() - 1) * std::clamp(q, 0.0, 1.0);
  const size_t lo = static_cast<size_t>(std::floor(h));
  std::nth_element(v.begin(), v.begin() + lo, v.end());
  const double x_lo = v[lo];
  const double frac = h - lo;
  if (frac == 0.0 || lo + 1 >= v.size()) return x_lo;
  // After nth_element every value past `lo` is >= x_lo: the next order statistic is their minimum.
  const double x_hi = *std::min_element(v.begin() + lo + 1, v.end());
  return x_lo + frac * (x_hi - x_lo);
}

double Quantile(std::vector<double> values, double q) { return QuantileInPlace(&values, q); }

double Median(std::vector<double> values) { return QuantileInPlace(&values, 0.5); }

double WeightedQuantile(std::vector<std::pair<double, double>> value_weight, double q) {
  if (value_weight.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(value_weight.begin(), value_weight.end());
  double total = 0.0;
  for (const auto& [value, weight] : value_weight) total += weight;
  const double target = std::clamp(q, 0.0, 1.0) * total;
  double cumulative = 0.0;
  for (const auto& [value, weight] : value_weight) {
    cumulative += weight;
    if (cumulative >= target) return value;
  }
  return value_weight.back().first;  // rounding: the cumulative sum fell just short of q W
}

}  // namespace gausshand
