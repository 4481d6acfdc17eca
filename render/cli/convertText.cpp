#include "convertText.h"

#include "imageOutput.h"

#include "hdgltf/schema/tokens.h"

namespace hdgltf::cli {
namespace fs = std::filesystem;

std::string TextureFiles::FileFor(const PrimPath& tex) {
  if (auto it = _done.find(tex); it != _done.end()) return it->second;
  std::string& rel = _done[tex];
  const auto& tt = TextureTokens();
  // Bprims are per (image, color space): "image3_raw" and "image3_srgb_texture" share a file.
  std::string stem = tex.GetName().GetString();
  if (auto u = stem.rfind("_raw"); u != std::string::npos && u + 4 == stem.size()) stem.resize(u);
  if (auto u = stem.rfind("_srgb_texture"); u != std::string::npos && u + 13 == stem.size()) stem.resize(u);
  std::error_code ec;
  fs::create_directories(_dir, ec);
  const std::string source = ValueGetOr(_scene.Get(tex, tt.sourcePath), std::string());
  if (!source.empty() && fs::is_regular_file(source, ec)) {
    const fs::path target = _dir / (stem + fs::path(source).extension().string());
    if (!_written.count(target.string())) {
      fs::copy_file(source, target, fs::copy_options::overwrite_existing, ec);
      if (ec) {
        _report.warnings.push_back(tex.GetString() + ": cannot copy " + source + ": " + ec.message());
        return rel;
      }
      _written.insert(target.string());
      _report.files.push_back(target.string());
    }
    rel = _rel + "/" + target.filename().string();
    return rel;
  }
  // Embedded (GLB chunk or data: URI): write the decoded pixels, as stored (no conversion).
  const Value decoded = _scene.Get(tex, tt.image);  // keeps the image alive while writing
  auto* img = ValueGet<std::shared_ptr<const ImageData>>(decoded);
  if (!img || !*img) {
    _report.warnings.push_back(tex.GetString() + ": image could not be decoded; not written");
    return rel;
  }
  const ImageData& d = **img;
  const bool isFloat = d.format == ImageData::Format::Float32;
  const fs::path target = _dir / (stem + (isFloat ? ".exr" : ".png"));
  if (!_written.count(target.string())) {
    if (auto ok = io::WriteImageData(target.string(), d); !ok) {
      _report.warnings.push_back(tex.GetString() + ": cannot write " + target.string() + ": " + ok.error().message);
      return rel;
    }
    _written.insert(target.string());
    _report.files.push_back(target.string());
  }
  rel = _rel + "/" + target.filename().string();
  return rel;
}

}  // namespace hdgltf::cli
