// libFuzzer harness: glTF hand mesh import (LoadHandMesh; binary .glb when the input starts
// with the GLB magic, else JSON .gltf). A loaded mesh must have consistent array sizes,
// in-range indices and bones, finite positions and normalized weights.
#include <cmath>
#include <string>

#include "fuzz/fuzz_util.h"
#include "gausshand/mesh/hand_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gausshand;
  HandMesh mesh;
  if (!fuzz::LoadScratchFile(fuzz::GltfFileName("hand", data, size), data, size, LoadHandMesh,
                             &mesh))
    return 0;
  const size_t n = mesh.positions.size();
  if (mesh.bones.size() != n || mesh.weights.size() != n) fuzz::FuzzFail("skin size mismatch");
  for (const auto& p : mesh.positions)
    if (!p.allFinite()) fuzz::FuzzFail("non-finite vertex");
  for (const auto& t : mesh.triangles)
    for (int v : t)
      if (v < 0 || static_cast<size_t>(v) >= n) fuzz::FuzzFail("triangle index out of range");
  for (size_t i = 0; i < n; ++i) {
    float sum = 0.0f;
    for (int k = 0; k < 4; ++k) {
      if (mesh.bones[i][k] < 0 || mesh.bones[i][k] >= kNumBones) fuzz::FuzzFail("bone out of range");
      if (!std::isfinite(mesh.weights[i][k]) || mesh.weights[i][k] < 0.0f)
        fuzz::FuzzFail("bad weight");
      sum += mesh.weights[i][k];
    }
    if (std::abs(sum - 1.0f) > 1e-3f) fuzz::FuzzFail("weights not normalized");
  }
  return 0;
}
