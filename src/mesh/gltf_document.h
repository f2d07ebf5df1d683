// Private to the mesh module: the one way a glTF file is read (LoadHandMesh and
// ReadGltfHandAnimation both use it). tinygltf parses the container, the JSON and the
// buffers; around it, this adds the checks that let every error name the file and the
// field, as docs/reliability.md promises:
//  - before tinygltf: JSON nesting depth (tinygltf converts JSON recursively), the type of
//    every member the loaders read (tinygltf silently drops an optional member of the wrong
//    type) and the range of every index into another array (tinygltf checks some of them
//    with messages that name no field), e.g. "hand.glb: accessors[3].bufferView 7 out of
//    range (5 buffer views)";
//  - after tinygltf: the byte ranges of buffer views and accessors against the decoded
//    buffers, and a node hierarchy without two parents or cycles.
// Reading an accessor checks its type and turns its components into numbers.
#pragma once

#include <exception>
#include <string>
#include <vector>

#include "gausshand/core/status.h"
#include "mesh/tinygltf_config.h"

namespace gausshand::mesh_internal {

// "PATH: FIELD: WHAT" (FIELD may be empty: "PATH: WHAT").
Status GltfError(const std::string& path, const std::string& field, const std::string& what);

// Reads and checks `path` (".glb" by its magic, otherwise JSON). External buffer URIs are
// resolved relative to the file's folder. Textures are never decoded.
Status LoadGltfDocument(const std::string& path, tinygltf::Model* model);

// Runs `read` (a loader built on LoadGltfDocument) and turns an exception into an error
// naming the file: the last line of defence, e.g. for memory exhausted by a huge declared
// buffer or tinygltf's JSON layer throwing on some malformed input.
template <typename Read>
Status ReadGltfWithoutThrowing(const std::string& path, Read&& read) {
  try {
    return read();
  } catch (const std::exception& e) {
    return Status::Error(path + ": cannot read glTF: " + e.what());
  }
}

// Reads accessor `index` (checked by LoadGltfDocument; -1 gives "FIELD: missing") as
// count * components values of T: normalised integers become [0, 1] (unsigned) or [-1, 1]
// (signed), computed in T; other integers keep their value. Errors (named after `field`,
// the member that refers to the accessor) when its number of components differs from
// `components` (0: any), when it is sparse or when a value is not finite. An accessor
// without a buffer view reads as zeros.
template <typename T>
Status ReadGltfAccessor(const std::string& path, const tinygltf::Model& model, int index,
                        const std::string& field, int components, std::vector<T>* out);

}  // namespace gausshand::mesh_internal
