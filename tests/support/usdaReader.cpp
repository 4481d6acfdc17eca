#include "usdaReader.h"

#include <cctype>
#include <cstdlib>

namespace hdgltf::test {

const UsdaAttribute* UsdaPrim::Find(const std::string& n) const {
  for (const auto& a : attributes) {
    if (a.name == n) return &a;
  }
  return nullptr;
}

namespace {

struct Tok {
  enum Kind { Ident, Number, String, Asset, Path, Punct, End } kind = End;
  std::string text;
  int line = 0;
};

class Lexer {
 public:
  explicit Lexer(const std::string& s) : _s(s) {}
  Tok Next() {
    Skip();
    Tok t;
    t.line = _line;
    if (_i >= _s.size()) return t;
    const char c = _s[_i];
    if (c == '"') {
      t.kind = Tok::String;
      ++_i;
      while (_i < _s.size() && _s[_i] != '"') {
        if (_s[_i] == '\\' && _i + 1 < _s.size()) ++_i;
        if (_s[_i] == '\n') ++_line;
        t.text += _s[_i++];
      }
      ++_i;
    } else if (c == '@') {
      t.kind = Tok::Asset;
      ++_i;
      while (_i < _s.size() && _s[_i] != '@') t.text += _s[_i++];
      ++_i;
    } else if (c == '<') {
      t.kind = Tok::Path;
      ++_i;
      while (_i < _s.size() && _s[_i] != '>') t.text += _s[_i++];
      ++_i;
    } else if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.') {
      t.kind = Tok::Number;
      while (_i < _s.size() && (std::isalnum(static_cast<unsigned char>(_s[_i])) || _s[_i] == '.' || _s[_i] == '-' || _s[_i] == '+')) t.text += _s[_i++];
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      t.kind = Tok::Ident;
      while (_i < _s.size() && (std::isalnum(static_cast<unsigned char>(_s[_i])) || _s[_i] == '_' || _s[_i] == ':' || _s[_i] == '.')) {
        t.text += _s[_i++];
      }
      // "point3f[]": the array brackets belong to the type name.
      if (_i + 1 < _s.size() && _s[_i] == '[' && _s[_i + 1] == ']') {
        t.text += "[]";
        _i += 2;
      }
    } else {
      t.kind = Tok::Punct;
      t.text = std::string(1, c);
      ++_i;
    }
    return t;
  }

 private:
  void Skip() {
    while (_i < _s.size()) {
      if (_s[_i] == '\n') {
        ++_line;
        ++_i;
      } else if (std::isspace(static_cast<unsigned char>(_s[_i]))) {
        ++_i;
      } else if (_s[_i] == '#') {
        while (_i < _s.size() && _s[_i] != '\n') ++_i;
      } else {
        break;
      }
    }
  }
  const std::string& _s;
  std::size_t _i = 0;
  int _line = 1;
};

class Parser {
 public:
  explicit Parser(const std::string& s) : _lex(s) { Advance(); }

  std::unique_ptr<UsdaStage> Stage(std::string& error) {
    auto stage = std::make_unique<UsdaStage>();
    try {
      if (Is('(')) stage->metadata = Metadata();
      while (_t.kind != Tok::End) {
        stage->roots.push_back(Prim("", *stage));
      }
    } catch (const std::string& e) {
      error = e;
      return nullptr;
    }
    return stage;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) {
    throw "line " + std::to_string(_t.line) + ": expected " + what + ", found '" + _t.text + "'";
  }
  void Advance() { _t = _lex.Next(); }
  bool Is(char c) const { return _t.kind == Tok::Punct && _t.text.size() == 1 && _t.text[0] == c; }
  void Expect(char c) {
    if (!Is(c)) Fail(std::string("'") + c + "'");
    Advance();
  }

