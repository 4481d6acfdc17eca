// The GL delegate's environment: its settings, preparing GlEnvironment for a pass, and the
// uniforms every lit program reads (render/gl/environment.h, lightingGlsl.cpp).
#include "glRenderDelegate.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "hdgltf/schema/tokens.h"
#include "sheen.h"

namespace hdgltf::gl {

int GlRenderDelegate::ReferenceSamples() const {
  return std::max(0, ValueGetOr(GetRenderSetting(RenderSettingsTokens().referenceSamples, 0), 0));
}

EnvironmentSettings GlRenderDelegate::CurrentEnvironmentSettings() const {
  const auto& t = RenderSettingsTokens();
  EnvironmentSettings e;
  e.file = ValueGetOr(GetRenderSetting(t.environmentMap, std::string()), std::string());
  e.cubeSize = ValueGetOr(GetRenderSetting(t.environmentCubeSize, e.cubeSize), e.cubeSize);
  e.samples = ValueGetOr(GetRenderSetting(t.environmentSamples, e.samples), e.samples);
  e.lutSize = ValueGetOr(GetRenderSetting(t.brdfLutSize, e.lutSize), e.lutSize);
  e.reference = ReferenceSamples() > 0;
  return e;
}

GlEnvironment& GlRenderDelegate::SelectEnvironment(const EnvironmentSettings& settings) {
  // One entry per file and settings (a batch alternating two cube sizes keeps both).
  const std::string key = settings.file + "|" + std::to_string(settings.cubeSize) + "|" + std::to_string(settings.samples) + "|" +
                          std::to_string(settings.lutSize) + "|" + (settings.reference ? "r" : "");
  const std::size_t budget = std::size_t(std::max(0, ValueGetOr(GetRenderSetting(Token("environmentCacheMiB"),
                                                                 kDefaultEnvironmentCacheMiB), kDefaultEnvironmentCacheMiB))) << 20;
  auto it = std::find_if(_environments.begin(), _environments.end(), [&](const auto& e) { return e.key == key; });
  if (it == _environments.end() && budget == 0) {
    // No room for another: the environment of the same file is prepared again in place
    // (it keeps the decoded image and rebuilds only what the settings change).
    it = std::find_if(_environments.begin(), _environments.end(), [&](const auto& e) { return e.file == settings.file; });
    if (it != _environments.end()) it->key = key;
  }
  if (it == _environments.end()) {
    _environments.push_front({key, settings.file, std::make_unique<GlEnvironment>()});
  } else if (it != _environments.begin()) {
    _environments.splice(_environments.begin(), _environments, it);
  }
  _environment = _environments.front().env.get();
  // The others stay while they fit the budget (GL thread: their textures are freed here).
  std::size_t held = 0;
  for (auto e = std::next(_environments.begin()); e != _environments.end();) {
    held += e->env->GetResidentBytes();
    if (held > budget) {
      _environmentBuildsRetired += e->env->GetBuildCount();
      e = _environments.erase(e);
      ++_environmentEvictions;
    } else {
      ++e;
    }
  }
  return *_environment;
}

Expected<void> GlRenderDelegate::PrepareEnvironment() {
  const auto& t = RenderSettingsTokens();
  const EnvironmentSettings e = CurrentEnvironmentSettings();
  // Per-pass uniform values, resolved once here rather than at every program switch.
  _envIntensity = ValueGetOr(GetRenderSetting(t.environmentIntensity, 1.0f), 1.0f);
  _envRotation = EnvironmentRotation(ValueGetOr(GetRenderSetting(t.environmentRotation, 0.0f), 0.0f));
  _iblMultiScatter = ValueGetOr(GetRenderSetting(t.iblMultiScatter, false), false);
  _envSpecularSamples = std::clamp(ValueGetOr(GetRenderSetting(Token("environmentSpecularSamples"), kDefaultSpecularSamples),
                                              kDefaultSpecularSamples), 0, 1024);
  auto ok = SelectEnvironment(e).Prepare(e, _toWorking);
  _environmentError = ok ? std::string() : ok.error().ToString();
  // Lights: image frame -> world (the rotation's transpose), intensity applied.
  _envLightDirSpread.clear();
  _envLightEnergyExtended.clear();
  for (const EnvironmentLight& l : _environment->GetLights()) {
    _envLightDirSpread.emplace_back(glm::transpose(_envRotation) * l.direction, l.spreadAlpha);
    _envLightEnergyExtended.emplace_back(l.energy * _envIntensity, l.part ? 2.0f : l.extended ? 1.0f : 0.0f);
  }
  return ok;
}

void GlRenderDelegate::SetEnvironmentUniforms(GlProgram& p) const {
  const int u = _environmentUnit;
  glUniform1i(p.Location("u_envSpecular"), u + GlEnvironment::kUnitSpecular);
  glUniform1i(p.Location("u_envIrradiance"), u + GlEnvironment::kUnitIrradiance);
  glUniform1i(p.Location("u_brdfLut"), u + GlEnvironment::kUnitLut);
  glUniform1i(p.Location("u_envEquirect"), u + GlEnvironment::kUnitEquirect);
  glUniform1i(p.Location("u_envMarginal"), u + GlEnvironment::kUnitMarginal);
  glUniform1i(p.Location("u_envConditional"), u + GlEnvironment::kUnitConditional);
  glUniform1i(p.Location("u_envDensity"), u + GlEnvironment::kUnitDensity);
  glUniform1i(p.Location("u_envRough"), u + GlEnvironment::kUnitRough);
  glUniform1i(p.Location("u_envSource"), u + GlEnvironment::kUnitSource);
  glUniform1f(p.Location("u_envSourceSize"), float(_environment->GetSourceSize()));
  glUniform1f(p.Location("u_envSourceLevels"), float(_environment->GetSourceLevels()));
  glUniform1i(p.Location("u_envSpecularSamples"), _envSpecularSamples);

  const auto& alphas = _environment->GetGlossyAlphas();
  glUniform1i(p.Location("u_envGlossyLevels"), std::min(int(alphas.size()), 8));
  glUniform1fv(p.Location("u_envGlossyAlpha"), std::min(int(alphas.size()), 8), alphas.data());
  glUniform1i(p.Location("u_envRoughLayers"), _environment->GetRoughLayers());
  glUniform1f(p.Location("u_envIntensity"), _envIntensity);
  glUniform1f(p.Location("u_envPdfScale"), _environment->GetPdfScale());
  glUniform1i(p.Location("u_iblMultiScatter"), _iblMultiScatter ? 1 : 0);
  glUniformMatrix3fv(p.Location("u_envRotation"), 1, GL_FALSE, &_envRotation[0][0]);
  // The environment's lights in world space, intensity applied.
  const auto& lights = _environment->GetLights();
  static_assert(GlEnvironment::kMaxLights + GlEnvironment::kMaxLightParts == 80, "HD_MAX_ENV_LIGHTS (lightingGlsl.cpp)");
  const int count = std::min(int(lights.size()), GlEnvironment::kMaxLights + GlEnvironment::kMaxLightParts);
  glUniform1i(p.Location("u_envLightCount"), count);
  if (count > 0) {
    glUniform4fv(p.Location("u_envLightDirSpread"), count, &_envLightDirSpread[0].x);
    glUniform4fv(p.Location("u_envLightEnergyExtended"), count, &_envLightEnergyExtended[0].x);
  }
  const glm::vec3 extendedColor = _environment->GetExtendedColor();
  glUniform3fv(p.Location("u_envExtendedColor"), 1, &extendedColor.x);
  glUniform1f(p.Location("u_envCompactSpread"), _environment->GetCompactLightSpread());
  glUniform2f(p.Location("u_envExtendedShare"), kExtendedLightShareFrom, kExtendedLightShareTo);
  glUniform2f(p.Location("u_envLightParts"), kLightPartsFrom, kLightPartsTo);
}

void GlRenderDelegate::BindSheenTable() {
  glActiveTexture(GL_TEXTURE0 + GLenum(SheenUnit()));
  if (!_sheenTable) {
    const std::vector<glm::vec2>& table = SharedSheenAlbedoTable(kSheenTableSize);
    GLuint name = 0;
    glGenTextures(1, &name);
    _sheenTable.Reset(name);
    glBindTexture(GL_TEXTURE_2D, name);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RG32F, kSheenTableSize, kSheenTableSize, 0, GL_RG, GL_FLOAT, &table[0].x);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    ++_sheenTableUploads;
  }
  glBindTexture(GL_TEXTURE_2D, _sheenTable.Get());
  glBindSampler(GLuint(SheenUnit()), 0);
}

}  // namespace hdgltf::gl
