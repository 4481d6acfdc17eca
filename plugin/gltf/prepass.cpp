#include "prepass.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <string_view>

namespace hdgltf::gltf {
namespace fs = std::filesystem;

namespace {
Error GlbError(const std::string& message, const std::string& file) {
  return MakeError(ErrorCode::InvalidGltf, "invalid GLB container: " + message, file);
}
}  // namespace

namespace {
using ReadAt = std::function<bool(std::uint64_t offset, std::size_t size, std::uint8_t* out)>;

// §4.4: 12-byte header (magic, version 2, total length), then chunks of (length, type,
// data), each 4-byte aligned: JSON first, then optionally BIN; unknown chunks are skipped.
// Only the JSON and BIN chunks are read, each into its own buffer.
Expected<Prepass> SplitGlb(std::uint64_t fileSize, const ReadAt& read, const std::string& file) {
  Prepass p;
  std::uint8_t head[20];
  if (fileSize < 12 || !read(0, 12, head)) return GlbError("shorter than its 12-byte header", file);
  std::uint32_t version = 0, total = 0;
  std::memcpy(&version, head + 4, 4);
  std::memcpy(&total, head + 8, 4);
  if (version != 2) return GlbError("version " + std::to_string(version) + " is not 2", file);
  if (total > fileSize) return GlbError("header says " + std::to_string(total) + " bytes, the file has " + std::to_string(fileSize), file);
  if (total < fileSize) {
    // The container ends at its length (§4.4): what follows is not part of the asset.
    p.warnings.push_back("the file has " + std::to_string(fileSize - total) + " bytes after the GLB's length (" +
                         std::to_string(total) + "); they are ignored");
    fileSize = total;
  }
  if (fileSize < 20 || !read(12, 8, head + 12)) return GlbError("no JSON chunk", file);
  std::uint32_t jsonLength = 0, jsonType = 0;
  std::memcpy(&jsonLength, head + 12, 4);
  std::memcpy(&jsonType, head + 16, 4);
  if (jsonType != 0x4E4F534Au) return GlbError("the first chunk is not JSON", file);
  if (jsonLength == 0) return GlbError("the JSON chunk is empty", file);
  if (jsonLength > fileSize - 20) return GlbError("JSON chunk length " + std::to_string(jsonLength) + " runs past the end of the file", file);
  if (jsonLength % 4 != 0) return GlbError("JSON chunk length " + std::to_string(jsonLength) + " is not a multiple of 4", file);
  std::string text(jsonLength, '\0');
  if (!read(20, jsonLength, reinterpret_cast<std::uint8_t*>(text.data()))) return GlbError("cannot read the JSON chunk", file);
  std::uint64_t at = 20 + std::uint64_t(jsonLength);
  for (int chunk = 1; at < fileSize; ++chunk) {
    std::uint8_t ch[8];
    if (fileSize - at < 8 || !read(at, 8, ch)) return GlbError("truncated chunk header at byte " + std::to_string(at), file);
    std::uint32_t length = 0, type = 0;
    std::memcpy(&length, ch, 4);
    std::memcpy(&type, ch + 4, 4);
    if (length > fileSize - at - 8) {
      return GlbError("chunk " + std::to_string(chunk) + " length " + std::to_string(length) + " runs past the end of the file", file);
    }
    if (length % 4 != 0) return GlbError("chunk " + std::to_string(chunk) + " length " + std::to_string(length) + " is not a multiple of 4", file);
    if (type == 0x004E4942u && chunk == 1) {
      p.glbBin.resize(length);
      if (length && !read(at + 8, length, p.glbBin.data())) return GlbError("cannot read the BIN chunk", file);
      p.hasBin = true;
    }
    at += 8 + std::uint64_t(length);
  }
  NormalizeIntegerFloats(text);
  p.json = nlohmann::json::parse(text, nullptr, false);
  return p;
}

// Properties the glTF 2.0 schema (and the ratified extensions' schemas) type as integers or
// arrays of integers; the values of `attributes` objects and of morph `targets` are indices.
bool IsIntegerProperty(std::string_view key) {
  static const char* const kKeys[] = {"bufferView", "buffer", "byteOffset", "byteLength", "byteStride", "componentType", "count",
                                      "target", "mode", "material", "indices", "mesh", "skin", "camera", "scene", "source",
                                      "sampler", "index", "texCoord", "input", "output", "node", "inverseBindMatrices",
                                      "skeleton", "magFilter", "minFilter", "wrapS", "wrapT", "light"};
  for (const char* k : kKeys) {
    if (key == k) return true;
  }
  return false;
}
bool IsIntegerArray(std::string_view key) { return key == "children" || key == "nodes" || key == "joints" || key == "variants"; }
}  // namespace

std::size_t NormalizeIntegerFloats(std::string& json) {
  struct Frame {
    bool object;
    bool extras;          // inside an extras value: left as written
    bool allInteger;      // an attributes object (or a morph target): every value an index
    bool integerArray;    // children, nodes, joints, variants
    std::string_view by;  // the key whose value this is ("" for an array element)
  };
  std::vector<Frame> stack;
  std::string_view key;      // the last object key seen
  bool expectKey = false;    // in an object, before a key
  std::string out;           // built only once a number is rewritten
  std::size_t copied = 0, rewritten = 0;
  const std::size_t n = json.size();
  for (std::size_t i = 0; i < n;) {
    const char c = json[i];
    if (c == '"') {
      std::size_t j = i + 1;
      while (j < n && json[j] != '"') j += json[j] == '\\' ? 2 : 1;
      if (expectKey && !stack.empty() && stack.back().object) {
        key = std::string_view(json).substr(i + 1, std::min(j, n) - i - 1);
        expectKey = false;
      }
      i = j + 1;
    } else if (c == '{' || c == '[') {
      const bool keyed = !stack.empty() && stack.back().object;
      const bool inArray = !stack.empty() && !stack.back().object;
      Frame f{c == '{', !stack.empty() && (stack.back().extras || (keyed && key == "extras")), false, false,
              keyed ? key : std::string_view()};
      if (!f.extras && f.object) f.allInteger = f.by == "attributes" || (inArray && stack.back().by == "targets");
      if (!f.extras && !f.object) f.integerArray = IsIntegerArray(f.by);
      stack.push_back(f);
      expectKey = f.object;
      ++i;
    } else if (c == '}' || c == ']') {
      if (!stack.empty()) stack.pop_back();
      expectKey = false;
      ++i;
    } else if (c == ',') {
      expectKey = !stack.empty() && stack.back().object;
      ++i;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      std::size_t j = i + 1;
      bool fractional = false;
      while (j < n && (std::isdigit(static_cast<unsigned char>(json[j])) || json[j] == '.' || json[j] == 'e' || json[j] == 'E' || json[j] == '+' ||
                       json[j] == '-')) {
        fractional = fractional || json[j] == '.' || json[j] == 'e' || json[j] == 'E';
        ++j;
      }
      const Frame* f = stack.empty() ? nullptr : &stack.back();
      const bool wanted = f && !f->extras && (f->object ? (f->allInteger || IsIntegerProperty(key)) : f->integerArray);
      if (fractional && wanted) {
        const std::string number = json.substr(i, j - i);
        char* end = nullptr;
        const double v = std::strtod(number.c_str(), &end);
        if (end == number.c_str() + number.size() && std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 9.0e15) {
          out.append(json, copied, i - copied);
          out += std::to_string(static_cast<long long>(v));
          copied = j;
          ++rewritten;
        }
      }
      i = j;
    } else {
      ++i;
    }
  }
  if (rewritten) {
    out.append(json, copied, std::string::npos);
    json.swap(out);
  }
  return rewritten;
}


Expected<Prepass> ParseForPrepass(const std::vector<std::uint8_t>& bytes, bool binary, const std::string& file) {
  if (binary) {
    return SplitGlb(bytes.size(), [&](std::uint64_t offset, std::size_t size, std::uint8_t* out) {
      if (offset + size > bytes.size()) return false;
      std::memcpy(out, bytes.data() + offset, size);
      return true;
    }, file);
  }
  Prepass p;
  p.json = nlohmann::json::parse(bytes.begin(), bytes.end(), nullptr, false);
  return p;
}

Expected<Prepass> ReadGlbFile(const std::string& path, std::uint64_t fileSize, const std::string& file) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return MakeError(ErrorCode::FileRead, "cannot read file", file);
  return SplitGlb(fileSize, [&](std::uint64_t offset, std::size_t size, std::uint8_t* out) {
    f.seekg(std::streamoff(offset));
    return bool(f.read(reinterpret_cast<char*>(out), std::streamsize(size)));
  }, file);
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
