#pragma once
// Render buffers and AOVs (arbitrary output variables): what a render pass writes.
#include <cstdint>
#include <vector>

#include "hdgltf/schema/prim.h"
#include "hdgltf/schema/value.h"

namespace hdgltf {

enum class AovFormat { Float32x4, Float32x3, Float32, Int32, UNorm8x4 };
HDGLTF_API int AovFormatChannels(AovFormat f);
HDGLTF_API std::size_t AovFormatBytesPerPixel(AovFormat f);

/// What an AOV holds by default (Hydra's HdAovDescriptor).
struct AovDescriptor {
  AovFormat format = AovFormat::Float32x4;
  bool multiSampled = false;
  Value clearValue;
};

/// Render buffer bprim (Hydra's HdRenderBuffer). Pixels are rows bottom to top (GL order).
class HDGLTF_API RenderBuffer : public Bprim {
 public:
  using Bprim::Bprim;
  virtual bool Allocate(int width, int height, AovFormat format, bool multiSampled) = 0;
  virtual int GetWidth() const = 0;
  virtual int GetHeight() const = 0;
  virtual AovFormat GetFormat() const = 0;
  virtual bool IsMultiSampled() const = 0;
  /// CPU copy of the resolved pixels; valid until Unmap. Call on the rendering thread.
  virtual const void* Map() = 0;
  virtual void Unmap() = 0;
  virtual void Resolve() = 0;
  virtual bool IsConverged() const { return true; }
};

/// Binds an AOV name ("color", "depth", "normal", "primId") to a render buffer.
struct AovBinding {
  Token aovName;
  PrimPath renderBufferId;
  RenderBuffer* renderBuffer = nullptr;  ///< held weakly, resolved by the render task
  Value clearValue;
};
using AovBindingVector = std::vector<AovBinding>;

}  // namespace hdgltf
