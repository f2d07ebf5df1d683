#include "gausshand/image/color_gaussians.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace gausshand {
namespace {

ColorRegion FullRegion(int w, int h) {
  ColorRegion r;
  r.mask = Image<uint8_t>(w, h, 1);
  r.x_end = w;
  r.y_end = h;
  r.pixel_count = w * h;
  return r;
}

// Four uniform patches split at x = 20 and y = 40 (neither on the 16 px root grid).
ColorImage FourPatches(int w, int h, const Rgb colours[4]) {
  ColorImage im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) im.at(x, y) = colours[(x < 20 ? 0 : 1) + (y < 40 ? 0 : 2)];
  return im;
}

const Rgb kPatchColours[4] = {{200, 140, 110}, {60, 110, 200}, {60, 160, 60}, {230, 230, 230}};

int PatchOf(int x, int y) { return (x < 20 ? 0 : 1) + (y < 40 ? 0 : 2); }

TEST(ColorQuadtree, UniformPatchesGiveLeavesOnPatchBoundariesWithTheirColours) {
  const ColorImage im = FourPatches(64, 64, kPatchColours);
  ColorImageGaussians g;
  const ColorQuadtreeOptions o;
  ASSERT_TRUE(DecomposeColor(im, FullRegion(64, 64), SkinModel(), o, &g).ok());
  EXPECT_EQ(g.width, 64);
  EXPECT_EQ(g.height, 64);
  int covered = 0, big = 0;
  double overlap = 0;
  for (const ColorImageGaussian& q : g.gaussians) {
    covered += q.pixel_count;
    big += q.size_px == 16;
    overlap += M_PI * q.sigma_px * q.sigma_px;
    EXPECT_DOUBLE_EQ(q.sigma_px, 0.5 * q.size_px);
    EXPECT_EQ(q.pixel_count, q.size_px * q.size_px);
    // No leaf straddles a boundary: its corners are in one patch.
    const int p = PatchOf(q.x, q.y);
    EXPECT_EQ(PatchOf(q.x + q.size_px - 1, q.y + q.size_px - 1), p) << q.x << "," << q.y << " " << q.size_px;
    const Rgb c = kPatchColours[p];
    EXPECT_NEAR(q.color.x(), c.r / 255.0, 1e-5);
    EXPECT_NEAR(q.color.y(), c.g / 255.0, 1e-5);
    EXPECT_NEAR(q.color.z(), c.b / 255.0, 1e-5);
    EXPECT_NEAR(q.mean_px.x(), q.x + 0.5 * (q.size_px - 1), 1e-3);
    EXPECT_NEAR(q.mean_px.y(), q.y + 0.5 * (q.size_px - 1), 1e-3);
  }
  EXPECT_EQ(covered, 64 * 64);
  EXPECT_NEAR(g.self_overlap, overlap, 1e-6);
  // Cells away from the boundaries stay whole: x in [32, 64) x y in [0, 32) and [48, 64).
  EXPECT_GE(big, 6);
  // The boundary at x = 20 is resolved by 4 px cells (16 + 4), not by the smallest.
  for (const ColorImageGaussian& q : g.gaussians) EXPECT_GE(q.size_px, 4);
}

TEST(ColorQuadtree, LeavesCarryTheSkinProbabilityOfTheirPixels) {
  const ColorImage im = FourPatches(64, 64, kPatchColours);
  const SkinModel skin;  // the generic prior
  ColorImageGaussians g;
  ASSERT_TRUE(DecomposeColor(im, FullRegion(64, 64), skin, ColorQuadtreeOptions(), &g).ok());
  for (const ColorImageGaussian& q : g.gaussians) {
    const int p = PatchOf(q.x, q.y);
    EXPECT_NEAR(q.skin, skin.SkinProbability(kPatchColours[p]), 1e-5);
    if (p == 0) EXPECT_GT(q.skin, 0.5);
    else EXPECT_LT(q.skin, 0.5);
  }
}

