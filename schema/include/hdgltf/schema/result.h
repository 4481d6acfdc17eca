#pragma once
// One error policy for loaders, translators and registries: functions that can fail on
// input data return Expected<T>, which carries either a value or an Error (code, one-line
// message, the file and the JSON pointer it concerns). `assert` is only for programmer errors.
#include <cassert>
#include <string>
#include <utility>
#include <variant>

#include "hdgltf/schema/api.h"

namespace hdgltf {

enum class ErrorCode {
  None,
  FileNotFound,
  FileRead,
  InvalidJson,
  InvalidManifest,
  InvalidGltf,
  UnsupportedExtension,
  OutOfBounds,
  UnknownNodeType,
  UnknownInput,
  TypeMismatch,
  DanglingConnection,
  Cycle,
  MissingTerminal,
  InvalidValue,
  LibraryLoad,
  MissingEntryPoint,
  InterfaceVersion,
  PluginNotFound,
  ContextCreation,
  ShaderCompile,
  ImageIO,
  Unsupported,
};

/// Short stable name of an error code ("InvalidGltf").
HDGLTF_API const char* ErrorCodeName(ErrorCode code);

/// An error with enough context to act on: what failed, in which file, where in the JSON.
struct Error {
  ErrorCode code = ErrorCode::None;
  std::string message;      ///< one line, no trailing newline
  std::string file;         ///< file the error concerns; may be empty
  std::string jsonPointer;  ///< RFC 6901 pointer into `file` ("/accessors/3"); may be empty

  /// "file: /pointer: message" with empty parts left out; one line.
  HDGLTF_API std::string ToString() const;
};

/// Value-or-error. Usage:
///   Expected<Scene> s = Load(path);
///   if (!s) { std::cerr << s.error().ToString() << '\n'; return 1; }
///   Use(*s);
template <class T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : _v(std::move(value)) {}
  Expected(Error error) : _v(std::move(error)) {}
  explicit operator bool() const { return _v.index() == 0; }
  bool HasValue() const { return _v.index() == 0; }
  T& operator*() { assert(HasValue()); return std::get<0>(_v); }
  const T& operator*() const { assert(HasValue()); return std::get<0>(_v); }
  T* operator->() { return &**this; }
  const T* operator->() const { return &**this; }
  T& value() { return **this; }
  const Error& error() const { assert(!HasValue()); return std::get<1>(_v); }

 private:
  std::variant<T, Error> _v;
};

/// Expected<void>: success or an error.
template <>
class [[nodiscard]] Expected<void> {
 public:
  Expected() = default;
  Expected(Error error) : _error(std::move(error)), _failed(true) {}
  explicit operator bool() const { return !_failed; }
  bool HasValue() const { return !_failed; }
  const Error& error() const { assert(_failed); return _error; }

 private:
  Error _error;
  bool _failed = false;
};

/// Builds an Error in one expression: return MakeError(ErrorCode::InvalidGltf, "...", file, ptr);
inline Error MakeError(ErrorCode code, std::string message, std::string file = {},
                       std::string jsonPointer = {}) {
  return Error{code, std::move(message), std::move(file), std::move(jsonPointer)};
}

enum class Severity { Info, Warning, Error, Hint };

/// A non-fatal finding about scene data, with the fallback that was applied in its message.
struct Diagnostic {
  Severity severity = Severity::Warning;
  std::string message;
  std::string file;
  std::string jsonPointer;
  std::string code{};  ///< validation messages: the official glTF-Validator's code, e.g. UNRESOLVED_REFERENCE
  HDGLTF_API std::string ToString() const;  ///< "warning: file: /ptr: message"
};

}  // namespace hdgltf
