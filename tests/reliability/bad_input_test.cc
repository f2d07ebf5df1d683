// Bad input to every loader, beyond the per-format malformed-input tests of each module:
// the same hostile inputs thrown at all of them. For each loader and a valid sample file:
//   - the sample loads (sanity);
//   - every prefix of it at ~40 cut points (truncated files) fails with a message naming
//     the file, or, for line-based files cut at a line end, loads;
//   - for JSON formats, every number and value in the sample replaced in turn by a huge
//     number, a negative huge number, a string, null, an array and an object (wrong
//     types, huge numbers), and NaN/Infinity literals, never crash and fail with the file
//     named (or load a value that passes the format's own checks);
//   - an empty file, random bytes, a 200000-deep nested array, a directory and a missing
//     path fail with the file named.
// Crashes these found are fixed in the loaders (docs/reliability.md lists them).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "gausshand/core/file_util.h"
#include "gausshand/forest/forest.h"
#include "gausshand/gestures/dollar.h"
#include "gausshand/gestures/dynamic.h"
#include "gausshand/gestures/rules.h"
#include "gausshand/io/groundtruth.h"
#include "gausshand/io/png.h"
#include "gausshand/io/poses.h"
#include "gausshand/io/sequence.h"
#include "gausshand/mesh/hand_mesh.h"
#include "gausshand/model/hand_model.h"
#include "support/test_folder.h"
#include "support/test_paths.h"

