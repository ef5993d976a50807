#pragma once
// Helpers shared by the tests: paths in the source tree and running the CLI.
#include <functional>
#include <string>

#include "idprtl/problem.h"

namespace idprtl::testing {

/// Absolute path of a file in the source tree, e.g. SourcePath("specs/x.yaml").
std::string SourcePath(const std::string& relative);

/// A fresh temporary directory (removed at process exit is not guaranteed).
std::string TempDir();

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};
/// Runs `build/bin/idprtl ARGS` through the shell; captures stdout and stderr.
CommandResult RunCli(const std::string& args);

/// Loads a spec from YAML text (file name "test.yaml" in messages).
Problem SpecFromText(const std::string& yaml);

/// tests/data/specs/closed_loop_double.yaml: a 1-D double integrator with constant noise under
/// closed-loop chances and explicit LQR weights, shared by the closed-loop tests (and the
/// Python tests, which load the same file).
Problem ClosedLoopDouble();

/// The message of the SpecError that `f` throws, or "" if it throws none.
std::string SpecErrorOf(const std::function<void()>& f);

}  // namespace idprtl::testing
