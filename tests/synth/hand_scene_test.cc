#include "gausshand/synth/hand_scene.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "gausshand/core/parts.h"
#include "gausshand/synth/motion.h"
#include "support/test_paths.h"
#include "synth/hand_mesh_fixture.h"

namespace gausshand {
namespace {

class HandSceneTest : public HandMeshTest {};

TEST_F(HandSceneTest, ZeroDofsReproduceTheRestMesh) {
  HandSceneOptions o;
  o.forearm = false;
  HandScene scene;
  ASSERT_TRUE(HandScene::Create(mesh_, o, &scene).ok());
  PosedScene posed;
  scene.Pose(Dofs::Zero(), true, &posed);
  ASSERT_EQ(posed.vertices.size(), mesh_.positions.size());
  double worst = 0;
  for (size_t i = 0; i < mesh_.positions.size(); ++i)
    worst = std::max(worst, static_cast<double>((posed.vertices[i] - mesh_.positions[i]).norm()));
  EXPECT_LT(worst, 1e-6);
  for (size_t i = 0; i < mesh_.normals.size(); ++i)
    EXPECT_GT(posed.normals[i].dot(mesh_.normals[i].normalized()), 0.999f);
}

TEST_F(HandSceneTest, LeftHandIsTheMirrorImage) {
  HandSceneOptions o;
  o.forearm = false;
  o.handedness = Handedness::kLeft;
  HandScene left;
  ASSERT_TRUE(HandScene::Create(mesh_, o, &left).ok());
  EXPECT_EQ(left.skeleton().handedness(), Handedness::kLeft);
  Dofs d = Dofs::Zero();
  d[10] = 0.7;  // index MCP flexion
  d[11] = 0.2;  // index abduction
  o.handedness = Handedness::kRight;
  HandScene right;
  ASSERT_TRUE(HandScene::Create(mesh_, o, &right).ok());
  PosedScene pl, pr;
  left.Pose(d, false, &pl);
  right.Pose(d, false, &pr);
  for (size_t i = 0; i < pl.vertices.size(); ++i) {
    EXPECT_NEAR(pl.vertices[i].x(), -pr.vertices[i].x(), 1e-5);
    EXPECT_NEAR(pl.vertices[i].y(), pr.vertices[i].y(), 1e-5);
    EXPECT_NEAR(pl.vertices[i].z(), pr.vertices[i].z(), 1e-5);
  }
  for (int j = 0; j < kNumJoints; ++j)
    EXPECT_NEAR(pl.joints.positions[j].x(), -pr.joints.positions[j].x(), 1e-9);
}

TEST_F(HandSceneTest, ScalesMoveJointsAndMeshTogether) {
  HandSceneOptions o;
  o.forearm = false;
  o.hand_scale = 1.2;
  o.finger_scales = {1.0, 1.3, 1.0, 1.0, 1.0};
  HandScene scene;
  ASSERT_TRUE(HandScene::Create(mesh_, o, &scene).ok());
  const Skeleton base(DefaultRightHandDefinition());
  const HandJoints j0 = ComputeJoints(base, Dofs::Zero());
  PosedScene posed;
  scene.Pose(Dofs::Zero(), false, &posed);
  // Palm joints scale uniformly, the index tip moves by the extra finger factor.
  EXPECT_NEAR((posed.joints.positions[kMiddleTip] - 1.2 * j0.positions[kMiddleTip]).norm(), 0.0, 1e-9);
  const double index_phalanges0 = (j0.positions[kIndexTip] - j0.positions[kIndexProximal]).norm();
  const double index_phalanges = (posed.joints.positions[kIndexTip] - posed.joints.positions[kIndexProximal]).norm();
  EXPECT_NEAR(index_phalanges / index_phalanges0, 1.2 * 1.3, 1e-6);
  // The mesh follows: the vertex farthest along -z (a fingertip) is ~ scaled.
  float min_z0 = 0, min_z = 0;
  for (const auto& p : mesh_.positions) min_z0 = std::min(min_z0, p.z());
  for (int i = 0; i < scene.num_hand_vertices(); ++i) min_z = std::min(min_z, posed.vertices[i].z());
  EXPECT_GT(min_z / min_z0, 1.2);
  EXPECT_LT(min_z / min_z0, 1.2 * 1.3 + 0.01);
}

TEST_F(HandSceneTest, LabelsAreValidPartsAndJointsLandOnTheHand) {
  HandSceneOptions o;
  o.clutter.wall = true;
  o.clutter.table = true;
  o.clutter.object = true;
  HandScene scene;
  ASSERT_TRUE(HandScene::Create(mesh_, o, &scene).ok());
  MotionOptions mo;
  mo.motion = "random";
  mo.seed = 3;
  MotionGenerator motion;
  ASSERT_TRUE(MotionGenerator::Create(scene.skeleton(), mo, &motion).ok());
  const Camera camera;
  PosedScene posed;
  RenderBuffers buffers;
  int on_hand = 0, visible = 0;
  std::array<int, kNumParts> seen{};
  for (int frame = 0; frame < 60; frame += 6) {
    scene.Pose(motion.Sample(frame).dofs, false, &posed);
    scene.Render(camera, posed, nullptr, &buffers);
    const RasterTarget& r = buffers.raster;
    for (size_t i = 0; i < r.labels.data.size(); ++i) {
      ASSERT_LT(r.labels.data[i], kNumParts);
      ++seen[r.labels.data[i]];
    }
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Vector3d p = posed.joints.positions[j];
      const Eigen::Vector2d uv = camera.Project(p);
      const int x = static_cast<int>(std::lround(uv.x())), y = static_cast<int>(std::lround(uv.y()));
      if (!r.depth.Contains(x, y)) continue;
      // Visible: the surface at that pixel lies within 2.5 cm of the joint (joints are inside).
      if (std::abs(r.depth.at(x, y) - p.z()) > 0.025) continue;
      ++visible;
      int best = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (r.labels.Contains(x + dx, y + dy)) best = std::max<int>(best, r.labels.at(x + dx, y + dy) >= kPartPalm);
      on_hand += best;
    }
  }
  EXPECT_GT(visible, 100);
  EXPECT_GT(on_hand, 0.95 * visible);
  for (int p = 0; p < kNumParts; ++p) EXPECT_GT(seen[p], 0) << PartNames()[p];
}

TEST_F(HandSceneTest, ColourViewIsShadedSkinOverTexture) {
  HandScene scene;
  ASSERT_TRUE(HandScene::Create(mesh_, HandSceneOptions(), &scene).ok());
  MotionOptions mo;
  mo.motion = "adbadd";
  MotionGenerator motion;
  ASSERT_TRUE(MotionGenerator::Create(scene.skeleton(), mo, &motion).ok());
  PosedScene posed;
  scene.Pose(motion.Sample(0).dofs, true, &posed);
  Camera camera;
  ColorImage image;
  scene.RenderColor(camera, posed, &image);
  RenderBuffers buffers;
  scene.Render(camera, posed, nullptr, &buffers);
  int skin = 0, hand = 0;
  for (size_t i = 0; i < image.data.size(); ++i) {
    if (buffers.raster.labels.data[i] < kPartPalm) continue;
    ++hand;
    const Rgb& c = image.data[i];
    skin += (c.r > c.g && c.g > c.b) ? 1 : 0;
  }
  EXPECT_GT(hand, 1000);
  EXPECT_GT(skin, 0.95 * hand);
}

TEST_F(HandSceneTest, RejectsBadOptionsAndMeshes) {
  HandSceneOptions o;
  o.hand_scale = 0.0;
  HandScene scene;
  Status s = HandScene::Create(mesh_, o, &scene);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("hand_scale"), std::string::npos);
  HandMesh broken = mesh_;
  broken.weights.pop_back();
  EXPECT_FALSE(HandScene::Create(broken, HandSceneOptions(), &scene).ok());
  ClutterOptions c;
  EXPECT_TRUE(ParseClutter("wall,object", &c).ok());
  EXPECT_TRUE(c.wall && c.object && !c.table);
  EXPECT_FALSE(ParseClutter("sofa", &c).ok());
  EXPECT_TRUE(ParseClutter("near-box,cup,head", &c).ok());
  EXPECT_TRUE(c.near_box && c.cup && c.head && !c.wall && !c.table && !c.object);
  EXPECT_TRUE(ParseClutter("all", &c).ok());
  EXPECT_TRUE(c.wall && c.table && c.object && !c.near_box && !c.cup && !c.head);
  EXPECT_FALSE(ParseClutter("near-box,sofa", &c).ok());
}

