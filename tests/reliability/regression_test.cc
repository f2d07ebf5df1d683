// Regression tests for defects found by the fuzzers and the reliability tests
// (docs/reliability.md, "Findings"). Each test names the defect it pins down; the raw
// crash inputs are also kept in tests/fuzz/corpus/<loader>/ and replayed by
// reliability_replay_<loader>.
#include <gtest/gtest.h>

#include <climits>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gausshand/core/file_util.h"
#include "gausshand/forest/forest.h"
#include "gausshand/gestures/dollar.h"
#include "gausshand/io/gltf_export.h"
#include "gausshand/mesh/hand_mesh.h"
#include "support/test_paths.h"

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
  const std::string dir = testing_support::BinaryDir() + "/reliability_regression";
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
  EXPECT_TRUE(
      LoadHandMesh(DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight), &mesh)
          .ok());
}

// Finding 3 (fuzz_gltf_animation, CI run of 2026-12-18): ReadGltfHandAnimation read
// optional fields with nlohmann::json::value() and get<>(), which throw on a wrong type
// ({"asset": 84} aborted the process with an uncaught type_error), and indexed top-level
// arrays (materials, skins, meshes) without a range check. Every field is now type-checked
// and every index range-checked; each case below is an error naming the file and the field.
TEST(Regression, GltfAnimationWrongTypesAreErrors) {
  const std::string dir = testing_support::BinaryDir() + "/reliability_regression";
  ASSERT_TRUE(CreateDirectories(dir).ok());
  std::string text;
  ASSERT_TRUE(ReadFile(testing_support::SourceDir() +
                           "/tests/fuzz/corpus/gltf_animation/exported_skeleton.gltf",
                       &text)
                  .ok());
  const nlohmann::json good = nlohmann::json::parse(text);
  GltfHandAnimation animation;
  ASSERT_TRUE(WriteFileAtomically(dir + "/good.gltf", good.dump()).ok());
  ASSERT_TRUE(ReadGltfHandAnimation(dir + "/good.gltf", &animation).ok());
  ASSERT_FALSE(animation.times_s.empty());

  struct Case {
    const char* name;
    std::function<void(nlohmann::json*)> mutate;
    const char* field;
  };
  const std::vector<Case> cases = {
      {"asset_number", [](nlohmann::json* d) { (*d)["asset"] = 84; }, "asset"},
      {"version_number", [](nlohmann::json* d) { (*d)["asset"]["version"] = 2; }, "asset.version"},
      {"name_number", [](nlohmann::json* d) { (*d)["nodes"][0]["name"] = 7; }, "nodes[0].name"},
      {"children_object", [](nlohmann::json* d) { (*d)["nodes"][0]["children"] = {{"a", 1}}; },
       "nodes[0].children"},
      {"children_huge", [](nlohmann::json* d) { (*d)["nodes"][0]["children"] = {1ull << 40}; },
       "nodes[0].children"},
      {"translation_string",
       [](nlohmann::json* d) { (*d)["nodes"][1]["translation"] = {"x", 0, 0}; },
       "nodes[1].translation"},
      {"channel_node_string",
       [](nlohmann::json* d) { (*d)["animations"][0]["channels"][0]["target"]["node"] = "1"; },
       "animations[0].channels[0].target.node"},
      {"channel_path_number",
       [](nlohmann::json* d) { (*d)["animations"][0]["channels"][0]["target"]["path"] = 3; },
       "animations[0].channels[0].target.path"},
      {"sampler_huge",
       [](nlohmann::json* d) { (*d)["animations"][0]["channels"][0]["sampler"] = 1ull << 33; },
       "animations[0].channels[0].sampler"},
      {"interpolation_array",
       [](nlohmann::json* d) { (*d)["animations"][0]["samplers"][0]["interpolation"] = {1}; },
       "animations[0].samplers[0].interpolation"},
      {"accessor_count_huge",
       [](nlohmann::json* d) { (*d)["accessors"][0]["count"] = 1ull << 40; }, "accessors[0].count"},
      {"component_type_string",
       [](nlohmann::json* d) { (*d)["accessors"][0]["componentType"] = "float"; },
       "accessors[0].componentType"},
      {"normalized_number", [](nlohmann::json* d) { (*d)["accessors"][0]["normalized"] = 1; },
       "accessors[0].normalized"},
      {"view_stride_tiny", [](nlohmann::json* d) { (*d)["bufferViews"][0]["byteStride"] = 1; },
       "bufferViews[0].byteStride"},
      {"mesh_index_huge",
       [](nlohmann::json* d) {
         (*d)["nodes"][0]["mesh"] = 99;
         (*d)["nodes"][0]["skin"] = 0;
       },
       "nodes[0].mesh"},
  };
  for (const Case& c : cases) {
    nlohmann::json doc = good;
    c.mutate(&doc);
    const std::string path = dir + "/" + c.name + ".gltf";
    ASSERT_TRUE(WriteFileAtomically(path, doc.dump()).ok());
    const Status s = ReadGltfHandAnimation(path, &animation);
    EXPECT_FALSE(s.ok()) << c.name;
    EXPECT_NE(s.message().find(std::string(c.name) + ".gltf: " + c.field), std::string::npos)
        << c.name << ": " << s.message();
  }
}

