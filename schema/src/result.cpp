#include "hdgltf/schema/result.h"

namespace hdgltf {

const char* ErrorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::None: return "None";
    case ErrorCode::FileNotFound: return "FileNotFound";
    case ErrorCode::FileRead: return "FileRead";
    case ErrorCode::InvalidJson: return "InvalidJson";
    case ErrorCode::InvalidManifest: return "InvalidManifest";
    case ErrorCode::InvalidGltf: return "InvalidGltf";
    case ErrorCode::UnsupportedExtension: return "UnsupportedExtension";
    case ErrorCode::OutOfBounds: return "OutOfBounds";
    case ErrorCode::UnknownNodeType: return "UnknownNodeType";
    case ErrorCode::UnknownInput: return "UnknownInput";
    case ErrorCode::TypeMismatch: return "TypeMismatch";
    case ErrorCode::DanglingConnection: return "DanglingConnection";
    case ErrorCode::Cycle: return "Cycle";
    case ErrorCode::MissingTerminal: return "MissingTerminal";
    case ErrorCode::InvalidValue: return "InvalidValue";
    case ErrorCode::LibraryLoad: return "LibraryLoad";
    case ErrorCode::MissingEntryPoint: return "MissingEntryPoint";
    case ErrorCode::InterfaceVersion: return "InterfaceVersion";
    case ErrorCode::PluginNotFound: return "PluginNotFound";
    case ErrorCode::ContextCreation: return "ContextCreation";
    case ErrorCode::ShaderCompile: return "ShaderCompile";
    case ErrorCode::ImageIO: return "ImageIO";
    case ErrorCode::Unsupported: return "Unsupported";
  }
  return "Unknown";
}

namespace {
std::string Join(const std::string& file, const std::string& ptr, const std::string& msg) {
  std::string s;
  if (!file.empty()) s += file + ": ";
  if (!ptr.empty()) s += ptr + ": ";
  s += msg;
  // One line, always: fold any newline a library put into its message.
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}
}  // namespace

std::string Error::ToString() const { return Join(file, jsonPointer, message); }

std::string Diagnostic::ToString() const {
  const char* sev = severity == Severity::Error     ? "error: "
                    : severity == Severity::Warning ? "warning: "
                    : severity == Severity::Hint    ? "hint: "
                                                    : "info: ";
  return sev + Join(file, jsonPointer, message);
}

}  // namespace hdgltf
