#include "gausshand/mesh/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "gausshand/core/status.h"

namespace gausshand {
namespace {

constexpr int kSubpixelBits = 8;
constexpr int64_t kSubpixel = int64_t{1} << kSubpixelBits;
// Projected coordinates beyond this (pixels) are not drawn; keeps the 64-bit edge
// functions far from overflow. Only reachable with geometry just past the near plane far
// off-axis, which never covers the image anyway.
constexpr double kMaxCoordinatePx = 1.0e6;

struct ClipVertex {
  Eigen::Vector3f p;
  float attribute;
};

// A triangle after projection: fixed-point pixel coordinates, 1/z and attribute/z per vertex.
struct ScreenVertex {
  int64_t x, y;
  float inv_z;
  float attr_over_z;
};

// Fills the pixels of one screen triangle. Returns pixels written.
int64_t DrawScreenTriangle(ScreenVertex v0, ScreenVertex v1, ScreenVertex v2, uint8_t label,
                           int32_t triangle_id, bool with_attribute, RasterTarget* target) {
  auto edge = [](const ScreenVertex& a, const ScreenVertex& b, int64_t px, int64_t py) {
    return (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
  };
  int64_t area = edge(v0, v1, v2.x, v2.y);
  if (area == 0) return 0;
  if (area < 0) {
    std::swap(v1, v2);
    area = -area;
  }
  const int width = target->depth.width;
  const int height = target->depth.height;
  const int64_t min_x = std::min({v0.x, v1.x, v2.x});
  const int64_t max_x = std::max({v0.x, v1.x, v2.x});
  const int64_t min_y = std::min({v0.y, v1.y, v2.y});
  const int64_t max_y = std::max({v0.y, v1.y, v2.y});
  // Pixel centres are at integer coordinates: the covered columns are ceil(min)..floor(max).
  auto ceil_div = [](int64_t a) { return -((-a) >> kSubpixelBits); };
  const int x0 = static_cast<int>(std::max<int64_t>(0, ceil_div(min_x)));
  const int x1 = static_cast<int>(std::min<int64_t>(width - 1, max_x >> kSubpixelBits));
  const int y0 = static_cast<int>(std::max<int64_t>(0, ceil_div(min_y)));
  const int y1 = static_cast<int>(std::min<int64_t>(height - 1, max_y >> kSubpixelBits));
  if (x0 > x1 || y0 > y1) return 0;

  // Edge i is opposite vertex i; E_i > 0 inside. Top-left rule (image y down, positive
  // area): an edge a->b is "top" when horizontal with b.x > a.x, "left" when b.y < a.y;
  // pixels exactly on other edges are excluded (bias -1).
  const ScreenVertex* va[3] = {&v1, &v2, &v0};
  const ScreenVertex* vb[3] = {&v2, &v0, &v1};
  int64_t row_e[3], step_x[3], step_y[3];
  const int64_t px0 = int64_t{x0} << kSubpixelBits;
  const int64_t py0 = int64_t{y0} << kSubpixelBits;
  for (int i = 0; i < 3; ++i) {
    const int64_t dx = vb[i]->x - va[i]->x;
    const int64_t dy = vb[i]->y - va[i]->y;
    const bool top_left = dy < 0 || (dy == 0 && dx > 0);
    row_e[i] = edge(*va[i], *vb[i], px0, py0) + (top_left ? 0 : -1);
    step_x[i] = -dy * kSubpixel;
    step_y[i] = dx * kSubpixel;
  }
  const double inv_area = 1.0 / static_cast<double>(area);
  // Barycentric weight of vertex i is E_i / area (bias of at most 1/area is negligible).
  const float iz[3] = {v0.inv_z, v1.inv_z, v2.inv_z};
  const float az[3] = {v0.attr_over_z, v1.attr_over_z, v2.attr_over_z};

  int64_t written = 0;
  float* depth = target->depth.data.data();
  uint8_t* labels = target->labels.data.data();
  float* attribute = with_attribute ? target->attribute.data.data() : nullptr;
  int32_t* tri = target->triangle.empty() ? nullptr : target->triangle.data.data();
  for (int y = y0; y <= y1; ++y) {
    int64_t e0 = row_e[0], e1 = row_e[1], e2 = row_e[2];
    const size_t row = static_cast<size_t>(y) * width;
    for (int x = x0; x <= x1; ++x) {
      if ((e0 | e1 | e2) >= 0) {
        const double b0 = static_cast<double>(e0) * inv_area;
        const double b1 = static_cast<double>(e1) * inv_area;
        const double b2 = static_cast<double>(e2) * inv_area;
        const double inv_z = b0 * iz[0] + b1 * iz[1] + b2 * iz[2];
        if (inv_z > 0.0) {
          const float z = static_cast<float>(1.0 / inv_z);
          const size_t idx = row + x;
          const float current = depth[idx];
          if (current == 0.0f || z < current) {
            depth[idx] = z;
            labels[idx] = label;
            if (attribute)
              attribute[idx] = static_cast<float>((b0 * az[0] + b1 * az[1] + b2 * az[2]) / inv_z);
            if (tri) tri[idx] = triangle_id;
            ++written;
          }
        }
      }
      e0 += step_x[0];
      e1 += step_x[1];
      e2 += step_x[2];
    }
    row_e[0] += step_y[0];
    row_e[1] += step_y[1];
    row_e[2] += step_y[2];
  }
  return written;
}

bool ToScreen(const Camera& camera, const ClipVertex& c, ScreenVertex* s) {
  const double inv_z = 1.0 / c.p.z();
  const double u = camera.fx * c.p.x() * inv_z + camera.cx;
  const double v = camera.fy * c.p.y() * inv_z + camera.cy;
  if (!(std::abs(u) < kMaxCoordinatePx && std::abs(v) < kMaxCoordinatePx)) return false;
  s->x = static_cast<int64_t>(std::llround(u * kSubpixel));
  s->y = static_cast<int64_t>(std::llround(v * kSubpixel));
  s->inv_z = static_cast<float>(inv_z);
  s->attr_over_z = static_cast<float>(c.attribute * inv_z);
  return true;
}

}  // namespace

void RasterTarget::Reset(int width, int height, bool with_attribute, bool with_triangle_ids) {
  GH_CHECK(width > 0 && height > 0, "raster target needs a positive size");
  const size_t n = static_cast<size_t>(width) * height;
  depth.width = labels.width = width;
  depth.height = labels.height = height;
  depth.data.assign(n, 0.0f);
  labels.data.assign(n, 0);
  if (with_attribute) {
    attribute.width = width;
    attribute.height = height;
    attribute.data.assign(n, 0.0f);
  } else {
    attribute = Image<float>();
  }
  if (with_triangle_ids) {
    triangle.width = width;
    triangle.height = height;
    triangle.data.assign(n, -1);
  } else {
    triangle = Image<int32_t>();
  }
}

bool RasterOptions::IsValid(std::string* error) const {
  if (!(near_m > 0.0) || !std::isfinite(near_m))
    return Invalid(error, "near_m must be positive and finite");
  return true;
}

int64_t RasterizeMesh(const Camera& camera, const RasterOptions& options, const RasterMesh& mesh,
                      RasterTarget* target) {
  GH_CHECK(target != nullptr, "raster target is null");
  GH_CHECK(options.IsValid(nullptr), "raster options are invalid (near_m must be positive)");
  GH_CHECK(mesh.vertices_in_camera && mesh.triangles && mesh.triangle_labels, "mesh is incomplete");
  GH_CHECK(target->depth.width == camera.width && target->depth.height == camera.height,
           "raster target size differs from the camera");
  const auto& vertices = *mesh.vertices_in_camera;
  const auto& triangles = *mesh.triangles;
  GH_CHECK(mesh.triangle_labels->size() == triangles.size(), "one label per triangle needed");
  const bool with_attribute = mesh.vertex_attribute != nullptr && !target->attribute.empty();
  if (mesh.vertex_attribute)
    GH_CHECK(mesh.vertex_attribute->size() == vertices.size(), "one attribute per vertex needed");
  const float near_z = static_cast<float>(options.near_m);

  int64_t written = 0;
  const int n_vertices = static_cast<int>(vertices.size());
  for (size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    ClipVertex in[3];
    int n_behind = 0;
    for (int k = 0; k < 3; ++k) {
      GH_CHECK(tri[k] >= 0 && tri[k] < n_vertices, "triangle index out of range");
      in[k].p = vertices[tri[k]];
      in[k].attribute = mesh.vertex_attribute ? (*mesh.vertex_attribute)[tri[k]] : 0.0f;
      if (!(in[k].p.z() >= near_z)) ++n_behind;
    }
    if (n_behind == 3) continue;
    const uint8_t label = (*mesh.triangle_labels)[t];
    const int32_t id = mesh.triangle_id_offset + static_cast<int32_t>(t);
    ClipVertex poly[4];
    int n_poly = 0;
    if (n_behind == 0) {
      poly[0] = in[0];
      poly[1] = in[1];
      poly[2] = in[2];
      n_poly = 3;
    } else {
      // Sutherland-Hodgman against the plane z = near.
      for (int k = 0; k < 3; ++k) {
        const ClipVertex& a = in[k];
        const ClipVertex& b = in[(k + 1) % 3];
        const bool a_in = a.p.z() >= near_z;
        const bool b_in = b.p.z() >= near_z;
        if (a_in) poly[n_poly++] = a;
        if (a_in != b_in) {
          const float s = (near_z - a.p.z()) / (b.p.z() - a.p.z());
          ClipVertex c;
          c.p = a.p + s * (b.p - a.p);
          c.p.z() = near_z;
          c.attribute = a.attribute + s * (b.attribute - a.attribute);
          poly[n_poly++] = c;
        }
      }
    }
    ScreenVertex s[4];
    bool ok = true;
    for (int k = 0; k < n_poly && ok; ++k) ok = ToScreen(camera, poly[k], &s[k]);
    if (!ok) continue;
    for (int k = 1; k + 1 < n_poly; ++k)
      written += DrawScreenTriangle(s[0], s[k], s[k + 1], label, id, with_attribute, target);
  }
  return written;
}

Image<int32_t> RasterizeTriangleIds(const Camera& camera, const RasterOptions& options,
                                    const std::vector<Eigen::Vector3f>& vertices_in_camera,
                                    const std::vector<std::array<int, 3>>& triangles) {
  const std::vector<uint8_t> labels(triangles.size(), 0);
  RasterMesh mesh;
  mesh.vertices_in_camera = &vertices_in_camera;
  mesh.triangles = &triangles;
  mesh.triangle_labels = &labels;
  RasterTarget target;
  target.Reset(camera.width, camera.height, false, true);
  RasterizeMesh(camera, options, mesh, &target);
  return std::move(target.triangle);
}

}  // namespace gausshand