TEST(ColorQuadtree, StaysInsideTheRegionAndDropsSparseLeaves) {
  ColorImage im(64, 64, Rgb{180, 120, 90});
  ColorRegion region;
  region.mask = Image<uint8_t>(64, 64, 0);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      if ((x - 30) * (x - 30) + (y - 34) * (y - 34) < 15 * 15) region.mask.at(x, y) = 1;
  region.mask.at(2, 2) = 1;  // a lone pixel: its 2x2 leaf is a quarter covered, dropped
  SetRegionBox(&region);
  EXPECT_EQ(region.x_begin, 2);
  EXPECT_EQ(region.y_begin, 2);
  EXPECT_EQ(region.x_end, 45);
  EXPECT_EQ(region.y_end, 49);
  int count = 0;
  for (uint8_t v : region.mask.data) count += v;
  EXPECT_EQ(region.pixel_count, count);
  ColorImageGaussians g;
  ColorDecomposer decomposer;
  ASSERT_TRUE(decomposer.Decompose(im, region, SkinModel(), ColorQuadtreeOptions(), &g).ok());
  ASSERT_FALSE(g.gaussians.empty());
  int covered = 0;
  for (const ColorImageGaussian& q : g.gaussians) {
    covered += q.pixel_count;
    EXPECT_GE(q.pixel_count, 0.5 * q.size_px * q.size_px);
    EXPECT_FALSE(q.x == 2 && q.y == 2);
    const double dx = q.mean_px.x() - 30, dy = q.mean_px.y() - 34;
    EXPECT_LT(dx * dx + dy * dy, 15.0 * 15.0);
  }
  EXPECT_GT(covered, 0.95 * (region.pixel_count - 1));
  EXPECT_LE(covered, region.pixel_count);
  // A second call on the same decomposer gives the same leaves.
  ColorImageGaussians again;
  ASSERT_TRUE(decomposer.Decompose(im, region, SkinModel(), ColorQuadtreeOptions(), &again).ok());
  ASSERT_EQ(again.gaussians.size(), g.gaussians.size());
  EXPECT_EQ(again.self_overlap, g.self_overlap);
}

TEST(ColorQuadtree, NoisyColourSplitsOnlyAboveTheSpreadThreshold) {
  ColorImage im(32, 32);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const uint8_t d = static_cast<uint8_t>(((x * 7 + y * 13) % 5) * 2);  // +-4 levels
      im.at(x, y) = {static_cast<uint8_t>(150 + d), static_cast<uint8_t>(100 + d), static_cast<uint8_t>(80 + d)};
    }
  ColorImageGaussians g;
  ASSERT_TRUE(DecomposeColor(im, FullRegion(32, 32), SkinModel(), ColorQuadtreeOptions(), &g).ok());
  EXPECT_EQ(g.gaussians.size(), 4u);  // noise of 0.02 RMS < 0.1: root cells
  ColorQuadtreeOptions tight;
  tight.max_color_spread = 0.005;
  ASSERT_TRUE(DecomposeColor(im, FullRegion(32, 32), SkinModel(), tight, &g).ok());
  EXPECT_EQ(g.gaussians.size(), 256u);  // all split to 2 px cells
}

TEST(ColorQuadtree, EmptyRegionGivesNoGaussians) {
  ColorImage im(32, 32, Rgb{1, 2, 3});
  ColorRegion region;
  region.mask = Image<uint8_t>(32, 32, 0);
  ColorImageGaussians g;
  g.gaussians.resize(3);
  ASSERT_TRUE(DecomposeColor(im, region, SkinModel(), ColorQuadtreeOptions(), &g).ok());
  EXPECT_TRUE(g.gaussians.empty());
  EXPECT_EQ(g.self_overlap, 0.0);
}

TEST(ColorQuadtree, MalformedInputGivesAClearStatus) {
  ColorImageGaussians g;
  const SkinModel skin;
  Status s = DecomposeColor(ColorImage(), FullRegion(4, 4), skin, ColorQuadtreeOptions(), &g);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("empty"), std::string::npos) << s.message();
  s = DecomposeColor(ColorImage(32, 32), FullRegion(16, 32), skin, ColorQuadtreeOptions(), &g);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("region mask is 16x32, image 32x32"), std::string::npos) << s.message();
  ColorQuadtreeOptions o;
  o.max_color_spread = std::numeric_limits<double>::quiet_NaN();
  s = DecomposeColor(ColorImage(32, 32), FullRegion(32, 32), skin, o, &g);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("max_color_spread"), std::string::npos) << s.message();
  o = ColorQuadtreeOptions();
  o.min_cell_px = 3;
  EXPECT_FALSE(DecomposeColor(ColorImage(32, 32), FullRegion(32, 32), skin, o, &g).ok());
  o = ColorQuadtreeOptions();
  o.sigma_scale = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.IsValid(nullptr));
  // A region whose box lies outside the image is clipped, not read out of bounds.
  ColorRegion wild = FullRegion(32, 32);
  wild.x_begin = -50;
  wild.x_end = 500;
  wild.y_end = 900;
  ASSERT_TRUE(DecomposeColor(ColorImage(32, 32), wild, skin, ColorQuadtreeOptions(), &g).ok());
  EXPECT_EQ(g.gaussians.size(), 4u);
}

