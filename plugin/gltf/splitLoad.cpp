#include "splitLoad.h"

#include <algorithm>
#include <exception>
#include <iterator>
#include <utility>

#include <tbb/task_group.h>
#include <tiny_gltf.h>

namespace hdgltf::gltf {
namespace {

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// A lexical walk over JSON text: it finds where values begin and end, and leaves checking
// them to the parser that reads them afterwards.
struct Scanner {
  std::string_view s;
  std::size_t i = 0;

  bool AtEnd() const { return i >= s.size(); }
  char Peek() const { return s[i]; }
  void SkipSpace() {
    while (i < s.size() && IsSpace(s[i])) ++i;
  }
  // At a '"': moves past the closing quote. `escaped` is set when the string has an escape.
  bool String(bool* escaped) {
    ++i;
    while (i < s.size()) {
      const char c = s[i++];
      if (c == '"') return true;
      if (c == '\\') {
        if (escaped) *escaped = true;
        if (i >= s.size()) return false;
        ++i;
      }
    }
    return false;
  }
  // Past one value: a string, a nested object or array (brackets counted), or a scalar.
  bool Value() {
    if (AtEnd()) return false;
    const char c = Peek();
    if (c == '"') return String(nullptr);
    if (c == '{' || c == '[') {
      std::size_t depth = 0;
      while (i < s.size()) {
        const char d = s[i];
        if (d == '"') {
          if (!String(nullptr)) return false;
          continue;
        }
        ++i;
        if (d == '{' || d == '[') {
          ++depth;
        } else if (d == '}' || d == ']') {
          if (--depth == 0) return true;
        }
      }
      return false;
    }
    const std::size_t start = i;
    while (i < s.size() && s[i] != ',' && s[i] != '}' && s[i] != ']' && !IsSpace(s[i])) ++i;
    return i > start;
  }
  bool Elements(ArrayElements& out) {
    out.begin = i;
    ++i;  // '['
    SkipSpace();
    if (!AtEnd() && Peek() == ']') {
      out.end = ++i;
      return true;
    }
    while (true) {
      const std::size_t start = i;
      if (!Value()) return false;
      out.starts.push_back(start);
      out.ends.push_back(i);
      SkipSpace();
      if (AtEnd()) return false;
      if (Peek() == ',') {
        ++i;
        SkipSpace();
        continue;
      }
      if (Peek() != ']') return false;
      out.end = ++i;
      return true;
    }
  }
};

bool DenyExists(const std::string&, void*) { return false; }
std::string KeepPath(const std::string& path, void*) { return path; }
bool DenyRead(std::vector<unsigned char>*, std::string* err, const std::string& path, void*) {
  if (err) *err += "a split chunk reads no files: " + path + "\n";
  return false;
}
bool DenyWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "a split chunk writes no files\n";
  return false;
}

struct Chunk {
  const ArrayElements* array = nullptr;
  std::size_t first = 0, last = 0;  // element range [first, last)
  tinygltf::Model model;
  bool ok = false;
};

}  // namespace

std::optional<std::vector<ArrayElements>> ScanTopLevelMembers(std::string_view text, const std::vector<std::string>& members,
                                                              bool elements) {
  Scanner sc{text};
  std::vector<ArrayElements> found;
  std::vector<bool> seen(members.size(), false);
  sc.SkipSpace();
  if (sc.AtEnd() || sc.Peek() != '{') return std::nullopt;
  ++sc.i;
  sc.SkipSpace();
  if (!sc.AtEnd() && sc.Peek() == '}') return found;
  while (true) {
    sc.SkipSpace();
    if (sc.AtEnd() || sc.Peek() != '"') return std::nullopt;
    const std::size_t keyStart = sc.i + 1;
    bool escaped = false;
    if (!sc.String(&escaped) || escaped) return std::nullopt;  // an escaped key could spell any member
    const std::string_view key = text.substr(keyStart, sc.i - 1 - keyStart);
    sc.SkipSpace();
    if (sc.AtEnd() || sc.Peek() != ':') return std::nullopt;
    ++sc.i;
    sc.SkipSpace();
    const auto m = std::find(members.begin(), members.end(), key);
    if (m != members.end()) {
      const std::size_t k = std::size_t(m - members.begin());
      if (seen[k]) return std::nullopt;  // the parser keeps the last of two: not ours to guess
      seen[k] = true;
      ArrayElements a;
      a.member = *m;
      a.isArray = !sc.AtEnd() && sc.Peek() == '[';
      if (a.isArray && elements) {
        if (!sc.Elements(a)) return std::nullopt;
      } else {
        a.begin = sc.i;
        if (!sc.Value()) return std::nullopt;
        a.end = sc.i;
      }
      found.push_back(std::move(a));
    } else if (!sc.Value()) {
      return std::nullopt;
    }
    sc.SkipSpace();
    if (sc.AtEnd()) return std::nullopt;
    if (sc.Peek() == ',') {
      ++sc.i;
      continue;
    }
    if (sc.Peek() != '}') return std::nullopt;
    return found;
  }
}

