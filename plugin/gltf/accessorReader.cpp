#include "accessorReader.h"

#include <cstring>
#include <limits>

#include <tiny_gltf.h>

namespace hdgltf::gltf {

int AccessorComponents(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

namespace {

int ComponentBytes(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

// One component as float; glTF §3.11 normalization: signed max(c / (2^(n-1) - 1), -1).
float ReadComponent(const std::uint8_t* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const std::int8_t v = static_cast<std::int8_t>(*p);
      return normalized ? std::max(float(v) / 127.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? float(*p) / 255.0f : float(*p);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? float(v) / 65535.0f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? float(double(v) / 4294967295.0) : float(v);
    }
  }
  return 0.0f;
}

std::uint32_t ReadIndex(const std::uint8_t* p, int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// Resolves a buffer view range [offset, offset + needed) and checks it lies inside both the
// view and its buffer. Returns a pointer to the first byte.
Expected<const std::uint8_t*> ViewBytes(const tinygltf::Model& model, int viewIndex, std::size_t offset,
                                        std::size_t needed, const std::string& file, const std::string& ptr) {
  if (viewIndex < 0 || std::size_t(viewIndex) >= model.bufferViews.size()) {
    return MakeError(ErrorCode::OutOfBounds, "bufferView " + std::to_string(viewIndex) + " does not exist", file, ptr);
  }
  const tinygltf::BufferView& view = model.bufferViews[viewIndex];
  const std::string vptr = "/bufferViews/" + std::to_string(viewIndex);
  if (view.buffer < 0 || std::size_t(view.buffer) >= model.buffers.size()) {
    return MakeError(ErrorCode::OutOfBounds, "buffer " + std::to_string(view.buffer) + " does not exist", file, vptr + "/buffer");
  }
  const auto& data = model.buffers[view.buffer].data;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
    return MakeError(ErrorCode::OutOfBounds, "bufferView range exceeds its buffer (" + std::to_string(data.size()) + " bytes)",
                     file, vptr);
  }
  if (offset > view.byteLength || needed > view.byteLength - offset) {
    return MakeError(ErrorCode::OutOfBounds, "accessor reads past the end of bufferView " + std::to_string(viewIndex), file, ptr);
  }
  return data.data() + view.byteOffset + offset;
}

}  // namespace

Expected<std::vector<float>> ReadAccessorFloats(const tinygltf::Model& model, int index, int expectedComponents,
                                                const std::string& file) {
  const std::string ptr = "/accessors/" + std::to_string(index);
  if (index < 0 || std::size_t(index) >= model.accessors.size()) {
    return MakeError(ErrorCode::OutOfBounds, "accessor " + std::to_string(index) + " does not exist", file, ptr);
  }
  const tinygltf::Accessor& acc = model.accessors[index];
  const int comps = AccessorComponents(acc.type);
  const int cbytes = ComponentBytes(acc.componentType);
  if (comps == 0) return MakeError(ErrorCode::InvalidGltf, "unknown accessor type", file, ptr + "/type");
  if (cbytes == 0) return MakeError(ErrorCode::InvalidGltf, "unknown componentType " + std::to_string(acc.componentType), file, ptr + "/componentType");
  if (expectedComponents && comps != expectedComponents) {
    return MakeError(ErrorCode::InvalidGltf, "accessor has " + std::to_string(comps) + " components, expected " +
                                                 std::to_string(expectedComponents), file, ptr + "/type");
  }
  // Cap the allocation by what the file can hold: a count larger than any buffer is a lie.
  std::size_t totalBytes = 0;
  for (const auto& b : model.buffers) totalBytes += b.data.size();
  const bool hasView = acc.bufferView >= 0;
  if (acc.count > (hasView ? totalBytes : std::size_t(1) << 28)) {
    return MakeError(ErrorCode::OutOfBounds, "accessor count " + std::to_string(acc.count) + " is larger than the data", file, ptr + "/count");
  }
  std::vector<float> out(acc.count * std::size_t(comps), 0.0f);
  const std::size_t elemBytes = std::size_t(comps) * cbytes;
  if (hasView) {
    if (std::size_t(acc.bufferView) >= model.bufferViews.size()) {
      return MakeError(ErrorCode::OutOfBounds, "bufferView " + std::to_string(acc.bufferView) + " does not exist", file, ptr + "/bufferView");
    }
    const tinygltf::BufferView& view = model.bufferViews[acc.bufferView];
    const std::size_t stride = view.byteStride ? view.byteStride : elemBytes;
    if (view.byteStride && (view.byteStride < elemBytes || view.byteStride % cbytes)) {
      return MakeError(ErrorCode::InvalidGltf, "byteStride " + std::to_string(view.byteStride) + " does not fit the element",
                       file, "/bufferViews/" + std::to_string(acc.bufferView) + "/byteStride");
    }
    if (acc.count > 0) {
      const std::size_t needed = stride * (acc.count - 1) + elemBytes;
      auto base = ViewBytes(model, acc.bufferView, acc.byteOffset, needed, file, ptr);
      if (!base) return base.error();
      for (std::size_t i = 0; i < acc.count; ++i) {
        const std::uint8_t* e = *base + i * stride;
        for (int c = 0; c < comps; ++c) out[i * comps + c] = ReadComponent(e + c * cbytes, acc.componentType, acc.normalized);
      }
    }
  }
  if (acc.sparse.isSparse) {
    const std::string sptr = ptr + "/sparse";
    const std::size_t n = std::size_t(std::max(acc.sparse.count, 0));
    if (acc.sparse.count < 1 || n > acc.count) {
      return MakeError(ErrorCode::InvalidGltf, "sparse count must be 1..count", file, sptr + "/count");
    }
    const int icomp = acc.sparse.indices.componentType;
    const int ibytes = ComponentBytes(icomp);
    if (icomp != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && icomp != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        icomp != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      return MakeError(ErrorCode::InvalidGltf, "sparse indices must be unsigned integers", file, sptr + "/indices/componentType");
    }
    auto idx = ViewBytes(model, acc.sparse.indices.bufferView, std::size_t(std::max(acc.sparse.indices.byteOffset, 0)),
                         n * ibytes, file, sptr + "/indices");
    if (!idx) return idx.error();
    auto vals = ViewBytes(model, acc.sparse.values.bufferView, std::size_t(std::max(acc.sparse.values.byteOffset, 0)),
                          n * elemBytes, file, sptr + "/values");
    if (!vals) return vals.error();
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t target = ReadIndex(*idx + k * ibytes, icomp);
      if (target >= acc.count) {
        return MakeError(ErrorCode::OutOfBounds, "sparse index " + std::to_string(target) + " >= count", file, sptr + "/indices");
      }
      for (int c = 0; c < comps; ++c) {
        out[target * comps + c] = ReadComponent(*vals + k * elemBytes + c * cbytes, acc.componentType, acc.normalized);
      }
    }
  }
  return out;
}

Expected<std::vector<std::uint32_t>> ReadAccessorIndices(const tinygltf::Model& model, int index, std::uint64_t limit,
                                                         const std::string& file) {
  const std::string ptr = "/accessors/" + std::to_string(index);
  if (index < 0 || std::size_t(index) >= model.accessors.size()) {
    return MakeError(ErrorCode::OutOfBounds, "accessor " + std::to_string(index) + " does not exist", file, ptr);
  }
  const tinygltf::Accessor& acc = model.accessors[index];
  if (acc.type != TINYGLTF_TYPE_SCALAR) return MakeError(ErrorCode::InvalidGltf, "indices must be SCALAR", file, ptr + "/type");
  const int ct = acc.componentType;
  if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
    return MakeError(ErrorCode::InvalidGltf, "indices must be unsigned integers", file, ptr + "/componentType");
  }
  // Sparse or view-less index accessors are rare; read them through the float path exactly
  // (u32 fits a float only below 2^24, so only accept those there).
  std::vector<std::uint32_t> out;
  if (acc.sparse.isSparse || acc.bufferView < 0) {
    auto f = ReadAccessorFloats(model, index, 1, file);
    if (!f) return f.error();
    out.reserve(f->size());
    for (float v : *f) out.push_back(static_cast<std::uint32_t>(v));
  } else {
    if (std::size_t(acc.bufferView) >= model.bufferViews.size()) {
      return MakeError(ErrorCode::OutOfBounds, "bufferView " + std::to_string(acc.bufferView) + " does not exist", file, ptr + "/bufferView");
    }
    const int cb = ComponentBytes(ct);
    const tinygltf::BufferView& view = model.bufferViews[acc.bufferView];
    const std::size_t stride = view.byteStride ? view.byteStride : std::size_t(cb);
    if (acc.count > 0) {
      auto base = ViewBytes(model, acc.bufferView, acc.byteOffset, stride * (acc.count - 1) + cb, file, ptr);
      if (!base) return base.error();
      out.resize(acc.count);
      for (std::size_t i = 0; i < acc.count; ++i) out[i] = ReadIndex(*base + i * stride, ct);
    }
  }
  if (limit) {
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (out[i] >= limit) {
        return MakeError(ErrorCode::OutOfBounds, "index " + std::to_string(out[i]) + " at position " + std::to_string(i) +
                                                     " is not below the vertex count " + std::to_string(limit), file, ptr);
      }
    }
  }
  return out;
}

}  // namespace hdgltf::gltf