TEST(SkinRegion, KeepsTheLargestSkinComponentsWithAMargin) {
  ColorImage im(80, 60, Rgb{60, 110, 200});
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) {
      if ((x - 30) * (x - 30) + (y - 30) * (y - 30) < 12 * 12) im.at(x, y) = {200, 140, 110};  // the hand
      if (x >= 70 && x < 73 && y >= 5 && y < 8) im.at(x, y) = {200, 140, 110};                  // a speck
    }
  SkinRegionOptions o;
  o.margin_px = 2;
  ColorRegion region;
  Image<float> probability;
  ASSERT_TRUE(FindSkinRegion(im, SkinModel(), o, &region, &probability).ok());
  EXPECT_EQ(probability.width, 80);
  EXPECT_GT(probability.at(30, 30), 0.5f);
  EXPECT_LT(probability.at(5, 5), 0.5f);
  EXPECT_EQ(region.mask.at(71, 6), 0);  // 9 pixels < min_component_pixels
  EXPECT_EQ(region.mask.at(30, 30), 1);
  EXPECT_EQ(region.mask.at(30 + 12, 30), 1);  // the margin
  EXPECT_EQ(region.mask.at(30 + 15, 30), 0);
  EXPECT_EQ(region.x_begin, 30 - 11 - 2);
  EXPECT_EQ(region.x_end, 30 + 11 + 2 + 1);
  // No skin at all: an empty region, not an error.
  ASSERT_TRUE(FindSkinRegion(ColorImage(20, 20, Rgb{60, 110, 200}), SkinModel(), o, &region).ok());
  EXPECT_EQ(region.pixel_count, 0);
  EXPECT_FALSE(FindSkinRegion(ColorImage(), SkinModel(), o, &region).ok());
  o.threshold = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(FindSkinRegion(im, SkinModel(), o, &region).ok());
}

// The skin region by its definition, pixel by pixel: P(skin) >= threshold, 4-connected
// components by flood fill numbered in raster order, the largest kept (ties: the first),
// dilated by margin_px over the whole image.
Image<uint8_t> ReferenceSkinRegion(const ColorImage& im, const SkinModel& skin, const SkinRegionOptions& o) {
  const int w = im.width, h = im.height;
  std::vector<int> label(static_cast<size_t>(w) * h, -1), sizes, stack;
  auto is_skin = [&](int i) { return skin.SkinProbability(im.data[i]) >= static_cast<float>(o.threshold); };
  for (int start = 0; start < w * h; ++start) {
    if (label[start] >= 0 || !is_skin(start)) continue;
    const int id = static_cast<int>(sizes.size());
    sizes.push_back(0);
    label[start] = id;
    stack.push_back(start);
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      ++sizes[id];
      const int x = i % w, y = i / w;
      for (int n : {x > 0 ? i - 1 : -1, x + 1 < w ? i + 1 : -1, y > 0 ? i - w : -1, y + 1 < h ? i + w : -1})
        if (n >= 0 && label[n] < 0 && is_skin(n)) {
          label[n] = id;
          stack.push_back(n);
        }
    }
  }
  std::vector<int> order(sizes.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return sizes[a] > sizes[b]; });
  std::vector<char> keep(sizes.size(), 0);
  for (size_t k = 0; k < order.size() && static_cast<int>(k) < o.max_components; ++k)
    keep[order[k]] = sizes[order[k]] >= o.min_component_pixels;
  Image<uint8_t> out(w, h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool in = false;
      for (int dy = -o.margin_px; dy <= o.margin_px && !in; ++dy)
        for (int dx = -o.margin_px; dx <= o.margin_px && !in; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= w || v >= h) continue;
          const int l = label[static_cast<size_t>(v) * w + u];
          in = l >= 0 && keep[l];
        }
      out.at(x, y) = in;
    }
  return out;
}

