// libFuzzer harness: the glTF reader of hand animations (ReadGltfHandAnimations, every hand
// of a file, tinygltf; binary .glb when the input starts with the GLB magic, else JSON
// .gltf). Each hand read must have one joint set and one visibility flag per key, finite key
// times and finite transforms, and triangles within its vertices.
#include <cmath>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "gausshand/mesh/gltf_animation.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  std::vector<GltfHandAnimation> hands;
  if (!fuzz::LoadScratchFile(fuzz::GltfFileName("anim", data, size), data, size,
                             ReadGltfHandAnimations, &hands))
    return 0;
  if (hands.empty()) fuzz::FuzzFail("no hand");
  for (const GltfHandAnimation& animation : hands) {
    if (animation.camera_from_joint.size() != animation.times_s.size()) fuzz::FuzzFail("key count");
    if (animation.visible.size() != animation.times_s.size()) fuzz::FuzzFail("visibility count");
    for (size_t k = 0; k < animation.times_s.size(); ++k) {
      if (!std::isfinite(animation.times_s[k])) fuzz::FuzzFail("non-finite key time");
      for (const auto& t : animation.camera_from_joint[k])
        if (!t.matrix().allFinite()) fuzz::FuzzFail("non-finite joint transform");
    }
    for (const auto& tri : animation.triangles)
      for (int v : tri)
        if (v < 0 || static_cast<size_t>(v) >= animation.positions.size()) fuzz::FuzzFail("triangle index");
  }
  return 0;
}
