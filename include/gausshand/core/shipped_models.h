// Where the shipped defaults live (models/: hand_sog.json, hand_sag.json, forest.bin,
// gestures/...), so that the library and the tools find them without relative paths:
// $GAUSSHAND_MODELS_DIR when set, else the source tree's models/ when it exists (a build
// tree), else share/gausshand/models beside the lib/ folder the library was loaded from,
// else the configured install prefix's share/gausshand/models.
#pragma once

#include <string>

namespace gausshand {

std::string ShippedModelsDir();
// ShippedModelsDir() + "/" + file.
std::string ShippedModelPath(const std::string& file);

}  // namespace gausshand
