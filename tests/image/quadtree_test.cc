#include "gausshand/image/quadtree.h"

#include <gtest/gtest.h>

namespace gausshand {
namespace {

HandSegmentation FullMask(const DepthImage& d) {
  HandSegmentation s;
  s.found = true;
  s.mask = Image<uint8_t>(d.width, d.height, 0);
  s.x_begin = d.width;
  s.y_begin = d.height;
  for (int y = 0; y < d.height; ++y)
    for (int x = 0; x < d.width; ++x)
      if (d.at(x, y) > 0) {
        s.mask.at(x, y) = 1;
        s.x_begin = std::min(s.x_begin, x);
        s.y_begin = std::min(s.y_begin, y);
        s.x_end = std::max(s.x_end, x + 1);
        s.y_end = std::max(s.y_end, y + 1);
      }
  return s;
}

TEST(Quadtree, FlatSquareGivesRootCells) {
  DepthImage d(64, 64, 0.0f);
  for (int y = 16; y < 48; ++y)
    for (int x = 16; x < 48; ++x) d.at(x, y) = 0.5f;
  ImageGaussians g;
  DecomposeDepth(d, FullMask(d), QuadtreeOptions(), &g);
  ASSERT_EQ(g.gaussians.size(), 4u);  // four aligned 16 px cells
  double total = 0;
  for (const ImageGaussian& q : g.gaussians) {
    EXPECT_EQ(q.size_px, 16);
    EXPECT_DOUBLE_EQ(q.sigma_px, 8.0);
    EXPECT_FLOAT_EQ(q.depth_m, 0.5f);
    EXPECT_EQ(q.pixel_count, 256);
    total += M_PI * 64;
  }
  EXPECT_NEAR(g.self_overlap, total, 1e-9);
  EXPECT_NEAR(g.gaussians[0].mean_px.x(), 23.5, 1e-12);
}

TEST(Quadtree, SplitsOnDepthSpreadAndEdges) {
  DepthImage d(64, 64, 0.0f);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) d.at(x, y) = x < 8 ? 0.5f : 0.6f;  // a step at x = 8
  for (int y = 40; y < 43; ++y)
    for (int x = 40; x < 43; ++x) d.at(x, y) = 0.5f;  // a 3x3 island
  ImageGaussians g;
  QuadtreeOptions o;
  DecomposeDepth(d, FullMask(d), o, &g);
  int small = 0, big = 0, covered = 0;
  for (const ImageGaussian& q : g.gaussians) {
    if (q.size_px == 16) ++big;
    if (q.size_px < 16) ++small;
    covered += q.pixel_count;
    // No leaf straddles the step.
    EXPECT_TRUE(q.x + q.size_px <= 8 || q.x >= 8 || q.size_px == o.min_cell_px);
  }
  EXPECT_EQ(big, 2);      // right half, step-free cells at x >= 16
  EXPECT_GT(small, 4);
  EXPECT_GE(covered, 32 * 32);  // island cells partly covered count too
}

TEST(Quadtree, PartProbabilitiesAreAveraged) {
  DepthImage d(32, 32, 0.0f);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) d.at(x, y) = 0.5f;
  const HandSegmentation seg = FullMask(d);
  ImageGaussians g;
  DecomposeDepth(d, seg, QuadtreeOptions(), &g);
  ASSERT_EQ(g.gaussians.size(), 1u);
  PartProbabilityImage p;
  p.width = 32;
  p.height = 32;
  p.data.assign(32 * 32 * kNumParts, 0.0f);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) p.data[(y * 32 + x) * kNumParts + (x < 8 ? kPartPalm : kPartIndexTip)] = 1.0f;
  ASSERT_TRUE(AttachPartProbabilities(p, seg, &g).ok());
  EXPECT_NEAR(g.part_probabilities[0][kPartPalm], 0.5, 1e-6);
  EXPECT_NEAR(g.part_probabilities[0][kPartIndexTip], 0.5, 1e-6);
  p.width = 31;
  EXPECT_FALSE(AttachPartProbabilities(p, seg, &g).ok());
}

// Each rule of QuadtreeOptions::IsValid rejects its field by name; the defaults pass.
TEST(Quadtree, OptionsValidation) {
  std::string error;
  EXPECT_TRUE(QuadtreeOptions().IsValid(&error)) << error;
  auto rejects = [](const QuadtreeOptions& o, const std::string& field) {
    std::string e;
    EXPECT_FALSE(o.IsValid(&e)) << field;
    EXPECT_NE(e.find(field), std::string::npos) << e;
  };
  QuadtreeOptions o;
  o.max_cell_px = 12;  // not a power of two
  rejects(o, "max_cell_px");
  o = QuadtreeOptions();
  o.min_cell_px = 32;  // above max_cell_px
  rejects(o, "min_cell_px");
  o = QuadtreeOptions();
  o.max_depth_spread_m = 0.0;
  rejects(o, "max_depth_spread_m");
  o = QuadtreeOptions();
  o.min_valid_fraction = 1.5;
  rejects(o, "min_valid_fraction");
  o = QuadtreeOptions();
  o.sigma_scale = 4.0;
  rejects(o, "sigma_scale");
}

}  // namespace
}  // namespace gausshand
