#include "hdgltf/schema/imageCodec.h"

namespace hdgltf {

ImageCanvas::~ImageCanvas() = default;
ImageCodec::~ImageCodec() = default;

}  // namespace hdgltf
