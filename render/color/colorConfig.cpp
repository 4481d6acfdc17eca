#include "colorConfig.h"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <OpenColorIO/OpenColorIO.h>

namespace OCIO = OCIO_NAMESPACE;

namespace hdgltf::color {
namespace fs = std::filesystem;

namespace {
const OCIO::ConstConfigRcPtr& Cfg(const std::shared_ptr<const void>& p) {
  return *static_cast<const OCIO::ConstConfigRcPtr*>(p.get());
}

std::string OneLine(std::string s) {
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return s;
}

}  // namespace

struct CpuTransformFactory {
  static CpuTransform Make(const OCIO::ConstProcessorRcPtr& proc);
};

CpuTransform CpuTransformFactory::Make(const OCIO::ConstProcessorRcPtr& proc) {
  CpuTransform t;
  auto cpu = proc->getOptimizedCPUProcessor(OCIO::BIT_DEPTH_F32, OCIO::BIT_DEPTH_F32, OCIO::OPTIMIZATION_DEFAULT);
  t._cpu = std::shared_ptr<const void>(new OCIO::ConstCPUProcessorRcPtr(cpu),
                                       [](const void* p) { delete static_cast<const OCIO::ConstCPUProcessorRcPtr*>(p); });
  t._noOp = cpu->isNoOp();
  t._cacheId = proc->getCacheID();
  return t;
}

namespace {
CpuTransform MakeCpu(const OCIO::ConstProcessorRcPtr& proc) { return CpuTransformFactory::Make(proc); }

OCIO::ConstProcessorRcPtr DisplayProcessor(const OCIO::ConstConfigRcPtr& cfg, const std::string& from, std::string display,
                                           std::string view) {
  if (display.empty()) display = cfg->getDefaultDisplay();
  if (view.empty()) view = cfg->getDefaultView(display.c_str());
  auto t = OCIO::DisplayViewTransform::Create();
  t->setSrc(from.c_str());
  t->setDisplay(display.c_str());
  t->setView(view.c_str());
  return cfg->getProcessor(t);
}
}  // namespace

void CpuTransform::Apply(float* pixels, std::size_t pixelCount, int channels) const {
  if (_noOp || pixelCount == 0) return;
  const auto& cpu = *static_cast<const OCIO::ConstCPUProcessorRcPtr*>(_cpu.get());
  OCIO::PackedImageDesc desc(pixels, long(pixelCount), 1, channels);
  cpu->apply(desc);
}

glm::vec3 CpuTransform::Apply(const glm::vec3& rgb) const {
  float px[3] = {rgb.x, rgb.y, rgb.z};
  if (!_noOp) (*static_cast<const OCIO::ConstCPUProcessorRcPtr*>(_cpu.get()))->applyRGB(px);
  return {px[0], px[1], px[2]};
}

std::string ColorConfig::ShippedConfigPath() {
  // Installed layout first: <prefix>/bin/hdgltf or <prefix>/lib/hdgltf/plugins/<name>/x.so
  // -> <prefix>/share/hdgltf/ocio/config.ocio; else the build tree's copy.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&ColorConfig::ShippedConfigPath), &info) && info.dli_fname) {
    const fs::path dir = fs::path(info.dli_fname).parent_path();
    for (const fs::path& c : {dir / "../share/hdgltf/ocio/config.ocio", dir / "../../../../share/hdgltf/ocio/config.ocio"}) {
      std::error_code ec;
      if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c, ec).string();
    }
  }
  return HDGLTF_OCIO_BUILD_CONFIG;
}

Expected<ColorConfig> ColorConfig::Load(const std::string& path) {
  std::string p = path;
  if (p.empty()) {
    const char* env = std::getenv("OCIO");
    p = env && *env ? env : ShippedConfigPath();
  }
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return MakeError(ErrorCode::FileNotFound, "OCIO config not found", p);
  try {
    auto cfg = OCIO::Config::CreateFromFile(p.c_str());
    cfg->validate();
    ColorConfig c;
    c._config = std::shared_ptr<const void>(new OCIO::ConstConfigRcPtr(cfg),
                                            [](const void* q) { delete static_cast<const OCIO::ConstConfigRcPtr*>(q); });
    c._path = p;
    return c;
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::InvalidValue, "broken OCIO config: " + OneLine(e.what()), p);
  }
}

