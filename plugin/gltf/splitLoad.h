#pragma once
// Loading a large glTF document with tinygltf on every core.
//
// tinygltf parses one document on one thread, and for a scene of 10^5..10^6 nodes that parse
// is the largest single cost of a load. Its parsers for `nodes` and `materials` elements read
// nothing but the element itself (no other array, no file, no post-pass), so those two arrays
// can be parsed by tinygltf itself in chunks, on other threads: each chunk becomes a small
// document of its own (`{"asset":{"version":"2.0"},"nodes":[...]}`), and the rest of the asset,
// with those arrays emptied, loads on the calling thread as it did. The elements are then
// joined in order. The result equals a whole-document load (tests compare the models);
// anything unusual (the arrays not found plainly, a chunk that fails or warns, the rest failing)
// loads the whole document instead, so messages stay tinygltf's own.
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tinygltf {
class Model;
class TinyGLTF;
}  // namespace tinygltf

namespace hdgltf::gltf {

/// Where a top-level member's value lies in a JSON document's text; for an array whose
/// elements were asked for, also each element.
struct ArrayElements {
  std::string member;         // "nodes"
  std::size_t begin = 0;      // the value's first byte ('[' for an array) .. one past its last
  std::size_t end = 0;
  bool isArray = false;
  std::vector<std::size_t> starts;  // each element's first byte, in order
  std::vector<std::size_t> ends;    // one past each element's last byte
};

/// The top-level members named in `members` of the JSON object `text`, found by a lexical
/// scan (strings, escapes and nesting honoured; values are not parsed); arrays have their
/// elements listed when `elements` is set. nullopt where the text is not a plain object of
/// members (a syntax error, a key with an escape, a member named twice): the caller then
/// parses the whole document and lets the parser report it. Absent members are left out.
std::optional<std::vector<ArrayElements>> ScanTopLevelMembers(std::string_view text, const std::vector<std::string>& members,
                                                              bool elements);

/// ScanTopLevelMembers with elements, keeping only the members whose value is an array.
std::optional<std::vector<ArrayElements>> FindTopLevelArrays(std::string_view text, const std::vector<std::string>& members);

struct SplitLoadOptions {
  std::size_t minElements = 8192;     // arrays shorter than this are parsed with the rest
  std::size_t elementsPerChunk = 32768;
  /// Called before a split that failed is retried as one document: undo what the loader's
  /// callbacks stored for the rest (encoded images).
  std::function<void()> beforeWholeLoad;
};

struct SplitLoadStats {
  bool split = false;     // the arrays were parsed in chunks
  bool fellBack = false;  // a split was tried and the whole document loaded instead
  std::size_t chunks = 0;
};

/// LoadASCIIFromString through `loader` (its file and image callbacks serve the rest of the
/// document; chunks read no files), with `nodes` and `materials` parsed in parallel chunks
/// when they are long enough. Same contract as tinygltf's call.
bool LoadAsciiSplit(tinygltf::TinyGLTF& loader, tinygltf::Model* model, std::string* err, std::string* warn,
                    const std::string& text, const std::string& baseDir, const SplitLoadOptions& options = {},
                    SplitLoadStats* stats = nullptr);

}  // namespace hdgltf::gltf