  // value := number | string | asset | path | ident | '(' values ')' | '[' values ']'
  void Value(UsdaValue& v, int depth, int& tupleCount) {
    if (_t.kind == Tok::Number) {
      char* end = nullptr;
      const double d = std::strtod(_t.text.c_str(), &end);
      if (!end || *end) Fail("a number");
      v.numbers.push_back(d);
      ++tupleCount;
      Advance();
    } else if (_t.kind == Tok::String || _t.kind == Tok::Ident) {
      v.strings.push_back(_t.text);
      Advance();
    } else if (_t.kind == Tok::Asset) {
      v.assets.push_back(_t.text);
      Advance();
    } else if (_t.kind == Tok::Path) {
      v.paths.push_back(_t.text);
      Advance();
    } else if (Is('(') || Is('[')) {
      const char close = Is('(') ? ')' : ']';
      const bool array = close == ']';
      Advance();
      std::size_t count = 0;
      while (!Is(close)) {
        int inner = 0;
        Value(v, depth + 1, inner);
        if (array && inner > 0 && depth == 0) v.tupleSize = inner > 1 ? inner : v.tupleSize;
        tupleCount += inner;
        ++count;
        if (Is(',')) Advance();
        else if (!Is(close)) Fail("',' or a closing bracket");
      }
      Advance();
      if (array && depth == 0) v.elements = count;
    } else {
      Fail("a value");
    }
  }
  UsdaValue Value() {
    UsdaValue v;
    int n = 0;
    Value(v, 0, n);
    if (v.elements == 0) v.elements = 1;
    return v;
  }

  // metadata := '(' { [prepend|append] key '=' value | string } ')'
  std::map<std::string, UsdaValue> Metadata() {
    std::map<std::string, UsdaValue> m;
    Expect('(');
    while (!Is(')')) {
      if (_t.kind == Tok::String) {
        m["comment"] = Value();
        continue;
      }
      if (_t.kind != Tok::Ident) Fail("a metadata key");
      std::string key = _t.text;
      Advance();
      if ((key == "prepend" || key == "append") && _t.kind == Tok::Ident) {
        key = _t.text;
        Advance();
      }
      Expect('=');
      m[key] = Value();
    }
    Advance();
    return m;
  }

  std::unique_ptr<UsdaPrim> Prim(const std::string& parent, UsdaStage& stage) {
    if (_t.kind != Tok::Ident || (_t.text != "def" && _t.text != "over" && _t.text != "class")) Fail("'def'");
    Advance();
    auto p = std::make_unique<UsdaPrim>();
    if (_t.kind == Tok::Ident) {
      p->type = _t.text;
      Advance();
    }
    if (_t.kind != Tok::String) Fail("a prim name");
    p->name = _t.text;
    p->path = parent + "/" + p->name;
    Advance();
    if (Is('(')) p->metadata = Metadata();
    Expect('{');
    while (!Is('}')) {
      if (_t.kind == Tok::End) Fail("'}'");
      if (_t.kind == Tok::Ident && (_t.text == "def" || _t.text == "over" || _t.text == "class")) {
        p->children.push_back(Prim(p->path, stage));
        continue;
      }
      UsdaAttribute a;
      if (_t.kind == Tok::Ident && (_t.text == "uniform" || _t.text == "custom")) {
        a.uniform = _t.text == "uniform";
        Advance();
      }
      if (_t.kind != Tok::Ident) Fail("an attribute type");
      a.type = _t.text;
      Advance();
      if (_t.kind != Tok::Ident) Fail("an attribute name");
      a.name = _t.text;
      Advance();
      if (Is('=')) {
        Advance();
        a.value = Value();
        a.hasValue = true;
      }
      if (Is('(')) a.metadata = Metadata();
      p->attributes.push_back(std::move(a));
    }
    Advance();
    stage.byPath[p->path] = p.get();
    return p;
  }

  Lexer _lex;
  Tok _t;
};

}  // namespace

std::unique_ptr<UsdaStage> ParseUsda(const std::string& text, std::string& error) {
  // The "#usda 1.0" header is a comment to the lexer; require it explicitly.
  if (text.rfind("#usda 1.0", 0) != 0) {
    error = "line 1: expected '#usda 1.0'";
    return nullptr;
  }
  return Parser(text).Stage(error);
}

}  // namespace hdgltf::test
