#include "hdgltf/schema/token.h"

#include <functional>
#include <mutex>
#include <ostream>
#include <shared_mutex>
#include <string>
#include <string_view>

#include "internTable.h"

namespace hdgltf {
namespace {

// Interned strings live for the life of the process (each its own allocation, so addresses
// stay put); the table is keyed by views of them, so a lookup builds no string.
struct ViewEq {
  bool operator()(std::string_view a, std::string_view b) const { return a == b; }
};
struct TokenTable {
  std::shared_mutex mutex;
  detail::InternTable<std::string_view, const std::string, ViewEq> strings;
};

TokenTable& Table() {
  static TokenTable* table = new TokenTable();  // never destroyed: tokens outlive statics
  return *table;
}

}  // namespace

Token::Token(std::string_view s) {
  if (s.empty()) return;
  TokenTable& t = Table();
  const std::size_t hash = std::hash<std::string_view>()(s);
  {
    std::shared_lock lock(t.mutex);
    if (const std::string* found = t.strings.Find(s, hash)) {
      _rep = found;
      return;
    }
  }
  std::unique_lock lock(t.mutex);
  const std::string* found = t.strings.Find(s, hash);  // another thread may have added it meanwhile
  if (!found) {
    found = new std::string(s);
    t.strings.Insert(std::string_view(*found), hash, found);
  }
  _rep = found;
}

std::size_t Token::InternedCount() {
  TokenTable& t = Table();
  std::shared_lock lock(t.mutex);
  return t.strings.Size();
}

void Token::ReserveInterned(std::size_t count) {
  TokenTable& t = Table();
  std::unique_lock lock(t.mutex);
  t.strings.Reserve(count);
}

const std::string& Token::EmptyString() {
  static const std::string* empty = new std::string();
  return *empty;
}

std::ostream& operator<<(std::ostream& os, const Token& t) { return os << t.GetString(); }

}  // namespace hdgltf