// Skin-coloured discs and specks of several sizes, some touching, on a blue background with
// skin-coloured noise pixels (fixed seed).
ColorImage SkinBlobs(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1), radius(1, 14);
  ColorImage im(w, h, Rgb{60, 110, 200});
  const Rgb skin{200, 140, 110};
  for (int b = 0; b < 25; ++b) {
    const int cx = px(rng), cy = py(rng), r = radius(rng);
    for (int y = std::max(0, cy - r); y < std::min(h, cy + r + 1); ++y)
      for (int x = std::max(0, cx - r); x < std::min(w, cx + r + 1); ++x)
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) im.at(x, y) = skin;
  }
  for (int k = 0; k < w * h / 20; ++k) im.at(px(rng), py(rng)) = skin;
  return im;
}

TEST(SkinRegion, MatchesTheDefinitionPixelByPixel) {
  const SkinModel skin;
  SkinRegionFinder finder;  // one finder for every call: its buffers must not leak between them
  int compared = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const ColorImage im = SkinBlobs(seed % 2 ? 120 : 97, seed % 2 ? 90 : 131, seed);
    for (int components : {1, 2, 5, 1 << 20})
      for (int min_pixels : {1, 40})
        for (int margin : {0, 2, 5}) {
          SkinRegionOptions o;
          o.max_components = components;
          o.min_component_pixels = min_pixels;
          o.margin_px = margin;
          ColorRegion region;
          ASSERT_TRUE(finder.Find(im, skin, o, &region).ok());
          const Image<uint8_t> expected = ReferenceSkinRegion(im, skin, o);
          ASSERT_EQ(region.mask.data, expected.data) << "seed " << seed << " components " << components
                                                     << " min " << min_pixels << " margin " << margin;
          ColorRegion boxed;
          boxed.mask = expected;
          SetRegionBox(&boxed);
          EXPECT_EQ(region.pixel_count, boxed.pixel_count);
          EXPECT_EQ(region.x_begin, boxed.x_begin);
          EXPECT_EQ(region.y_begin, boxed.y_begin);
          EXPECT_EQ(region.x_end, boxed.x_end);
          EXPECT_EQ(region.y_end, boxed.y_end);
          compared += region.pixel_count > 0;
        }
  }
  EXPECT_GT(compared, 80);
}

TEST(SkinRegion, AWindowGivesTheWholeViewsRegionCutToIt) {
  const SkinModel skin;
  const ColorImage im = SkinBlobs(120, 90, 7);
  SkinRegionOptions all;
  all.max_components = 1 << 20;
  all.min_component_pixels = 1;
  all.margin_px = 3;
  ColorRegion whole, windowed;
  SkinRegionFinder finder;
  ASSERT_TRUE(finder.Find(im, skin, all, &whole).ok());
  for (const PixelWindow& window : {PixelWindow{10, 5, 60, 50}, PixelWindow{-20, -20, 30, 200},
                                    PixelWindow{100, 70, 400, 400}, PixelWindow{50, 50, 50, 80}}) {
    ASSERT_TRUE(finder.Find(im, skin, all, &windowed, nullptr, &window).ok());
    ColorRegion expected = whole;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x)
        if (x < window.x_begin || x >= window.x_end || y < window.y_begin || y >= window.y_end)
          expected.mask.at(x, y) = 0;
    SetRegionBox(&expected);
    EXPECT_EQ(windowed.mask.data, expected.mask.data) << window.x_begin << "," << window.y_begin;
    EXPECT_EQ(windowed.pixel_count, expected.pixel_count);
    EXPECT_EQ(windowed.x_begin, expected.x_begin);
    EXPECT_EQ(windowed.y_end, expected.y_end);
  }
  // The probabilities asked for are the whole view's, with or without a window.
  Image<float> p, reference;
  const PixelWindow window{10, 5, 60, 50};
  ASSERT_TRUE(finder.Find(im, skin, all, &windowed, &p, &window).ok());
  skin.ProbabilityImage(im, &reference);
  EXPECT_EQ(p.data, reference.data);
}

