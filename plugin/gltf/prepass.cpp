#include "prepass.h"

#include <cctype>
#include <cstring>
#include <filesystem>
#include <regex>

namespace hdgltf::gltf {
namespace fs = std::filesystem;

namespace {
std::uint32_t U32(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
Error GlbError(const std::string& message, const std::string& file) {
  return MakeError(ErrorCode::InvalidGltf, "invalid GLB container: " + message, file);
}
}  // namespace

Expected<Prepass> ParseForPrepass(const std::vector<std::uint8_t>& bytes, bool binary, const std::string& file) {
  Prepass p;
  std::string text;
  if (binary) {
    // §4.4: 12-byte header (magic, version 2, total length), then chunks of (length, type,
    // data), each 4-byte aligned: JSON first, then optionally BIN; unknown chunks are skipped.
    if (bytes.size() < 12) return GlbError("shorter than its 12-byte header", file);
    if (U32(bytes, 4) != 2) return GlbError("version " + std::to_string(U32(bytes, 4)) + " is not 2", file);
    if (U32(bytes, 8) != bytes.size()) {
      return GlbError("header says " + std::to_string(U32(bytes, 8)) + " bytes, the file has " + std::to_string(bytes.size()), file);
    }
    if (bytes.size() < 20) return GlbError("no JSON chunk", file);
    const std::uint32_t jsonLength = U32(bytes, 12);
    if (U32(bytes, 16) != 0x4E4F534Au) return GlbError("the first chunk is not JSON", file);
    if (jsonLength == 0) return GlbError("the JSON chunk is empty", file);
    if (jsonLength > bytes.size() - 20) {
      return GlbError("JSON chunk length " + std::to_string(jsonLength) + " runs past the end of the file", file);
    }
    if (jsonLength % 4 != 0) return GlbError("JSON chunk length " + std::to_string(jsonLength) + " is not a multiple of 4", file);
    text.assign(reinterpret_cast<const char*>(bytes.data()) + 20, jsonLength);
    std::size_t at = 20 + std::size_t(jsonLength);
    for (int chunk = 1; at < bytes.size(); ++chunk) {
      if (bytes.size() - at < 8) return GlbError("truncated chunk header at byte " + std::to_string(at), file);
      const std::uint32_t length = U32(bytes, at), type = U32(bytes, at + 4);
      if (length > bytes.size() - at - 8) {
        return GlbError("chunk " + std::to_string(chunk) + " length " + std::to_string(length) + " runs past the end of the file", file);
      }
      if (length % 4 != 0) return GlbError("chunk " + std::to_string(chunk) + " length " + std::to_string(length) + " is not a multiple of 4", file);
      if (type == 0x004E4942u && chunk == 1) {
        p.glbBin.assign(bytes.begin() + std::ptrdiff_t(at + 8), bytes.begin() + std::ptrdiff_t(at + 8 + length));
        p.hasBin = true;
      }
      at += 8 + std::size_t(length);
    }
  } else {
    text.assign(bytes.begin(), bytes.end());
  }
  p.json = nlohmann::json::parse(text, nullptr, false);
  return p;
}

std::string PointerForTinygltfError(const std::string& message, const nlohmann::json& j) {
  if (!j.is_object()) return {};
  static const std::regex indexed(R"re((accessor|bufferView|buffer|image|texture|material|mesh|node|sampler|skin|camera|scene|animation)s?\[\s*"?(\d+)"?\s*\])re");
  std::smatch m;
  if (std::regex_search(message, m, indexed)) return "/" + m[1].str() + "s/" + m[2].str();
  // A file that cannot be read: the buffer or image whose uri names it.
  static const std::regex missing(R"re((?:File not found|Failed to load external 'uri'|File read error)[^:]*:\s*(.+?)\s*(?:$|\n|:))re");
  if (std::regex_search(message, m, missing)) {
    const std::string name = m[1].str();
    for (const char* array : {"buffers", "images"}) {
      auto it = j.find(array);
      if (it == j.end() || !it->is_array()) continue;
      for (std::size_t i = 0; i < it->size(); ++i) {
        const auto& e = (*it)[i];
        if (e.is_object() && e.contains("uri") && e["uri"].is_string() && PercentDecode(e["uri"].get<std::string>()) == name) {
          return "/" + std::string(array) + "/" + std::to_string(i) + "/uri";
        }
      }
    }
  }
  if (message.find("'uri' is missing") != std::string::npos) {
    auto it = j.find("buffers");
    for (std::size_t i = 0; it != j.end() && it->is_array() && i < it->size(); ++i) {
      if ((*it)[i].is_object() && !(*it)[i].contains("uri")) return "/buffers/" + std::to_string(i);
    }
  }
  if (message.find("\"asset\"") != std::string::npos) return "/asset";
  if (message.find("byteLength") != std::string::npos) {
    for (const char* array : {"buffers", "bufferViews"}) {
      auto it = j.find(array);
      for (std::size_t i = 0; it != j.end() && it->is_array() && i < it->size(); ++i) {
        const auto& e = (*it)[i];
        if (!e.is_object() || !e.contains("byteLength") || !e["byteLength"].is_number_integer() || e["byteLength"].get<std::int64_t>() <= 0) {
          return "/" + std::string(array) + "/" + std::to_string(i) + "/byteLength";
        }
      }
    }
  }
  if (message.find("primitive indices accessor") != std::string::npos) {
    const std::size_t accessors = j.contains("accessors") && j["accessors"].is_array() ? j["accessors"].size() : 0;
    auto meshes = j.find("meshes");
    for (std::size_t mi = 0; meshes != j.end() && meshes->is_array() && mi < meshes->size(); ++mi) {
      const auto& prims = (*meshes)[mi].value("primitives", nlohmann::json::array());
      for (std::size_t pi = 0; pi < prims.size(); ++pi) {
        if (prims[pi].contains("indices") && prims[pi]["indices"].is_number_integer() &&
            (prims[pi]["indices"].get<std::int64_t>() < 0 || std::size_t(prims[pi]["indices"].get<std::int64_t>()) >= accessors)) {
          return "/meshes/" + std::to_string(mi) + "/primitives/" + std::to_string(pi) + "/indices";
        }
      }
    }
  }
  return {};
}

// Security (docs/architecture.md): a buffer or image URI must be a data: URI or a relative
// path that stays inside the asset's directory. Checked on the JSON before tinygltf resolves
// anything, so the error can name the exact pointer.
std::string PercentDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += char(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}
std::string UriProblem(const std::string& raw) {
  if (raw.rfind("data:", 0) == 0) return {};
  const std::string uri = PercentDecode(raw);
  const auto colon = uri.find(':'), slash = uri.find('/');
  if (colon != std::string::npos && (slash == std::string::npos || colon < slash)) return "has a scheme other than data:";
  if (!uri.empty() && (uri[0] == '/' || uri[0] == '\\')) return "is an absolute path";
  const fs::path normal = fs::path(uri).lexically_normal();
  if (!normal.empty() && *normal.begin() == "..") return "leaves the asset's directory";
  return {};
}
std::optional<Error> CheckUris(const nlohmann::json& j, const std::string& file) {
  if (j.is_discarded() || !j.is_object()) return std::nullopt;  // tinygltf reports the syntax error
  for (const char* array : {"buffers", "images"}) {
    auto it = j.find(array);
    if (it == j.end() || !it->is_array()) continue;
    for (std::size_t i = 0; i < it->size(); ++i) {
      const auto& e = (*it)[i];
      if (!e.is_object() || !e.contains("uri") || !e["uri"].is_string()) continue;
      const std::string uri = e["uri"].get<std::string>();
      if (const std::string why = UriProblem(uri); !why.empty()) {
        return MakeError(ErrorCode::FileRead, "refusing URI '" + uri.substr(0, 200) + "': outside the asset's directory (it " + why +
                         "; only data: URIs and relative paths inside it are read)", file,
                         "/" + std::string(array) + "/" + std::to_string(i) + "/uri");
      }
    }
  }
  return std::nullopt;
}


}  // namespace hdgltf::gltf
