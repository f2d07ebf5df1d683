// The one translation unit that compiles tinygltf's implementation (header-only library).
// Other mesh files include "mesh/tinygltf_config.h" without TINYGLTF_IMPLEMENTATION.
#define TINYGLTF_IMPLEMENTATION
#include "mesh/tinygltf_config.h"
