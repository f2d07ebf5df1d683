#include "gausshand/gestures/dollar.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "gausshand/core/file_util.h"
#include "gesture_file.h"

namespace gausshand {
namespace {

using nlohmann::json;
constexpr double kPi = 3.14159265358979323846;
constexpr const char* kFormat = "gausshand.dollar_templates";

Eigen::Vector2d Centroid(const Stroke& points) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& p : points) c += p;
  return points.empty() ? c : Eigen::Vector2d(c / static_cast<double>(points.size()));
}

double PathLength(const Stroke& points) {
  double d = 0.0;
  for (size_t i = 1; i < points.size(); ++i) d += (points[i] - points[i - 1]).norm();
  return d;
}

double DistanceAtAngle(const Stroke& points, const Stroke& t, double angle) {
  return DollarPathDistance(DollarRotateBy(points, angle), t);
}

// Arc of an ellipse centred at c, radii r, from angle a0 to a1 (radians, y down so positive
// angles turn clockwise on screen).
void AppendArc(Stroke* s, Eigen::Vector2d c, Eigen::Vector2d r, double a0, double a1, int n) {
  for (int i = 0; i <= n; ++i) {
    const double a = a0 + (a1 - a0) * i / n;
    s->push_back(c + Eigen::Vector2d(r.x() * std::cos(a), r.y() * std::sin(a)));
  }
}

}  // namespace

bool DollarOptions::IsValid(std::string* error) const {
  if (num_points < 8) return Invalid(error, "num_points must be >= 8");
  if (!(square_size > 0) || !std::isfinite(square_size))
    return Invalid(error, "square_size must be > 0");
  if (!(angle_range_rad >= 0 && angle_range_rad <= kPi))
    return Invalid(error, "angle_range_rad in [0, pi]");
  if (!(angle_precision_rad > 0)) return Invalid(error, "angle_precision_rad must be > 0");
  return true;
}

Stroke DollarResample(const Stroke& points_in, int n) {
  GH_CHECK(n >= 2, "resample needs n >= 2");
  const double interval = PathLength(points_in) / (n - 1);
  if (points_in.size() < 2 || !(interval > 0)) return {};
  Stroke points = points_in;
  Stroke out;
  out.reserve(n);
  out.push_back(points[0]);
  double accumulated = 0.0;
  for (size_t i = 1; i < points.size(); ++i) {
    const double d = (points[i] - points[i - 1]).norm();
    if (d > 0 && accumulated + d >= interval) {
      const Eigen::Vector2d q =
          points[i - 1] + ((interval - accumulated) / d) * (points[i] - points[i - 1]);
      out.push_back(q);
      points.insert(points.begin() + static_cast<long>(i), q);  // q starts the next segment
      accumulated = 0.0;
      if (static_cast<int>(out.size()) == n) break;
    } else {
      accumulated += d;
    }
  }
  // Rounding may leave the last point out.
  while (static_cast<int>(out.size()) < n) out.push_back(points_in.back());
  return out;
}

double DollarIndicativeAngle(const Stroke& points) {
  const Eigen::Vector2d c = Centroid(points);
  return std::atan2(c.y() - points[0].y(), c.x() - points[0].x());
}

Stroke DollarRotateBy(const Stroke& points, double angle) {
  const Eigen::Vector2d c = Centroid(points);
  const double co = std::cos(angle), si = std::sin(angle);
  Stroke out;
  out.reserve(points.size());
  for (const auto& p : points) {
    const Eigen::Vector2d d = p - c;
    out.emplace_back(d.x() * co - d.y() * si + c.x(), d.x() * si + d.y() * co + c.y());
  }
  return out;
}

Stroke DollarScaleToSquare(const Stroke& points, double size) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  Eigen::Vector2d extent = hi - lo;
  // A (nearly) one-dimensional stroke would blow up along its thin side; keep that side's
  // scale equal to the other's (the paper leaves 1D gestures out of scope).
  const double big = extent.maxCoeff();
  for (int a = 0; a < 2; ++a)
    if (extent[a] < 1e-6 * big || extent[a] <= 0) extent[a] = big;
  Stroke out;
  out.reserve(points.size());
  for (const auto& p : points)
    out.emplace_back(p.x() * size / extent.x(), p.y() * size / extent.y());
  return out;
}

Stroke DollarTranslateToOrigin(const Stroke& points) {
  const Eigen::Vector2d c = Centroid(points);
  Stroke out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(p - c);
  return out;
}

