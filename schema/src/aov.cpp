#include "hdgltf/schema/aov.h"

namespace hdgltf {

int AovFormatChannels(AovFormat f) {
  switch (f) {
    case AovFormat::Float32x4: return 4;
    case AovFormat::Float32x3: return 3;
    case AovFormat::Float32: return 1;
    case AovFormat::Int32: return 1;
    case AovFormat::UNorm8x4: return 4;
  }
  return 0;
}

std::size_t AovFormatBytesPerPixel(AovFormat f) {
  switch (f) {
    case AovFormat::Float32x4: return 16;
    case AovFormat::Float32x3: return 12;
    case AovFormat::Float32: return 4;
    case AovFormat::Int32: return 4;
    case AovFormat::UNorm8x4: return 4;
  }
  return 0;
}

}  // namespace hdgltf