std::optional<std::vector<ArrayElements>> FindTopLevelArrays(std::string_view text, const std::vector<std::string>& members) {
  auto found = ScanTopLevelMembers(text, members, true);
  if (!found) return found;
  found->erase(std::remove_if(found->begin(), found->end(), [](const ArrayElements& a) { return !a.isArray; }), found->end());
  return found;
}

bool LoadAsciiSplit(tinygltf::TinyGLTF& loader, tinygltf::Model* model, std::string* err, std::string* warn,
                    const std::string& text, const std::string& baseDir, const SplitLoadOptions& options,
                    SplitLoadStats* stats) {
  SplitLoadStats local;
  SplitLoadStats& st = stats ? *stats : local;
  st = {};
  auto whole = [&] { return loader.LoadASCIIFromString(model, err, warn, text.data(), unsigned(text.size()), baseDir); };

  std::optional<std::vector<ArrayElements>> found;
  if (text.size() >= options.minElements * 8) found = FindTopLevelArrays(text, {"nodes", "materials"});
  if (!found) return whole();
  std::vector<ArrayElements> arrays;
  for (ArrayElements& a : *found) {
    if (a.starts.size() >= options.minElements) arrays.push_back(std::move(a));
  }
  if (arrays.empty()) return whole();
  std::sort(arrays.begin(), arrays.end(), [](const ArrayElements& a, const ArrayElements& b) { return a.begin < b.begin; });

  // The rest of the document, those arrays emptied.
  std::string rest;
  rest.reserve(text.size());
  std::size_t at = 0;
  for (const ArrayElements& a : arrays) {
    rest.append(text, at, a.begin - at).append("[]");
    at = a.end;
  }
  rest.append(text, at, std::string::npos);

  const std::size_t perChunk = std::max<std::size_t>(1, options.elementsPerChunk);
  std::vector<Chunk> chunks;
  for (const ArrayElements& a : arrays) {
    for (std::size_t first = 0; first < a.starts.size(); first += perChunk) {
      Chunk c;
      c.array = &a;
      c.first = first;
      c.last = std::min(a.starts.size(), first + perChunk);
      chunks.push_back(std::move(c));
    }
  }
  st.split = true;
  st.chunks = chunks.size();

  tbb::task_group group;
  for (Chunk& c : chunks) {
    group.run([&text, &c] {
      const ArrayElements& a = *c.array;
      std::string doc = "{\"asset\":{\"version\":\"2.0\"},\"" + a.member + "\":[";
      doc.append(text, a.starts[c.first], a.ends[c.last - 1] - a.starts[c.first]).append("]}");
      // tinygltf clears the model's arrays before it fills them (capacity stays): one
      // allocation for the chunk's elements instead of a doubling series of them.
      if (a.member == "nodes") c.model.nodes.reserve(c.last - c.first);
      else c.model.materials.reserve(c.last - c.first);
      tinygltf::TinyGLTF chunkLoader;
      chunkLoader.SetFsCallbacks({&DenyExists, &KeepPath, &DenyRead, &DenyWrite, nullptr});
      std::string chunkErr, chunkWarn;
      try {
        c.ok = chunkLoader.LoadASCIIFromString(&c.model, &chunkErr, &chunkWarn, doc.data(), unsigned(doc.size()), "") &&
               chunkErr.empty() && chunkWarn.empty();
      } catch (...) {
        c.ok = false;
      }
      const std::size_t parsed = a.member == "nodes" ? c.model.nodes.size() : c.model.materials.size();
      c.ok = c.ok && parsed == c.last - c.first;
    });
  }
  bool restOk = false;
  std::exception_ptr restError;
  try {
    restOk = loader.LoadASCIIFromString(model, err, warn, rest.data(), unsigned(rest.size()), baseDir);
  } catch (...) {
    restError = std::current_exception();
  }
  group.wait();
  std::string().swap(rest);
  const bool chunksOk = std::all_of(chunks.begin(), chunks.end(), [](const Chunk& c) { return c.ok; });
  if (!restOk || restError || !chunksOk) {
    // tinygltf's own verdict and message, on the document as written.
    st.fellBack = true;
    *model = tinygltf::Model();
    if (err) err->clear();
    if (warn) warn->clear();
    if (options.beforeWholeLoad) options.beforeWholeLoad();
    return whole();
  }
  for (const ArrayElements& a : arrays) {
    if (a.member == "nodes") {
      model->nodes.reserve(a.starts.size());
    } else {
      model->materials.reserve(a.starts.size());
    }
  }
  for (Chunk& c : chunks) {
    if (c.array->member == "nodes") {
      std::move(c.model.nodes.begin(), c.model.nodes.end(), std::back_inserter(model->nodes));
    } else {
      std::move(c.model.materials.begin(), c.model.materials.end(), std::back_inserter(model->materials));
    }
  }
  return true;
}

}  // namespace hdgltf::gltf
