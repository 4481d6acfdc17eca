#include "hdgltf/schema/renderDelegate.h"

namespace hdgltf {

RenderPass::~RenderPass() = default;
RenderDelegate::~RenderDelegate() = default;

void RenderDelegate::SetRenderSetting(const Token& key, const Value& value) {
  auto it = _settings.find(key);
  if (it != _settings.end() && it->second == value) return;  // unchanged: no new version
  _settings[key] = value;
  ++_settingsVersion;
}

Value RenderDelegate::GetRenderSetting(const Token& key, const Value& fallback) const {
  auto it = _settings.find(key);
  if (it != _settings.end()) return it->second;
  for (const auto& d : GetRenderSettingDescriptors()) {
    if (d.key == key) return d.defaultValue;
  }
  return fallback;
}

}  // namespace hdgltf
