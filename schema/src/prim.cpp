#include "hdgltf/schema/prim.h"

namespace hdgltf {
RenderParam::~RenderParam() = default;
Rprim::~Rprim() = default;
Sprim::~Sprim() = default;
Bprim::~Bprim() = default;
}  // namespace hdgltf
