// Order statistics of samples: the one median and quantile of the project, used for
// evaluation figures (median fingertip error), frame-time summaries and robust extents.
//
// Quantile definition (Hyndman and Fan's definition 7, the default of R and NumPy): for n
// sorted values x_0 <= ... <= x_{n-1} and q in [0, 1], with h = (n - 1) q,
//   Q(q) = x_floor(h) + (h - floor(h)) (x_floor(h)+1 - x_floor(h)),
// linear interpolation between the order statistics around h. Q(0) is the minimum, Q(1) the
// maximum and Q(0.5) the median: the middle value for odd n, the mean of the two middle
// values for even n.
#pragma once

#include <utility>
#include <vector>

namespace gausshand {

// Q(q) of `values` as defined above. q is clamped to [0, 1]; NaN for no values. Values
// must not be NaN. O(n): the vector is a copy, partially reordered (std::nth_element).
double Quantile(std::vector<double> values, double q);

// Quantile(values, 0.5).
double Median(std::vector<double> values);

// Quantile(*values, q) without the copy, for callers on a hot path: *values is reordered.
double QuantileInPlace(std::vector<double>* values, double q);

// Weighted quantile of (value, weight) pairs, weights >= 0 with a positive sum W: the
// smallest value v whose cumulative weight (over the values sorted ascending, ties in any
// order) reaches q W, i.e. the lower inverse of the weighted distribution function; no
// interpolation. With equal weights it is the order statistic x_{ceil(q n) - 1} (x_0 for
// q = 0). NaN for no pairs.
double WeightedQuantile(std::vector<std::pair<double, double>> value_weight, double q);

}  // namespace gausshand