// The clutter kinds for hand finding (docs/hand_finding.md): where each lands in the image
// and at which depth, all labelled background; without the hand only clutter is drawn.
TEST_F(HandSceneTest, NearBoxCupAndHeadLandWhereDocumentedAsBackground) {
  const Camera camera;  // 320x240, Dexter 1 intrinsics
  MotionOptions mo;
  mo.motion = "random";
  mo.seed = 7;
  for (int kind = 0; kind < 3; ++kind) {
    HandSceneOptions o;
    o.clutter.near_box = kind == 0;
    o.clutter.cup = kind == 1;
    o.clutter.head = kind == 2;
    o.seed = 11;
    HandScene scene, clutter_only;
    ASSERT_TRUE(HandScene::Create(mesh_, o, &scene).ok());
    o.draw_hand = false;
    o.forearm = false;
    ASSERT_TRUE(HandScene::Create(mesh_, o, &clutter_only).ok());
    MotionGenerator motion;
    ASSERT_TRUE(MotionGenerator::Create(scene.skeleton(), mo, &motion).ok());
    PosedScene posed;
    RenderBuffers with_hand, without_hand;
    scene.Pose(motion.Sample(0).dofs, false, &posed);
    scene.Render(camera, posed, nullptr, &with_hand);
    clutter_only.Pose(motion.Sample(0).dofs, false, &posed);
    clutter_only.Render(camera, posed, nullptr, &without_hand);
    int clutter = 0, hand = 0, border = 0;
    double x_sum = 0, y_sum = 0, z_min = 1e9, hand_z_min = 1e9;
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        const float z = without_hand.raster.depth.at(x, y);
        const int label = without_hand.raster.labels.at(x, y);
        ASSERT_EQ(label, kPartBackground) << "kind " << kind;  // no hand drawn
        if (with_hand.raster.labels.at(x, y) >= kPartPalm) {
          ++hand;
          hand_z_min = std::min(hand_z_min, static_cast<double>(with_hand.raster.depth.at(x, y)));
        }
        if (!(z > 0)) continue;
        ++clutter;
        x_sum += x;
        y_sum += y;
        z_min = std::min(z_min, static_cast<double>(z));
        border += x == camera.width - 1 || y == camera.height - 1;
      }
    ASSERT_GT(clutter, 500) << "kind " << kind;
    ASSERT_GT(hand, 500);
    const double mx = x_sum / clutter, my = y_sum / clutter;
    if (kind == 0) {  // bottom-right corner, cut by the image border, 0.30-0.34 m
      EXPECT_GT(mx, 0.75 * camera.width);
      EXPECT_GT(my, 0.7 * camera.height);
      EXPECT_GT(border, 20);
      EXPECT_GE(z_min, 0.295);
      EXPECT_LE(z_min, 0.345);
    } else if (kind == 1) {  // middle-lower part, nearer than the hand
      EXPECT_GT(my, 0.6 * camera.height);
      EXPECT_NEAR(mx, 0.5 * camera.width, 0.2 * camera.width);
      EXPECT_LT(z_min, hand_z_min);
    } else {  // head and torso: behind the hand
      EXPECT_GT(z_min, hand_z_min + 0.15);
    }
  }
}

}  // namespace
}  // namespace gausshand