Expected<void> ColorConfig::Validate() const {
  try {
    Cfg(_config)->validate();
    return {};
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::InvalidValue, OneLine(e.what()), _path);
  }
}

std::vector<std::string> ColorConfig::GetDisplays() const {
  std::vector<std::string> out;
  const auto& cfg = Cfg(_config);
  for (int i = 0; i < cfg->getNumDisplays(); ++i) out.push_back(cfg->getDisplay(i));
  return out;
}

std::vector<std::string> ColorConfig::GetViews(const std::string& display) const {
  std::vector<std::string> out;
  const auto& cfg = Cfg(_config);
  for (int i = 0; i < cfg->getNumViews(display.c_str()); ++i) out.push_back(cfg->getView(display.c_str(), i));
  return out;
}

std::string ColorConfig::GetDefaultDisplay() const { return Cfg(_config)->getDefaultDisplay(); }
std::string ColorConfig::GetDefaultView(const std::string& display) const {
  return Cfg(_config)->getDefaultView((display.empty() ? GetDefaultDisplay() : display).c_str());
}

bool ColorConfig::HasColorSpace(const std::string& name) const { return Cfg(_config)->getColorSpace(name.c_str()) != nullptr; }

std::string ColorConfig::ResolveColorSpace(const std::string& nameOrRole) const {
  auto cs = Cfg(_config)->getColorSpace(nameOrRole.c_str());
  return cs ? cs->getName() : std::string();
}

Expected<CpuTransform> ColorConfig::GetConversionCpu(const std::string& from, const std::string& to) const {
  try {
    return MakeCpu(Cfg(_config)->getProcessor(from.c_str(), to.c_str()));
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::InvalidValue, "cannot convert '" + from + "' to '" + to + "': " + OneLine(e.what()), _path);
  }
}

Expected<CpuTransform> ColorConfig::GetDisplayTransformCpu(const std::string& from, const std::string& display,
                                                           const std::string& view) const {
  try {
    return MakeCpu(DisplayProcessor(Cfg(_config), from, display, view));
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::InvalidValue, "display '" + display + "' view '" + view + "': " + OneLine(e.what()), _path);
  }
}

Expected<GpuShaderProgram> ColorConfig::GetDisplayTransformGpu(const std::string& from, const std::string& display,
                                                               const std::string& view) const {
  try {
    auto proc = DisplayProcessor(Cfg(_config), from, display, view);
    auto gpu = proc->getDefaultGPUProcessor();
    auto desc = OCIO::GpuShaderDesc::CreateShaderDesc();
    desc->setLanguage(OCIO::GPU_LANGUAGE_GLSL_4_0);
    desc->setFunctionName("hdOcioDisplay");
    desc->setResourcePrefix("hdOcio");
    gpu->extractGpuShaderInfo(desc);
    GpuShaderProgram p;
    p.glsl = desc->getShaderText();
    p.functionName = "hdOcioDisplay";
    p.cacheId = proc->getCacheID();
    if (desc->getNumUniforms() > 0) {
      return MakeError(ErrorCode::Unsupported, "view '" + view + "' has dynamic properties, which hdgltf does not drive", _path);
    }
    for (unsigned i = 0; i < desc->getNum3DTextures(); ++i) {
      const char* textureName = nullptr;
      const char* samplerName = nullptr;
      unsigned edge = 0;
      OCIO::Interpolation interp = OCIO::INTERP_LINEAR;
      desc->get3DTexture(i, textureName, samplerName, edge, interp);
      const float* values = nullptr;
      desc->get3DTextureValues(i, values);
      GpuShaderProgram::Texture3D t;
      t.samplerName = samplerName;
      t.edge = int(edge);
      t.linear = interp != OCIO::INTERP_NEAREST;
      t.rgb.assign(values, values + std::size_t(edge) * edge * edge * 3);
      p.textures3d.push_back(std::move(t));
    }
    for (unsigned i = 0; i < desc->getNumTextures(); ++i) {
      const char* textureName = nullptr;
      const char* samplerName = nullptr;
      unsigned width = 0, height = 0;
      OCIO::GpuShaderDesc::TextureType channel = OCIO::GpuShaderDesc::TEXTURE_RGB_CHANNEL;
      OCIO::Interpolation interp = OCIO::INTERP_LINEAR;
      desc->getTexture(i, textureName, samplerName, width, height, channel, interp);
      const float* values = nullptr;
      desc->getTextureValues(i, values);
      GpuShaderProgram::Texture t;
      t.samplerName = samplerName;
      t.width = int(width);
      t.height = int(height);
      t.channels = channel == OCIO::GpuShaderDesc::TEXTURE_RED_CHANNEL ? 1 : 3;
      t.linear = interp != OCIO::INTERP_NEAREST;
      t.values.assign(values, values + std::size_t(width) * height * t.channels);
      p.textures.push_back(std::move(t));
    }
    return p;
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::InvalidValue, "display '" + display + "' view '" + view + "': " + OneLine(e.what()), _path);
  }
}

