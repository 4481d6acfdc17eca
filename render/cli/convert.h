#pragma once
// hdgltf convert: a loaded scene (any scene delegate, read through the schema interfaces
// only) written as USD ASCII (.usda, UsdGeom + UsdShade UsdPreviewSurface + UsdLux), as a
// MaterialX document of its material networks (.mtlx, the gltf_pbr nodes), or as a JSON dump
// of the render index and networks (.json). Textures are written beside the output
// (<stem>_textures/). Whatever cannot be represented is reported, never dropped silently.
// The mapping is documented in docs/materials.md ("Conversion to USD and MaterialX").
#include <string>
#include <vector>

#include "hdgltf/schema/renderIndex.h"
#include "hdgltf/schema/result.h"
#include "hdgltf/schema/sceneDelegate.h"

namespace hdgltf::cli {

struct ConversionReport {
  std::vector<std::string> warnings;  ///< one line each: what was not representable, and where
  std::vector<std::string> files;     ///< every file written (the output first)
};

/// Writes `output` (format by extension) from a populated index of `scene`.
Expected<ConversionReport> ConvertScene(SceneDelegate& scene, const RenderIndex& index, const std::string& output);

/// Loads `input` (through the plugin registry, with `load`) and converts it to `output`.
/// Returns "" or a one-line error; diagnostics, warnings and a "wrote" line go to `messages`.
std::string ConvertFile(const std::string& input, const std::string& output, const SceneLoadOptions& load,
                        std::vector<std::string>& messages);

/// The `hdgltf convert IN OUT` command: loads IN through the plugin registry. Exit codes:
/// 0 written (warnings on stderr), 1 the input failed to load or the output failed to write,
/// 2 usage error (unknown output extension).
int RunConvert(const std::string& input, const std::string& output, const std::string& variant = {});

/// Batch: every input (files, directories, globs) to `outDir`/<stem>.<format> on `jobs`
/// threads; progress on stderr; a failure summary at the end. Exit 0 when all converted.
int RunConvertBatch(const std::vector<std::string>& inputs, const std::string& outDir, const std::string& format, int jobs);

}  // namespace hdgltf::cli
