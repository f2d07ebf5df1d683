#include "gausshand/mesh/rasterizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "support/test_camera.h"

namespace gausshand {
namespace {

Camera TestCamera(int w = 64, int h = 48) {
  return PinholeCamera(w, h, 50.0, 50.0, w / 2.0, h / 2.0);
}

struct Soup {
  std::vector<Eigen::Vector3f> v;
  std::vector<std::array<int, 3>> t;
  std::vector<uint8_t> labels;
  RasterMesh Mesh() const {
    RasterMesh m;
    m.vertices_in_camera = &v;
    m.triangles = &t;
    m.triangle_labels = &labels;
    return m;
  }
};

// A camera-facing quad at depth z spanning [x0, x1] x [y0, y1] in pixels.
Soup PixelQuad(const Camera& c, double x0, double y0, double x1, double y1, float z, uint8_t label) {
  Soup s;
  for (auto [u, v] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}})
    s.v.push_back(c.Unproject(u, v, z).cast<float>());
  s.t = {{0, 1, 2}, {0, 2, 3}};
  s.labels = {label, label};
  return s;
}

TEST(RasterizerTest, FrontoParallelQuadGivesItsDepthOverItsPixels) {
  const Camera c = TestCamera();
  // Corners at half-pixel positions: exactly the pixels 10..29 x 5..24 are inside.
  const Soup quad = PixelQuad(c, 9.5, 4.5, 29.5, 24.5, 0.5f, 3);
  RasterTarget target;
  target.Reset(c.width, c.height, false, false);
  const int64_t written = RasterizeMesh(c, RasterOptions(), quad.Mesh(), &target);
  EXPECT_EQ(written, 20 * 20);
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const bool inside = x >= 10 && x <= 29 && y >= 5 && y <= 24;
      if (inside) {
        EXPECT_NEAR(target.depth.at(x, y), 0.5f, 1e-6f) << x << "," << y;
        EXPECT_EQ(target.labels.at(x, y), 3);
      } else {
        EXPECT_EQ(target.depth.at(x, y), 0.0f) << x << "," << y;
        EXPECT_EQ(target.labels.at(x, y), 0);
      }
    }
}

TEST(RasterizerTest, TriangleIdsAreTheFrontMostTriangles) {
  const Camera c = TestCamera();
  // A far quad (triangles 0, 1) over the whole image and a near one (2, 3) over 10..29 x 5..24.
  Soup s = PixelQuad(c, -0.5, -0.5, c.width - 0.5, c.height - 0.5, 0.8f, 1);
  const Soup near_quad = PixelQuad(c, 9.5, 4.5, 29.5, 24.5, 0.5f, 1);
  for (const auto& v : near_quad.v) s.v.push_back(v);
  for (const auto& t : near_quad.t) s.t.push_back({t[0] + 4, t[1] + 4, t[2] + 4});
  const Image<int32_t> ids = RasterizeTriangleIds(c, RasterOptions(), s.v, s.t);
  ASSERT_EQ(ids.width, c.width);
  ASSERT_EQ(ids.height, c.height);
  RasterTarget target;
  target.Reset(c.width, c.height, false, true);
  s.labels.assign(s.t.size(), 0);
  RasterizeMesh(c, RasterOptions(), s.Mesh(), &target);
  EXPECT_EQ(ids.data, target.triangle.data);
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const bool near = x >= 10 && x <= 29 && y >= 5 && y <= 24;
      EXPECT_EQ(ids.at(x, y) >= 2, near) << x << "," << y;
      EXPECT_GE(ids.at(x, y), 0) << x << "," << y;
    }
}

TEST(RasterizerTest, TriangleCoversAboutItsArea) {
  const Camera c = TestCamera(200, 200);
  Soup s;
  // Right triangle with legs of 120 px: area 7200 px^2.
  s.v = {c.Unproject(20.3, 30.7, 1.0).cast<float>(), c.Unproject(140.3, 30.7, 1.0).cast<float>(),
         c.Unproject(20.3, 150.7, 1.0).cast<float>()};
  s.t = {{0, 1, 2}};
  s.labels = {7};
  RasterTarget target;
  target.Reset(c.width, c.height, false, false);
  const int64_t written = RasterizeMesh(c, RasterOptions(), s.Mesh(), &target);
  EXPECT_NEAR(static_cast<double>(written), 7200.0, 130.0);  // boundary pixels: ~ perimeter / 2
}

