// Regression tests for defects found by the fuzzers and the reliability tests
// (docs/reliability.md, "Findings"). Each test names the defect it pins down; the raw
// crash inputs are also kept in tests/fuzz/corpus/<loader>/ and replayed by
// reliability_replay_<loader>.
#include <climits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "gausshand/core/file_util.h"
#include "gausshand/forest/forest.h"
#include "gausshand/io/hand_mesh.h"

namespace gausshand {
namespace {

ForestTree ThreeNodeTree() {
  ForestTree t;
  t.nodes.resize(3);
  t.nodes[0].left = 1;
  t.nodes[1].leaf = 0;
  t.nodes[2].leaf = 0;
  t.leaves.assign(kNumParts, 1.0f / kNumParts);
  return t;
}

// Finding 1 (fuzz_forest): a split whose child index is INT_MAX overflowed `left + 1` in
// RandomForest::Validate (signed overflow, UB); in an optimized build the range check
// could pass and Classify would then read far outside the node array.
TEST(Regression, ForestChildIndexNearIntMaxIsRejected) {
  for (int32_t left : {INT_MAX, INT_MAX - 1, 2, 3, -5}) {
    ForestTree t = ThreeNodeTree();
    t.nodes[0].left = left;
    const RandomForest forest({t}, ForestMetadata());
    const Status s = forest.Validate();
    EXPECT_FALSE(s.ok()) << "left = " << left;
    EXPECT_NE(s.message().find("node 0"), std::string::npos) << s.message();
    RandomForest parsed;
    EXPECT_FALSE(RandomForest::Parse(forest.Serialize(), "x.forest", &parsed).ok()) << left;
  }
  const RandomForest good({ThreeNodeTree()}, ForestMetadata());
  EXPECT_TRUE(good.Validate().ok());
}

// Finding 2 (reliability_bad_input_test): LoadHandMesh crashed (stack overflow in
// tinygltf's recursive JSON-to-Value conversion) on a glTF whose JSON is nested ~100,000
// levels deep, in a .gltf file or in the JSON chunk of a .glb. Now an error.
TEST(Regression, DeeplyNestedGltfIsAnError) {
  const std::string dir = std::string(GAUSSHAND_BINARY_DIR) + "/reliability_regression";
  ASSERT_TRUE(CreateDirectories(dir).ok());
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string json = "{\"asset\": {\"version\": \"2.0\"}, \"extras\": " + deep + "}";
  ASSERT_TRUE(WriteFileAtomically(dir + "/deep.gltf", json).ok());
  HandMesh mesh;
  Status s = LoadHandMesh(dir + "/deep.gltf", &mesh);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("deep.gltf: JSON nested deeper"), std::string::npos) << s.message();
  // The same JSON as the chunk of a GLB container.
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  std::string padded = json;
  while (padded.size() % 4 != 0) padded += ' ';
  const std::string glb = "glTF" + u32(2) + u32(static_cast<uint32_t>(20 + padded.size())) +
                          u32(static_cast<uint32_t>(padded.size())) + "JSON" + padded;
  ASSERT_TRUE(WriteFileAtomically(dir + "/deep.glb", glb).ok());
  s = LoadHandMesh(dir + "/deep.glb", &mesh);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("deep.glb: JSON nested deeper"), std::string::npos) << s.message();
  // Ordinary nesting still loads (the shipped mesh).
  EXPECT_TRUE(LoadHandMesh(DefaultHandMeshPath(GAUSSHAND_MODELS_DIR, Handedness::kRight), &mesh).ok());
}

}  // namespace
}  // namespace gausshand