Expected<glm::mat3> ColorConfig::GetConversionMatrix(const std::string& from, const std::string& to) const {
  auto cpu = GetConversionCpu(from, to);
  if (!cpu) return cpu.error();
  // Columns are the images of the basis vectors; then check linearity on a test color.
  glm::mat3 m;
  for (int c = 0; c < 3; ++c) {
    glm::vec3 e(0.0f);
    e[c] = 1.0f;
    m[c] = cpu->Apply(e);
  }
  const glm::vec3 probe(0.3f, 0.7f, 0.2f);
  const glm::vec3 got = cpu->Apply(probe * 2.0f), want = m * (probe * 2.0f);
  for (int c = 0; c < 3; ++c) {
    if (std::abs(got[c] - want[c]) > 1e-5f) {
      return MakeError(ErrorCode::Unsupported, "conversion '" + from + "' -> '" + to + "' is not a matrix", _path);
    }
  }
  return m;
}

std::string FindLinearRec709(const ColorConfig& config) {
  for (const char* name : {"lin_rec709", "Linear Rec.709 (sRGB)", "lin_srgb", "Utility - Linear - sRGB", "Linear sRGB"}) {
    if (config.HasColorSpace(name)) return config.ResolveColorSpace(name);
  }
  return {};
}

Expected<ColorSettings> ResolveColorSettings(const std::string& configPath, const std::string& workingSpace,
                                             const std::string& display, const std::string& view) {
  auto cfg = ColorConfig::Load(configPath);
  if (!cfg) return cfg.error();
  const std::string working = workingSpace.empty() ? std::string("scene_linear") : workingSpace;
  if (!cfg->HasColorSpace(working)) {
    return MakeError(ErrorCode::InvalidValue, "working space '" + working + "' is not in the OCIO config", cfg->GetPath());
  }
  // Scene colors are linear Rec.709 (glTF); the config must know that space to convert.
  const std::string rec709 = FindLinearRec709(*cfg);
  if (rec709.empty()) {
    return MakeError(ErrorCode::InvalidValue, "the OCIO config has no linear Rec.709 color space (glTF's)", cfg->GetPath());
  }
  auto m = cfg->GetConversionMatrix(rec709, working);
  if (!m) return m.error();
  ColorSettings s{*cfg, cfg->ResolveColorSpace(working), display, view, *m, rec709};
  if (s.display.empty()) s.display = cfg->GetDefaultDisplay();
  if (s.view.empty()) s.view = cfg->GetDefaultView(s.display);
  const auto displays = cfg->GetDisplays();
  if (std::find(displays.begin(), displays.end(), s.display) == displays.end()) {
    return MakeError(ErrorCode::InvalidValue, "no display '" + s.display + "' in the OCIO config", cfg->GetPath());
  }
  const auto views = cfg->GetViews(s.display);
  if (std::find(views.begin(), views.end(), s.view) == views.end()) {
    return MakeError(ErrorCode::InvalidValue, "display '" + s.display + "' has no view '" + s.view + "'", cfg->GetPath());
  }
  return s;
}

}  // namespace hdgltf::color