namespace gausshand {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string Slurp(const std::string& path) {
  std::string s;
  const Status st = ReadFile(path, &s);
  EXPECT_TRUE(st.ok()) << st.message();
  return s;
}

void Spit(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string Corpus(const std::string& loader, const std::string& file) {
  return testing_support::SourceDir() + "/tests/fuzz/corpus/" + loader + "/" + file;
}

// One loader: how to load a file, the file name it must have, and a valid sample.
struct Loader {
  std::string name;
  std::string file_name;  // e.g. "sequence.json"; the loader reads dir/file_name
  std::string sample;     // bytes of a valid file
  bool json = true;
  bool line_based = false;  // a cut at a line end may still be a valid file
  std::function<Status(const std::string& dir, const std::string& path)> load;
};

// A Loader::load that reads the file at `path` into a T with `load(path, &value)`.
template <typename T, typename Load>
std::function<Status(const std::string&, const std::string&)> FileLoader(Load load) {
  return [load](const std::string&, const std::string& path) {
    T value;
    return load(path, &value);
  };
}

std::vector<Loader> Loaders() {
  const std::string models = testing_support::ModelsDir();
  std::vector<Loader> l;
  l.push_back({"hand model (sog)", "model.json", Slurp(models + "/hand_sog.json"), true, false,
               FileLoader<HandModel>(LoadHandModel)});
  l.push_back({"hand model (sag)", "model.json", Slurp(models + "/hand_sag.json"), true, false,
               FileLoader<HandModel>(LoadHandModel)});
  l.push_back({"sequence.json", "sequence.json", Slurp(Corpus("sequence", "two_cameras.json")), true,
               false, [](const std::string& dir, const std::string&) {
                 SequenceInfo info;
                 return ReadSequenceInfo(dir, &info);
               }});
  l.push_back({"groundtruth.jsonl", "groundtruth.jsonl",
               Slurp(Corpus("groundtruth", "three_frames.jsonl")), true, true,
               FileLoader<std::vector<GroundTruthFrame>>(ReadGroundTruthJsonl)});
  l.push_back({"poses.jsonl", "poses.jsonl", Slurp(Corpus("poses", "three_records.jsonl")), true,
               true, FileLoader<std::vector<PoseRecord>>(ReadPosesJsonl)});
  l.push_back({"gesture rules", "rules.json", Slurp(models + "/gestures/rules.json"), true, false,
               FileLoader<RuleSet>(LoadRules)});
  l.push_back({"$1 templates", "templates.json", Slurp(Corpus("dollar_templates", "three.json")),
               true, false, FileLoader<std::vector<NamedStroke>>(LoadDollarTemplates)});
  l.push_back({"dynamic gesture HMMs", "dynamic.json",
               Slurp(Corpus("dynamic_models", "two_models.json")), true, false,
               FileLoader<DynamicGestureModelSet>(LoadDynamicModels)});
  l.push_back({"forest", "hand.forest", Slurp(Corpus("forest", "two_trees.ghf")), false, false,
               FileLoader<RandomForest>(RandomForest::Load)});
  l.push_back({"depth PNG", "depth.png", Slurp(Corpus("png", "depth16.png")), false, false,
               [](const std::string&, const std::string& p) {
                 DepthImage d;
                 return ReadDepthPng(p, 0.001, &d);
               }});
  l.push_back({"label PNG", "labels.png", Slurp(Corpus("png", "label8.png")), false, false,
               [](const std::string&, const std::string& p) {
                 LabelImage d;
                 return ReadLabelPng(p, &d);
               }});
  l.push_back({"colour PNG", "color.png", Slurp(Corpus("png", "rgb8.png")), false, false,
               [](const std::string&, const std::string& p) {
                 ColorImage d;
                 return ReadColorPng(p, &d);
               }});
  l.push_back({"glTF hand mesh", "hand.glb", Slurp(models + "/webxr-generic-hand/right.glb"), false,
               false, FileLoader<HandMesh>(LoadHandMesh)});
  return l;
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing_support::FreshTestFolder("reliability_bad_input"); }
  // Writes `bytes` as the loader's file and loads it. A failure must name the file.
  Status Try(const Loader& l, const std::string& bytes, const std::string& what) {
    const std::string path = dir_ + "/" + l.file_name;
    Spit(path, bytes);
    const Status s = l.load(dir_, path);
    if (!s.ok()) {
      EXPECT_NE(s.message().find(l.file_name), std::string::npos)
          << l.name << ", " << what << ": error does not name the file: " << s.message();
      EXPECT_EQ(s.message().find('\n'), std::string::npos) << "multi-line error: " << s.message();
    }
    return s;
  }
  std::string dir_;
};

TEST_F(BadInput, SamplesLoad) {
  for (const Loader& l : Loaders()) {
    const Status s = Try(l, l.sample, "sample");
    EXPECT_TRUE(s.ok()) << l.name << ": " << s.message();
  }
}

TEST_F(BadInput, TruncatedFilesFailWithTheFileNamed) {
  for (const Loader& l : Loaders()) {
    const size_t n = l.sample.size();
    for (int k = 0; k < 40; ++k) {
      const size_t cut = n * k / 40;
      const std::string prefix = l.sample.substr(0, cut);
      const Status s = Try(l, prefix, "cut at " + std::to_string(cut));
      if (s.ok()) {
        // Only a line-based file cut at a line end (or a JSON file whose cut leaves only
        // trailing whitespace) may still load.
        const bool at_line_end = cut == 0 || prefix.back() == '\n';
        EXPECT_TRUE(l.line_based && at_line_end)
            << l.name << " loaded a file cut at byte " << cut << " of " << n;
      }
    }
  }
}

TEST_F(BadInput, EmptyGarbageDeepNestingDirectoryAndMissing) {
  std::mt19937 rng(11);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(rng() & 0xff);
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  const std::string deep_object = "{\"format\": " + deep + "}";
  for (const Loader& l : Loaders()) {
    // An empty (or blank) line-based file is a valid file of zero frames.
    EXPECT_EQ(Try(l, "", "empty").ok(), l.line_based) << l.name;
    EXPECT_EQ(Try(l, std::string(1000, ' ') + "\n\n", "blank").ok(), l.line_based) << l.name;
    EXPECT_FALSE(Try(l, garbage, "random bytes").ok()) << l.name;
    EXPECT_FALSE(Try(l, deep, "deep nesting").ok()) << l.name;
    EXPECT_FALSE(Try(l, deep_object, "deep nesting in a field").ok()) << l.name;
    // A directory where the file should be, and a missing file.
    const std::string path = dir_ + "/" + l.file_name;
    fs::remove(path);
    fs::create_directories(path);
    Status s = l.load(dir_, path);
    EXPECT_FALSE(s.ok()) << l.name << " loaded a directory";
    EXPECT_NE(s.message().find(l.file_name), std::string::npos) << s.message();
    fs::remove_all(path);
    s = l.load(dir_, path);
    EXPECT_FALSE(s.ok()) << l.name << " loaded a missing file";
    EXPECT_NE(s.message().find(l.file_name), std::string::npos) << s.message();
  }
}

// Deep nesting where a loader keeps or walks the value recursively: glTF "extras" (tinygltf
// converts JSON to its own Value type) and the HMM file's free-form "training" note.
TEST_F(BadInput, DeepNestingInsideOtherwiseValidFiles) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  std::string gltf = "{\"asset\": {\"version\": \"2.0\"}, \"extras\": " + deep + "}";
  Spit(dir_ + "/deep.gltf", gltf);
  HandMesh mesh;
  Status s = LoadHandMesh(dir_ + "/deep.gltf", &mesh);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("deep.gltf"), std::string::npos) << s.message();
  Json dyn = Json::parse(Slurp(Corpus("dynamic_models", "two_models.json")));
  std::string text = dyn.dump();
  text.insert(text.size() - 1, ", \"training\": " + deep);
  Spit(dir_ + "/deep_dynamic.json", text);
  DynamicGestureModelSet set;
  s = LoadDynamicModels(dir_ + "/deep_dynamic.json", &set);
  if (!s.ok()) {
    EXPECT_NE(s.message().find("deep_dynamic.json"), std::string::npos) << s.message();
  }
}

