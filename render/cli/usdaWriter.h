#pragma once
// USD ASCII (.usda) from a populated render index (see convert.h for the contract).
#include <string>

#include "convertText.h"

namespace hdgltf::cli {

std::string WriteUsda(SceneDelegate& scene, const RenderIndex& index, TextureFiles& files, ConversionReport& report);

}  // namespace hdgltf::cli