TEST(RasterizerTest, SharedEdgesCoverEveryPixelExactlyOnce) {
  const Camera c = TestCamera(80, 80);
  // A fan of triangles around an off-grid centre; interior edges meet exactly on pixel
  // centres along some directions, the top-left rule must split them.
  Soup s;
  const Eigen::Vector2d centre(40.0, 40.0);
  s.v.push_back(c.Unproject(centre.x(), centre.y(), 1.0).cast<float>());
  const int n = 16;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    s.v.push_back(c.Unproject(centre.x() + 30 * std::cos(a), centre.y() + 30 * std::sin(a), 1.0).cast<float>());
  }
  for (int i = 0; i < n; ++i) {
    s.t.push_back({0, 1 + i, 1 + (i + 1) % n});
    s.labels.push_back(static_cast<uint8_t>(1 + i % 12));
  }
  // Count coverage per pixel by drawing each triangle into its own cleared target.
  std::vector<int> count(c.width * c.height, 0);
  for (size_t t = 0; t < s.t.size(); ++t) {
    Soup one;
    one.v = s.v;
    one.t = {s.t[t]};
    one.labels = {s.labels[t]};
    RasterTarget target;
    target.Reset(c.width, c.height, false, false);
    RasterizeMesh(c, RasterOptions(), one.Mesh(), &target);
    for (size_t i = 0; i < count.size(); ++i) count[i] += target.depth.data[i] > 0 ? 1 : 0;
  }
  // Pixels well inside the polygon: exactly one triangle each.
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x)
      if ((Eigen::Vector2d(x, y) - centre).norm() < 25.0) {
        EXPECT_EQ(count[y * c.width + x], 1) << x << "," << y;
      }
}

TEST(RasterizerTest, TiltedPlaneDepthIsPerspectiveCorrect) {
  const Camera c = TestCamera(64, 64);
  // Plane z = 0.5 + 0.5 x (strongly tilted), between x = -0.3 and 0.3 at y in [-0.3, 0.3].
  Soup s;
  auto p = [](float x, float y) { return Eigen::Vector3f(x, y, 0.5f + 0.5f * x); };
  s.v = {p(-0.3f, -0.3f), p(0.3f, -0.3f), p(0.3f, 0.3f), p(-0.3f, 0.3f)};
  s.t = {{0, 1, 2}, {0, 2, 3}};
  s.labels = {1, 1};
  RasterTarget target;
  target.Reset(c.width, c.height, true, true);
  std::vector<float> attribute = {1.0f, 2.0f, 3.0f, 4.0f};
  RasterMesh m = s.Mesh();
  m.vertex_attribute = &attribute;
  RasterizeMesh(c, RasterOptions(), m, &target);
  int checked = 0;
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const float z = target.depth.at(x, y);
      if (z <= 0) continue;
      // Ray (a, b, 1) t meets z = 0.5 + 0.5 x: t = 0.5 / (1 - 0.5 a).
      const double a = (x - c.cx) / c.fx;
      EXPECT_NEAR(z, 0.5 / (1.0 - 0.5 * a), 3e-5) << x << "," << y;
      EXPECT_GE(target.triangle.at(x, y), 0);
      ++checked;
    }
  EXPECT_GT(checked, 500);
}

TEST(RasterizerTest, NearerSurfaceWinsAndNearPlaneClips) {
  const Camera c = TestCamera();
  RasterTarget target;
  target.Reset(c.width, c.height, false, false);
  const Soup far = PixelQuad(c, -0.5, -0.5, c.width - 0.5, c.height - 0.5, 1.0f, 1);
  const Soup near = PixelQuad(c, 9.5, 9.5, 19.5, 19.5, 0.4f, 2);
  RasterizeMesh(c, RasterOptions(), near.Mesh(), &target);
  RasterizeMesh(c, RasterOptions(), far.Mesh(), &target);
  EXPECT_EQ(target.labels.at(15, 15), 2);
  EXPECT_NEAR(target.depth.at(15, 15), 0.4f, 1e-6f);
  EXPECT_EQ(target.labels.at(30, 30), 1);
  // A triangle crossing the near plane (one vertex behind the camera) draws its front part.
  Soup crossing;
  crossing.v = {{-0.2f, -0.1f, 0.3f}, {0.2f, -0.1f, 0.3f}, {0.0f, 0.3f, -0.2f}};
  crossing.t = {{0, 1, 2}};
  crossing.labels = {5};
  RasterTarget t2;
  t2.Reset(c.width, c.height, false, false);
  EXPECT_GT(RasterizeMesh(c, RasterOptions(), crossing.Mesh(), &t2), 0);
  for (float z : t2.depth.data) EXPECT_TRUE(z == 0.0f || (z >= 0.02f - 1e-6f && z <= 0.3f + 1e-5f));
}

TEST(RasterizerTest, OptionsAreValidated) {
  std::string error;
  EXPECT_TRUE(RasterOptions().IsValid(&error)) << error;
  for (double near_m : {0.0, -0.01, std::nan(""), std::numeric_limits<double>::infinity()}) {
    RasterOptions options;
    options.near_m = near_m;
    error.clear();
    EXPECT_FALSE(options.IsValid(&error)) << near_m;
    EXPECT_NE(error.find("near_m"), std::string::npos) << error;
  }
  RasterOptions bad;
  bad.near_m = 0.0;
  EXPECT_FALSE(bad.IsValid(nullptr));  // a null error is allowed
}

}  // namespace
}  // namespace gausshand