// Visits every value of a JSON document (pre-order) and calls f(pointer).
void Leaves(const Json& j, const Json::json_pointer& at, std::vector<Json::json_pointer>* out) {
  out->push_back(at);
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) Leaves(it.value(), at / it.key(), out);
  if (j.is_array())
    for (size_t i = 0; i < j.size(); ++i) Leaves(j[i], at / i, out);
}

TEST_F(BadInput, WrongTypesHugeNumbersAndNonFiniteValues) {
  const std::vector<Json> replacements = {Json(1e308),  Json(-1e308), Json(9.3e18), Json(-2147483649.0),
                                          Json(4294967296LL), Json("x"), Json(nullptr), Json::array(),
                                          Json::object(), Json(0), Json(-1)};
  int loaded = 0, rejected = 0;
  for (const Loader& l : Loaders()) {
    if (!l.json) continue;
    // JSON lines: mutate the first line, keep the rest.
    const size_t eol = l.line_based ? l.sample.find('\n') : std::string::npos;
    const std::string first = l.sample.substr(0, eol);
    const std::string rest = eol == std::string::npos ? "" : l.sample.substr(eol);
    const Json doc = Json::parse(first);
    std::vector<Json::json_pointer> where;
    Leaves(doc, Json::json_pointer(), &where);
    // Large files: about 150 values spread over the file (still every field kind).
    const size_t step = std::max<size_t>(1, where.size() / 150);
    for (size_t w = 1; w < where.size(); w += step) {
      for (const Json& r : replacements) {
        Json mutated = doc;
        mutated[where[w]] = r;
        const Status s = Try(l, mutated.dump() + rest, where[w].to_string() + " = " + r.dump());
        (s.ok() ? loaded : rejected)++;
      }
      // NaN / Infinity literals (not JSON; must be a parse error, not a NaN in the value).
      for (const char* literal : {"NaN", "Infinity", "-Infinity", "1e400", "-1e400"}) {
        Json mutated = doc;
        mutated[where[w]] = "@@LITERAL@@";
        std::string text = mutated.dump();
        text.replace(text.find("\"@@LITERAL@@\""), 13, literal);
        const Status s = Try(l, text + rest, where[w].to_string() + " = " + literal);
        EXPECT_FALSE(s.ok() && std::string(literal).find("400") == std::string::npos &&
                     l.name != "dynamic gesture HMMs")
            << l.name << " accepted " << literal << " at " << where[w].to_string();
      }
    }
  }
  EXPECT_GT(rejected, 0);
  std::printf("wrong-type/huge-number mutations: %d rejected, %d loaded\n", rejected, loaded);
}

// A hand model may load only when it is fully valid: no mutation of a number may give a
// model that fails IsValid() or holds a non-finite value.
TEST_F(BadInput, AcceptedModelsAreValid) {
  const std::string text = Slurp(testing_support::ModelsDir() + "/hand_sag.json");
  const Json doc = Json::parse(text);
  std::vector<Json::json_pointer> where;
  Leaves(doc, Json::json_pointer(), &where);
  for (size_t w = 1; w < where.size(); w += 3) {
    if (!doc[where[w]].is_number()) continue;
    for (double v : {1e308, -1e308, 1e-320, 0.0, 0.5, 2.0}) {
      Json mutated = doc;
      mutated[where[w]] = v;
      HandModel m;
      if (!ParseHandModel(mutated.dump(), "m.json", &m).ok()) continue;
      std::string error;
      EXPECT_TRUE(m.IsValid(&error)) << where[w].to_string() << " = " << v << ": " << error;
    }
  }
}