// Finding 4 (fuzz_hand_mesh, CI run of 2026-12-18): LoadHandMesh aborted on a mesh index
// past the end of "meshes" (std::vector::at threw out of the loader), and its buffer-view
// bounds check added file-given 64-bit offsets, which can wrap around. Both are errors now.
TEST(Regression, HandMeshBadIndicesAndHugeOffsetsAreErrors) {
  const std::string dir = testing_support::BinaryDir() + "/reliability_regression";
  ASSERT_TRUE(CreateDirectories(dir).ok());
  std::string glb;
  ASSERT_TRUE(
      ReadFile(DefaultHandMeshPath(testing_support::ModelsDir(), Handedness::kRight), &glb).ok());
  uint32_t json_length = 0;
  std::memcpy(&json_length, glb.data() + 12, 4);
  const nlohmann::json good = nlohmann::json::parse(glb.substr(20, json_length));
  const std::string bin_chunk = glb.substr(20 + json_length);  // header and data of BIN
  auto write_glb = [&](const nlohmann::json& doc, const std::string& path) {
    std::string text = doc.dump();
    while (text.size() % 4 != 0) text += ' ';
    auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    const uint32_t total = static_cast<uint32_t>(20 + text.size() + bin_chunk.size());
    return WriteFileAtomically(path, "glTF" + u32(2) + u32(total) +
                                         u32(static_cast<uint32_t>(text.size())) + "JSON" + text +
                                         bin_chunk);
  };
  HandMesh mesh;
  ASSERT_TRUE(write_glb(good, dir + "/mesh_good.glb").ok());
  ASSERT_TRUE(LoadHandMesh(dir + "/mesh_good.glb", &mesh).ok());

  int mesh_node = -1;
  for (size_t i = 0; i < good["nodes"].size(); ++i)
    if (good["nodes"][i].contains("mesh")) mesh_node = static_cast<int>(i);
  ASSERT_GE(mesh_node, 0);
  nlohmann::json doc = good;
  doc["nodes"][mesh_node]["mesh"] = 99;
  ASSERT_TRUE(write_glb(doc, dir + "/mesh_index.glb").ok());
  Status s = LoadHandMesh(dir + "/mesh_index.glb", &mesh);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("mesh_index.glb: nodes[" + std::to_string(mesh_node) +
                             "].mesh 99 out of range (1 meshes)"),
            std::string::npos)
      << s.message();

  doc = good;
  doc["bufferViews"][0]["byteOffset"] = 18446744073709551000ull;  // wraps when added
  ASSERT_TRUE(write_glb(doc, dir + "/mesh_offset.glb").ok());
  s = LoadHandMesh(dir + "/mesh_offset.glb", &mesh);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("mesh_offset.glb: bufferViews[0].byteOffset: must be a non-negative "
                             "integer below 2^31"),
            std::string::npos)
      << s.message();
  // In range as a number, past the end of the buffer as bytes: named after tinygltf read it.
  doc = good;
  doc["bufferViews"][0]["byteOffset"] = 2147483000;
  ASSERT_TRUE(write_glb(doc, dir + "/mesh_offset_far.glb").ok());
  s = LoadHandMesh(dir + "/mesh_offset_far.glb", &mesh);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("mesh_offset_far.glb: bufferViews[0]: bytes 2147483000.."),
            std::string::npos)
      << s.message();
}

// Finding 7 (fuzz_dollar_templates, CI run of 2026-12-18): a $1 template with finite
// coordinates near the double range normalized to NaN, so every distance was NaN, no
// template won and Recognize indexed templates_[-1]. Now such a template is rejected, a
// candidate like it matches nothing, and a NaN distance can never be indexed.
TEST(Regression, DollarOverflowingStrokesMatchNothing) {
  DollarRecognizer recognizer;
  const Stroke huge = {{1e308, 0}, {-1e308, 1e308}, {0, -1e308}};
  EXPECT_FALSE(recognizer.AddTemplate("huge", huge).ok());
  ASSERT_TRUE(recognizer.AddTemplate("square", {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}}).ok());
  const DollarResult result = recognizer.Recognize(huge);
  EXPECT_EQ(result.template_index, -1);
  EXPECT_TRUE(result.name.empty());
  EXPECT_EQ(recognizer.Recognize({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}}).name, "square");
}

}  // namespace
}  // namespace gausshand
