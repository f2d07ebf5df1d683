// libFuzzer harness: forest files ("GHFOREST" v1, RandomForest::Parse). A parsed forest
// must validate, and classifying a small probe image with it must stay in bounds and give
// distributions that sum to 1. Each input is parsed as it is and, so that mutations get
// past the checksum to the structure, once more with its last 8 bytes replaced by the
// correct FNV-1a 64 checksum of the bytes before them.
#include <cmath>
#include <cstring>
#include <string>

#include "fuzz/fuzz_util.h"
#include "gausshand/forest/forest.h"

namespace {

uint64_t Fnv1a64(const char* data, size_t size) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < size; ++i) {
    h ^= static_cast<uint8_t>(data[i]);
    h *= 1099511628211ull;
  }
  return h;
}

void ParseAndCheck(const std::string& bytes) {
  using namespace gausshand;
  const std::string source = "fuzz.forest";
  RandomForest forest;
  const Status status = RandomForest::Parse(bytes, source, &forest);
  fuzz::CheckStatus(status, source);
  if (!status.ok() || forest.empty()) return;
  const Status valid = forest.Validate();
  if (!valid.ok()) fuzz::FuzzFail("parsed forest does not validate: " + valid.message());
  Image<float> probe(8, 6, kForestBackgroundDepthM);
  for (int y = 1; y < 5; ++y)
    for (int x = 1; x < 7; ++x) probe.at(x, y) = 0.4f + 0.01f * static_cast<float>(x + y);
  float distribution[kNumParts];
  for (int y = 1; y < 5; y += 2)
    for (int x = 1; x < 7; x += 2) {
      forest.ClassifyPixel(probe, 230.0, x, y, distribution);
      float sum = 0.0f;
      for (float p : distribution) {
        if (!std::isfinite(p) || p < 0.0f) fuzz::FuzzFail("bad probability");
        sum += p;
      }
      if (std::abs(sum - 1.0f) > 1e-3f) fuzz::FuzzFail("distribution does not sum to 1");
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes = gausshand::fuzz::ToString(data, size);
  ParseAndCheck(bytes);
  if (bytes.size() >= 16) {
    const uint64_t checksum = Fnv1a64(bytes.data(), bytes.size() - 8);
    std::memcpy(&bytes[bytes.size() - 8], &checksum, 8);
    ParseAndCheck(bytes);
  }
  return 0;
}
