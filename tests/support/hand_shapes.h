// Test support: flat synthetic shapes drawn into a depth image in metres (hands, boxes),
// for the hand-finding tests (image/hand_evidence, hands/hand_finder).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "gausshand/image/camera.h"
#include "gausshand/image/image.h"

namespace gausshand {

// Synthetic shapes at a constant depth, drawn in metres on the image plane of `c`.
struct Shapes {
  Camera c;
  DepthImage depth{c.width, c.height, 0.0f};
  // Pixel (x, y) at depth z is the point ((x - cx) z / fx, (y - cy) z / fy) in metres.
  Eigen::Vector2d Metres(int x, int y, double z) const {
    return {(x - c.cx) * z / c.fx, (y - c.cy) * z / c.fy};
  }
  template <class Inside>
  void Draw(double z, Inside inside) {
    for (int y = 0; y < c.height; ++y)
      for (int x = 0; x < c.width; ++x)
        if (inside(Metres(x, y, z))) depth.at(x, y) = static_cast<float>(z);
  }
  std::vector<int> Pixels() const {
    std::vector<int> p;
    for (int i = 0; i < static_cast<int>(depth.data.size()); ++i)
      if (depth.data[i] > 0) p.push_back(i);
    return p;
  }
};

inline double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// An open hand in metres about (0, 0): a palm disc of radius 4 cm, four fingers 1.6 cm wide
// and 8 cm long spread like a fan above it, a thumb to the side, and (optionally) a
// forearm 5.5 cm wide going down.
inline bool OpenHand(const Eigen::Vector2d& p, bool forearm) {
  if (p.norm() < 0.04) return true;
  for (double angle_deg : {-33.0, -11.0, 11.0, 33.0}) {
    const double a = angle_deg * M_PI / 180.0;
    const Eigen::Vector2d dir(std::sin(a), -std::cos(a));  // image up is -y
    if (DistanceToSegment(p, 0.03 * dir, 0.11 * dir) < 0.008) return true;
  }
  const Eigen::Vector2d thumb(std::cos(-0.2), std::sin(-0.2));
  if (DistanceToSegment(p, 0.03 * thumb, 0.095 * thumb) < 0.009) return true;
  return forearm && std::abs(p.x()) < 0.0275 && p.y() > 0.0 && p.y() < 0.3;
}

}  // namespace gausshand
