// The validation pass: the GLB container's rules (§4.4), in the official validator's codes.
#include "validator.h"

#include <cstdio>
#include <cstring>

namespace hdgltf::gltf {
namespace {

constexpr std::uint32_t kJson = 0x4E4F534Au, kBin = 0x004E4942u;

std::string ChunkName(std::uint32_t type) {
  if (type == kJson) return "JSON";
  if (type == kBin) return "BIN";
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%08x", type);
  return hex;
}

}  // namespace

std::vector<Diagnostic> ValidateGlb(std::uint64_t fileSize, const ByteReader& read, const std::string& file) {
  std::vector<Diagnostic> out;
  auto add = [&](Severity s, const char* code, const std::string& message, const std::string& pointer = {}) {
    out.push_back({s, message, file, pointer, code});
  };
  std::uint8_t head[12];
  if (fileSize < 12 || !read(0, 12, head)) {
    add(Severity::Error, "GLB_UNEXPECTED_END_OF_HEADER", "unexpected end of header: the file has " + std::to_string(fileSize) + " bytes, a GLB header 12");
    return out;
  }
  std::uint32_t magic = 0, version = 0, length = 0;
  std::memcpy(&magic, head, 4);
  std::memcpy(&version, head + 4, 4);
  std::memcpy(&length, head + 8, 4);
  if (magic != 0x46546C67u) {
    add(Severity::Error, "GLB_INVALID_MAGIC", "invalid GLB magic value (" + ChunkName(magic) + ")");
    return out;
  }
  if (version != 2) {
    add(Severity::Error, "GLB_INVALID_VERSION", "invalid GLB version value " + std::to_string(version));
    return out;
  }
  if (length < 20) {
    add(Severity::Error, "GLB_LENGTH_TOO_SMALL", "declared GLB length (" + std::to_string(length) + ") is too small");
    return out;
  }
  std::uint64_t end = length;
  if (length > fileSize) {
    add(Severity::Error, "GLB_LENGTH_MISMATCH", "declared length (" + std::to_string(length) + ") does not match GLB length (" +
                                                    std::to_string(fileSize) + ")");
    end = fileSize;
  } else if (length < fileSize) {
    add(Severity::Warning, "GLB_EXTRA_DATA", "extra data after the end of GLB stream: " + std::to_string(fileSize - length) + " bytes");
  }
  std::string jsonText;
  bool haveJson = false, haveBin = false;
  std::uint64_t binLength = 0;
  std::uint64_t at = 12;
  for (int chunk = 0; at < end; ++chunk) {
    std::uint8_t ch[8];
    if (end - at < 8 || !read(at, 8, ch)) {
      add(Severity::Error, "GLB_UNEXPECTED_END_OF_CHUNK_HEADER", "unexpected end of chunk header at byte " + std::to_string(at));
      break;
    }
    std::uint32_t size = 0, type = 0;
    std::memcpy(&size, ch, 4);
    std::memcpy(&type, ch + 4, 4);
    const std::string name = ChunkName(type);
    if (size % 4) add(Severity::Error, "GLB_CHUNK_LENGTH_UNALIGNED", "length of " + name + " chunk is not aligned to 4-byte boundaries");
    if (size > end - at - 8) {
      add(Severity::Error, size > length - at - 8 ? "GLB_CHUNK_TOO_BIG" : "GLB_UNEXPECTED_END_OF_CHUNK_DATA",
          "chunk (" + name + ") length (" + std::to_string(size) + ") does not fit total GLB length");
      break;
    }
    if (chunk == 0 && type != kJson) add(Severity::Error, "GLB_UNEXPECTED_FIRST_CHUNK", "first chunk must be of JSON type; found " + name + " instead");
    if (type == kJson) {
      if (haveJson) {
        add(Severity::Error, "GLB_DUPLICATE_CHUNK", "chunk of type JSON has already been used");
      } else {
        haveJson = true;
        if (size == 0) add(Severity::Error, "GLB_EMPTY_CHUNK", "chunk (JSON) cannot have zero length");
        jsonText.resize(size);
        if (size && !read(at + 8, size, reinterpret_cast<std::uint8_t*>(jsonText.data()))) jsonText.clear();
      }
    } else if (type == kBin) {
      if (haveBin) {
        add(Severity::Error, "GLB_DUPLICATE_CHUNK", "chunk of type BIN has already been used");
      } else {
        haveBin = true;
        binLength = size;
        if (chunk != 1) add(Severity::Error, "GLB_UNEXPECTED_BIN_CHUNK", "BIN chunk must be the second chunk");
        if (size == 0) add(Severity::Info, "GLB_EMPTY_BIN_CHUNK", "empty BIN chunk should be omitted");
      }
    } else {
      add(Severity::Warning, "GLB_UNKNOWN_CHUNK_TYPE", "unknown GLB chunk type: " + name);
    }
    at += 8 + std::uint64_t(size);
  }
  if (!haveJson) return out;
  const nlohmann::json gltf = nlohmann::json::parse(jsonText, nullptr, false);
  if (!gltf.is_object()) return out;  // the document's own rules report it
  const auto buffers = gltf.find("buffers");
  for (std::size_t i = 0; buffers != gltf.end() && buffers->is_array() && i < buffers->size(); ++i) {
    const nlohmann::json& b = (*buffers)[i];
    if (!b.is_object()) continue;
    const std::string ptr = "/buffers/" + std::to_string(i);
    const auto uri = b.find("uri");
    if (uri != b.end() && uri->is_string() && uri->get<std::string>().rfind("data:", 0) == 0) {
      add(Severity::Warning, "DATA_URI_GLB", "data URI is used in GLB container", ptr + "/uri");
    }
    if (i != 0 || uri != b.end()) continue;
    // Buffer 0 without uri is the BIN chunk.
    if (!haveBin) {
      add(Severity::Error, "BUFFER_MISSING_GLB_DATA", "buffer refers to an unresolved GLB binary chunk", ptr);
      continue;
    }
    const auto declared = b.find("byteLength");
    if (declared == b.end() || !declared->is_number()) continue;
    const double bytes = declared->get<double>();
    if (double(binLength) < bytes) {
      add(Severity::Error, "BUFFER_BYTE_LENGTH_MISMATCH", "actual data byte length (" + std::to_string(binLength) +
                                                              ") is less than the declared buffer byte length (" + declared->dump() + ")",
          ptr + "/byteLength");
    } else if (double(binLength) > bytes + 3) {
      add(Severity::Warning, "BUFFER_GLB_CHUNK_TOO_BIG", "GLB-stored BIN chunk contains " + std::to_string(binLength - std::uint64_t(bytes)) +
                                                            " extra padding byte(s)", ptr + "/byteLength");
    }
  }
  return out;
}

}  // namespace hdgltf::gltf
