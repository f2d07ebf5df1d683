// libFuzzer harness: the glTF reader of hand animations (ReadGltfHandAnimation, tinygltf;
// binary .glb when the input starts with the GLB magic, else JSON .gltf). A read
// animation must have one joint set per key, finite key times and finite transforms.
#include <cmath>
#include <string>

#include "fuzz/fuzz_util.h"
#include "gausshand/mesh/gltf_animation.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  GltfHandAnimation animation;
  if (!fuzz::LoadScratchFile(fuzz::GltfFileName("anim", data, size), data, size,
                             ReadGltfHandAnimation, &animation))
    return 0;
  if (animation.camera_from_joint.size() != animation.times_s.size()) fuzz::FuzzFail("key count");
  for (size_t k = 0; k < animation.times_s.size(); ++k) {
    if (!std::isfinite(animation.times_s[k])) fuzz::FuzzFail("non-finite key time");
    for (const auto& t : animation.camera_from_joint[k])
      if (!t.matrix().allFinite()) fuzz::FuzzFail("non-finite joint transform");
  }
  for (const auto& tri : animation.triangles)
    for (int v : tri)
      if (v < 0 || static_cast<size_t>(v) >= animation.positions.size()) fuzz::FuzzFail("triangle index");
  return 0;
}