Stroke DollarNormalize(const Stroke& points, const DollarOptions& options) {
  Stroke s = DollarResample(points, options.num_points);
  if (s.empty()) return s;
  s = DollarRotateBy(s, -DollarIndicativeAngle(s));
  s = DollarScaleToSquare(s, options.square_size);
  s = DollarTranslateToOrigin(s);
  // Finite input near the double range (1e300) overflows in resampling or scaling; such a
  // stroke cannot be normalized, like a degenerate one.
  for (const auto& p : s)
    if (!p.allFinite()) return {};
  return s;
}

double DollarPathDistance(const Stroke& a, const Stroke& b) {
  GH_CHECK(a.size() == b.size() && !a.empty(), "path distance needs equal non-empty strokes");
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d += (a[i] - b[i]).norm();
  return d / static_cast<double>(a.size());
}

double DollarDistanceAtBestAngle(const Stroke& points, const Stroke& t,
                                 const DollarOptions& options) {
  const double phi = 0.5 * (-1.0 + std::sqrt(5.0));
  double a = -options.angle_range_rad, b = options.angle_range_rad;
  double x1 = phi * a + (1.0 - phi) * b;
  double f1 = DistanceAtAngle(points, t, x1);
  double x2 = (1.0 - phi) * a + phi * b;
  double f2 = DistanceAtAngle(points, t, x2);
  while (std::abs(b - a) > options.angle_precision_rad) {
    if (f1 < f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = phi * a + (1.0 - phi) * b;
      f1 = DistanceAtAngle(points, t, x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = (1.0 - phi) * a + phi * b;
      f2 = DistanceAtAngle(points, t, x2);
    }
  }
  return std::min(f1, f2);
}

DollarRecognizer::DollarRecognizer(const DollarOptions& options) : options_(options) {
  std::string error;
  GH_CHECK(options.IsValid(&error), error);
}

Status DollarRecognizer::AddTemplate(const std::string& name, const Stroke& points) {
  for (const auto& p : points)
    if (!p.allFinite()) return Status::Error("$1 template '" + name + "': point is not finite");
  Stroke s = DollarNormalize(points, options_);
  if (s.empty())
    return Status::Error("$1 template '" + name +
                         "': stroke has zero length or coordinates too large to normalize");
  templates_.push_back({name, std::move(s)});
  return Status::Ok();
}

DollarResult DollarRecognizer::Recognize(const Stroke& points) const {
  DollarResult result;
  for (const auto& p : points)
    if (!p.allFinite()) return result;
  const Stroke s = DollarNormalize(points, options_);
  if (s.empty() || templates_.empty()) return result;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < templates_.size(); ++i) {
    const double d = DollarDistanceAtBestAngle(s, templates_[i].points, options_);
    if (d < best) {
      best = d;
      result.template_index = static_cast<int>(i);
    }
  }
  if (result.template_index < 0) return DollarResult();  // no finite distance
  result.name = templates_[result.template_index].name;
  result.distance = best;
  result.score = 1.0 - best / (0.5 * std::sqrt(2.0) * options_.square_size);
  return result;
}

Status ParseDollarTemplates(const std::string& text, const std::string& source,
                            std::vector<NamedStroke>* templates) {
  GH_CHECK(templates != nullptr, "templates output is null");
  json root;
  GH_RETURN_IF_ERROR(gestures_internal::ParseVersionedJson(text, source, kFormat, &root));
  auto err = [&](const std::string& field, const std::string& what) {
    return gestures_internal::FieldError(source, field, what);
  };
  if (!root.contains("templates") || !root["templates"].is_array())
    return err("templates", "must be an array");
  std::vector<NamedStroke> out;
  const json& jt = root["templates"];
  for (size_t i = 0; i < jt.size(); ++i) {
    const std::string field = "templates[" + std::to_string(i) + "]";
    if (!jt[i].is_object()) return err(field, "must be an object");
    if (!jt[i].contains("name") || !jt[i]["name"].is_string() ||
        jt[i]["name"].get<std::string>().empty())
      return err(field + ".name", "must be a non-empty string");
    if (!jt[i].contains("points") || !jt[i]["points"].is_array() || jt[i]["points"].size() < 2)
      return err(field + ".points", "must be an array of at least 2 [x, y] points");
    NamedStroke t;
    t.name = jt[i]["name"].get<std::string>();
    const json& jp = jt[i]["points"];
    for (size_t k = 0; k < jp.size(); ++k) {
      const std::string pf = field + ".points[" + std::to_string(k) + "]";
      if (!jp[k].is_array() || jp[k].size() != 2 || !jp[k][0].is_number() || !jp[k][1].is_number())
        return err(pf, "must be [x, y] numbers");
      const Eigen::Vector2d p(jp[k][0].get<double>(), jp[k][1].get<double>());
      if (!p.allFinite()) return err(pf, "must be finite");
      t.points.push_back(p);
    }
    if (PathLength(t.points) <= 0) return err(field + ".points", "stroke has zero length");
    out.push_back(std::move(t));
  }
  *templates = std::move(out);
  return Status::Ok();
}

