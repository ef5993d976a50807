#include "idprtl/error.h"

namespace idprtl {
namespace {
std::string Compose(const std::string& file, const std::string& key, const std::string& reason) {
  std::string s = file;
  if (!key.empty()) s += ": " + key;
  return s + ": " + reason;
}
}  // namespace

SpecError::SpecError(std::string file, std::string key, std::string reason)
    : std::runtime_error(Compose(file, key, reason)),
      file_(std::move(file)),
      key_(std::move(key)),
      reason_(std::move(reason)) {}

}  // namespace idprtl
