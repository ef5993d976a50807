#pragma once
// Loading problem specs (YAML, ../shared/contracts/spec-format.md, version 1).

#include <string>

#include "idprtl/problem.h"

namespace idprtl {

/// Largest number of rows or columns of any matrix in a spec (so at most this many states,
/// inputs and outputs). Beyond it the dense belief covariances would not be practical, and a
/// short `{diagonal: [...]}` must not make the loader allocate gigabytes.
inline constexpr int kMaxSpecDimension = 500;

/// Reads and validates a spec file. Throws SpecError (`FILE: KEY: REASON`) on any breach of
/// the contract, including unreadable files and YAML syntax errors (with line and column).
Problem LoadSpec(const std::string& path);

/// Same, from text; `file_name` is used in messages.
Problem ParseSpec(const std::string& yaml_text, const std::string& file_name);

}  // namespace idprtl