Status LoadDollarTemplates(const std::string& path, std::vector<NamedStroke>* templates) {
  return gestures_internal::LoadFile(path, ParseDollarTemplates, templates);
}

std::string SerializeDollarTemplates(const std::vector<NamedStroke>& templates) {
  json root = gestures_internal::VersionedJson(kFormat);
  json jt = json::array();
  for (const NamedStroke& t : templates) {
    json pts = json::array();
    for (const auto& p : t.points) pts.push_back({p.x(), p.y()});
    jt.push_back({{"name", t.name}, {"points", pts}});
  }
  root["templates"] = jt;
  return root.dump() + "\n";
}

Status SaveDollarTemplates(const std::string& path, const std::vector<NamedStroke>& templates) {
  return WriteFileAtomically(path, SerializeDollarTemplates(templates));
}

const std::vector<std::string>& SyntheticStrokeNames() {
  static const std::vector<std::string> names = {
      "circle", "triangle", "rectangle", "check", "v", "caret", "zigzag", "1", "2", "3",
      "4", "5", "6", "7", "8", "9"};
  return names;
}

Stroke SyntheticStroke(const std::string& name, int num_points) {
  using V = Eigen::Vector2d;
  Stroke s;
  if (name == "circle") {
    // Starts at the top, counter-clockwise on screen (as the digit 0 is written).
    AppendArc(&s, V(0.5, 0.5), V(0.5, 0.5), -kPi / 2, -kPi / 2 - 2 * kPi, 64);
  } else if (name == "triangle") {
    s = {V(0.5, 0), V(0, 1), V(1, 1), V(0.5, 0)};
  } else if (name == "rectangle") {
    s = {V(0, 0), V(0, 1), V(1, 1), V(1, 0), V(0, 0)};
  } else if (name == "check") {
    s = {V(0, 0.6), V(0.35, 1), V(1, 0)};
  } else if (name == "v") {
    s = {V(0, 0), V(0.5, 1), V(1, 0)};
  } else if (name == "caret") {
    s = {V(0, 1), V(0.5, 0), V(1, 1)};
  } else if (name == "zigzag") {
    s = {V(0, 0), V(0.25, 1), V(0.5, 0), V(0.75, 1), V(1, 0)};
  } else if (name == "1") {
    s = {V(0.2, 0.25), V(0.6, 0), V(0.6, 1)};
  } else if (name == "2") {
    AppendArc(&s, V(0.5, 0.3), V(0.4, 0.3), kPi, 2.25 * kPi, 24);
    s.push_back(V(0, 1));
    s.push_back(V(1, 1));
  } else if (name == "3") {
    AppendArc(&s, V(0.5, 0.25), V(0.4, 0.25), -0.9 * kPi, 0.5 * kPi, 24);
    AppendArc(&s, V(0.5, 0.75), V(0.45, 0.25), -0.5 * kPi, 0.9 * kPi, 24);
  } else if (name == "4") {
    s = {V(0.55, 0), V(0, 0.65), V(1, 0.65), V(0.7, 0.45), V(0.7, 1)};
  } else if (name == "5") {
    s = {V(0.9, 0), V(0.2, 0), V(0.15, 0.45)};
    AppendArc(&s, V(0.5, 0.7), V(0.4, 0.28), -0.8 * kPi, 0.8 * kPi, 24);
  } else if (name == "6") {
    s = {V(0.8, 0)};
    AppendArc(&s, V(0.5, 0.7), V(0.4, 0.3), kPi, -kPi, 32);
    s.insert(s.begin() + 1, V(0.25, 0.3));
  } else if (name == "7") {
    s = {V(0, 0), V(1, 0), V(0.35, 1)};
  } else if (name == "8") {
    // A figure eight starting at the top: upper loop counter-clockwise, lower clockwise.
    for (int i = 0; i <= 64; ++i) {
      const double t = 2 * kPi * i / 64;
      s.push_back(V(0.5 - 0.4 * std::sin(2 * t), 0.5 - 0.5 * std::cos(t)));
    }
  } else if (name == "9") {
    AppendArc(&s, V(0.5, 0.3), V(0.35, 0.3), 0.0, -2 * kPi, 32);
    s.push_back(V(0.85, 1));
  } else {
    return {};
  }
  return num_points > 1 ? DollarResample(s, num_points) : s;
}

}  // namespace gausshand