TEST(RegionProjection, IdentityCamerasReproduceTheMask) {
  Camera depth_camera;
  Camera color_camera = depth_camera;
  color_camera.name = "cam1";
  color_camera.kind = CameraKind::kColor;
  DepthImage depth(320, 240, 0.8f);  // a wall behind
  Image<uint8_t> mask(320, 240, 0);
  for (int y = 100; y < 140; ++y)
    for (int x = 150; x < 180; ++x) {
      depth.at(x, y) = 0.5f;
      mask.at(x, y) = 1;
    }
  RegionProjectionOptions o;
  o.splat_scale = 1.0;
  o.close_px = 0;
  ColorRegion region;
  ASSERT_TRUE(ProjectDepthRegionToView(depth, mask, depth_camera, color_camera, o, &region).ok());
  EXPECT_EQ(region.mask.data, mask.data);
  EXPECT_EQ(region.pixel_count, 40 * 30);
  EXPECT_EQ(region.x_begin, 150);
  EXPECT_EQ(region.y_end, 140);
  // A colour camera 10 cm to the right (x) sees the square shifted left by fx * 0.1 / 0.5.
  color_camera.world_from_camera.translation() = Eigen::Vector3d(0.1, 0, 0);
  ASSERT_TRUE(ProjectDepthRegionToView(depth, mask, depth_camera, color_camera, o, &region).ok());
  const int shift = static_cast<int>(std::lround(depth_camera.fx * 0.1 / 0.5));
  EXPECT_EQ(region.x_begin, 150 - shift);
  EXPECT_EQ(region.pixel_count, 40 * 30);
}

TEST(RegionProjection, AnObjectInFrontHidesTheHand) {
  Camera depth_camera;
  Camera color_camera = depth_camera;
  color_camera.kind = CameraKind::kColor;
  DepthImage depth(320, 240, 0.0f);
  Image<uint8_t> mask(320, 240, 0);
  for (int y = 100; y < 140; ++y)
    for (int x = 140; x < 180; ++x) {
      const bool occluder = x < 150;  // 10 cm nearer, on the left of the hand
      depth.at(x, y) = occluder ? 0.4f : 0.5f;
      mask.at(x, y) = !occluder;
    }
  // Seen from 10 cm to the left, the occluder moves right relative to the hand, over it.
  color_camera.world_from_camera.translation() = Eigen::Vector3d(-0.1, 0, 0);
  RegionProjectionOptions o;
  ColorRegion region;
  ASSERT_TRUE(ProjectDepthRegionToView(depth, mask, depth_camera, color_camera, o, &region).ok());
  // The occluder's right edge lands at 150 + fx * 0.1 / 0.4 = 206; the hand starts at
  // 140 + 10 + fx * 0.1 / 0.5 = 195: columns 196-205 are hidden.
  EXPECT_GT(region.pixel_count, 0);
  for (int y = 105; y < 135; ++y)
    for (int x = 197; x < 205; ++x) EXPECT_EQ(region.mask.at(x, y), 0) << x << "," << y;
  EXPECT_EQ(region.mask.at(220, 120), 1);
}

TEST(RegionProjection, MalformedInputGivesAClearStatus) {
  Camera depth_camera;
  Camera color_camera = depth_camera;
  color_camera.kind = CameraKind::kColor;
  ColorRegion region;
  Status s = ProjectDepthRegionToView(DepthImage(160, 120), Image<uint8_t>(160, 120), depth_camera, color_camera,
                                      RegionProjectionOptions(), &region);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("depth image is 160x120, camera depth 320x240"), std::string::npos) << s.message();
  s = ProjectDepthRegionToView(DepthImage(320, 240), Image<uint8_t>(10, 10), depth_camera, color_camera,
                               RegionProjectionOptions(), &region);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("hand mask is 10x10"), std::string::npos) << s.message();
  color_camera.fx = std::numeric_limits<double>::quiet_NaN();
  s = ProjectDepthRegionToView(DepthImage(320, 240), Image<uint8_t>(320, 240), depth_camera, color_camera,
                               RegionProjectionOptions(), &region);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("fx"), std::string::npos) << s.message();
  RegionProjectionOptions o;
  o.splat_scale = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(ProjectDepthRegionToView(DepthImage(320, 240), Image<uint8_t>(320, 240), depth_camera, depth_camera,
                                        o, &region)
                   .ok());
}

}  // namespace
}  // namespace gausshand
