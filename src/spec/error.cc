#include "idprtl/error.h"

namespace idprtl {
namespace {
// A bad-input message is one line (plan-format.md, "Command line"), also when it quotes text
// from the file (a scalar, a name, a status) that holds a line break: control characters are
// written as \n, \r, \xNN.
std::string OneLine(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if ((u < 0x20 && c != '\t') || u == 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += c;
    }
  }
  return out;
}

std::string Compose(const std::string& file, const std::string& key, const std::string& reason) {
  std::string s = file;
  if (!key.empty()) s += ": " + key;
  return OneLine(s + ": " + reason);
}
}  // namespace

SpecError::SpecError(std::string file, std::string key, std::string reason)
    : std::runtime_error(Compose(file, key, reason)),
      file_(std::move(file)),
      key_(std::move(key)),
      reason_(std::move(reason)) {}

}  // namespace idprtl