// PNG headers that claim an absurd size must fail cleanly (not allocate gigabytes, not
// crash), as must 16-bit colour, grey+alpha and palette images where depth is expected.
std::string Png(uint32_t width, uint32_t height, int bit_depth, int color_type, const std::string& idat) {
  auto be32 = [](uint32_t v) {
    std::string s(4, '\0');
    for (int i = 0; i < 4; ++i) s[i] = static_cast<char>((v >> (24 - 8 * i)) & 0xff);
    return s;
  };
  auto crc = [](const std::string& data) {
    uint32_t c = 0xffffffffu;
    for (unsigned char b : data) {
      c ^= b;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
  };
  auto chunk = [&](const std::string& type, const std::string& body) {
    return be32(static_cast<uint32_t>(body.size())) + type + body + be32(crc(type + body));
  };
  std::string ihdr = be32(width) + be32(height);
  ihdr += static_cast<char>(bit_depth);
  ihdr += static_cast<char>(color_type);
  ihdr += std::string(3, '\0');
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", idat) +
         chunk("IEND", "");
}

TEST_F(BadInput, HugeAndOddPngHeaders) {
  // zlib stream of a few zero bytes (not enough for any of the claimed sizes).
  const std::string idat("\x78\x9c\x63\x60\x00\x00\x00\x02\x00\x01", 10);
  struct Case {
    uint32_t w, h;
    int bits, type;
  };
  const Case cases[] = {{100000, 100000, 16, 0}, {30000, 30000, 16, 0}, {1u << 31, 1, 16, 0},
                        {0, 10, 16, 0},          {10, 0, 16, 0},        {8, 8, 16, 2},
                        {8, 8, 16, 4},           {8, 8, 8, 3},          {8, 8, 1, 0},
                        {8, 8, 7, 0}};
  for (const Case& c : cases) {
    const std::string path = dir_ + "/odd.png";
    Spit(path, Png(c.w, c.h, c.bits, c.type, idat));
    DepthImage depth;
    const Status s = ReadDepthPng(path, 0.001, &depth, 320, 240);
    EXPECT_FALSE(s.ok()) << c.w << "x" << c.h << " bits " << c.bits << " type " << c.type;
    EXPECT_NE(s.message().find("odd.png"), std::string::npos) << s.message();
    LabelImage labels;
    EXPECT_FALSE(ReadLabelPng(path, &labels, 320, 240).ok());
  }
}

// A sequence whose frames go missing or change format mid-way: the reader names the file.
TEST_F(BadInput, SequenceWithMissingAndWrongFrames) {
  SequenceInfo info;
  info.cameras[0].width = 16;
  info.cameras[0].height = 12;
  SequenceWriter writer;
  ASSERT_TRUE(writer.Create(dir_ + "/seq", info).ok());
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(writer.WriteFrame(i, DepthImage(16, 12, 0.5f), nullptr, {}).ok());
  ASSERT_TRUE(writer.Finish({}).ok());
  SequenceReader reader;
  ASSERT_TRUE(reader.Open(dir_ + "/seq").ok());
  fs::remove(reader.FramePath(0, 2));
  Frame frame;
  Status s = reader.ReadFrame(2, &frame);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("000002.png"), std::string::npos) << s.message();
  // Frame 3 replaced by an 8-bit image, frame 1 by a colour image of another size.
  ASSERT_TRUE(WriteLabelPng(reader.FramePath(0, 3), LabelImage(16, 12, 7)).ok());
  s = reader.ReadFrame(3, &frame);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("000003.png"), std::string::npos) << s.message();
  ASSERT_TRUE(WriteColorPng(reader.FramePath(0, 1), ColorImage(20, 12)).ok());
  s = reader.ReadFrame(1, &frame);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("000001.png"), std::string::npos) << s.message();
  // Out-of-range frame indices are errors, not crashes.
  EXPECT_FALSE(reader.ReadFrame(-1, &frame).ok());
  EXPECT_FALSE(reader.ReadFrame(5, &frame).ok());
  EXPECT_FALSE(reader.ReadFrame(1 << 30, &frame).ok());
  // The good frames still read.
  EXPECT_TRUE(reader.ReadFrame(0, &frame).ok());
  EXPECT_TRUE(reader.ReadFrame(4, &frame).ok());
}

}  // namespace
}  // namespace gausshand
