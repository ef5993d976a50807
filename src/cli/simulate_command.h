#pragma once
// `idprtl simulate SPEC PLAN`: closed-loop Monte Carlo execution of a plan (docs/simulate.md).
#include <CLI/CLI.hpp>
#include <functional>

namespace idprtl::cli {

/// Adds the `simulate` subcommand to `app`; when it is chosen, sets `*chosen` to the function
/// that runs it and returns the exit status (0 it ran, 3 interrupted by Ctrl-C, 2 bad input; SpecError propagates to
/// main, which prints it and exits 2).
void RegisterSimulate(CLI::App& app, std::function<int()>* chosen);

}  // namespace idprtl::cli
