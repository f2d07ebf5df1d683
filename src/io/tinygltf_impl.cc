// The one translation unit that compiles tinygltf's implementation (header-only library).
// Other io files include "io/tinygltf_config.h" without TINYGLTF_IMPLEMENTATION.
#define TINYGLTF_IMPLEMENTATION
#include "io/tinygltf_config.h"
