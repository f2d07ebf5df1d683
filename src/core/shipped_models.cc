#include "gausshand/core/shipped_models.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>

namespace gausshand {
namespace {

// share/gausshand/models next to the lib/ folder this library was loaded from (an installed
// tree moved or installed under another prefix than it was configured with); empty when
// unknown.
std::string ModelsBesideLibrary() {
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&ShippedModelsDir), &info) == 0 || info.dli_fname == nullptr) return "";
  std::error_code ec;
  const std::filesystem::path lib = std::filesystem::weakly_canonical(info.dli_fname, ec);
  if (ec) return "";
  const std::filesystem::path dir = lib.parent_path().parent_path() / "share" / "gausshand" / "models";
  return std::filesystem::is_directory(dir, ec) ? dir.string() : "";
}

}  // namespace

std::string ShippedModelsDir() {
  if (const char* env = std::getenv("GAUSSHAND_MODELS_DIR"); env && *env) return env;
  std::error_code ec;
  if (std::filesystem::is_directory(GAUSSHAND_SOURCE_MODELS_DIR, ec)) return GAUSSHAND_SOURCE_MODELS_DIR;
  const std::string beside = ModelsBesideLibrary();
  return beside.empty() ? GAUSSHAND_INSTALL_MODELS_DIR : beside;
}

std::string ShippedModelPath(const std::string& file) { return ShippedModelsDir() + "/" + file; }

}  // namespace gausshand
