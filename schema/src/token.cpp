#include "hdgltf/schema/token.h"

#include <mutex>
#include <ostream>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <unordered_map>

namespace hdgltf {
namespace {

// Interned strings live for the life of the process (each its own allocation, so addresses
// stay put); the table is keyed by views of them, so a lookup builds no string.
struct TokenTable {
  std::shared_mutex mutex;
  std::unordered_map<std::string_view, const std::string*> strings;
};

TokenTable& Table() {
  static TokenTable* table = new TokenTable();  // never destroyed: tokens outlive statics
  return *table;
}

}  // namespace

Token::Token(std::string_view s) {
  if (s.empty()) return;
  TokenTable& t = Table();
  {
    std::shared_lock lock(t.mutex);
    auto it = t.strings.find(s);
    if (it != t.strings.end()) {
      _rep = it->second;
      return;
    }
  }
  std::unique_lock lock(t.mutex);
  auto it = t.strings.find(s);  // another thread may have added it meanwhile
  if (it == t.strings.end()) {
    const std::string* owned = new std::string(s);
    it = t.strings.emplace(std::string_view(*owned), owned).first;
  }
  _rep = it->second;
}

std::size_t Token::InternedCount() {
  TokenTable& t = Table();
  std::shared_lock lock(t.mutex);
  return t.strings.size();
}

const std::string& Token::EmptyString() {
  static const std::string* empty = new std::string();
  return *empty;
}

std::ostream& operator<<(std::ostream& os, const Token& t) { return os << t.GetString(); }

}  // namespace hdgltf
