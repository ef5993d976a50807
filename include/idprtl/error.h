#pragma once
// Errors thrown by idprtl for bad input. Solver outcomes are statuses, never exceptions.

#include <stdexcept>
#include <string>

namespace idprtl {

/// Bad input: a spec, a plan file or a formula that breaks the contract.
/// `what()` is the one-line message `FILE: KEY: REASON` (or `FILE: REASON` when there
/// is no key), ready to print. Copyable.
class SpecError : public std::runtime_error {
 public:
  SpecError(std::string file, std::string key, std::string reason);

  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string file_, key_, reason_;
};

}  // namespace idprtl
