#include "hdgltf/schema/token.h"

#include <mutex>
#include <ostream>
#include <shared_mutex>
#include <unordered_set>

namespace hdgltf {
namespace {

// Interned strings live for the life of the process; node-based set keeps addresses stable.
struct TokenTable {
  std::shared_mutex mutex;
  std::unordered_set<std::string> strings;
};

TokenTable& Table() {
  static TokenTable* table = new TokenTable();  // never destroyed: tokens outlive statics
  return *table;
}

}  // namespace

Token::Token(std::string_view s) {
  if (s.empty()) return;
  TokenTable& t = Table();
  const std::string key(s);
  {
    std::shared_lock lock(t.mutex);
    auto it = t.strings.find(key);
    if (it != t.strings.end()) {
      _rep = &*it;
      return;
    }
  }
  std::unique_lock lock(t.mutex);
  _rep = &*t.strings.insert(key).first;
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
