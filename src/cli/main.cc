// idprtl command line: a thin wrapper over the library (../shared/contracts/plan-format.md).
// Exit status: 0 success / valid / feasible, 1 invalid / infeasible, 2 bad input or usage,
// 3 unknown (solve) or interrupted by Ctrl-C (solve, simulate), 4 internal error (a bug).

#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "cli/commands.h"
#include "idprtl/allocator.h"
#include "idprtl/error.h"
#include "idprtl/version.h"

int main(int argc, char** argv) {
  idprtl::TuneProcessAllocator();  // see allocator.h: Z3 contexts, page faults
  CLI::App app{"idprtl: task and motion planning with active perception for PRTL tasks"};
  app.set_version_flag("--version", std::string("idprtl ") + idprtl::kVersion);
  app.require_subcommand(1);
  app.footer(
      "Exit status: 0 success (feasible, valid, ran), 1 infeasible (proved) or invalid plan, 2 bad input or "
      "usage, 3 unknown (solve; also when interrupted by Ctrl-C) or interrupted by Ctrl-C (simulate), 4 internal "
      "error (a bug: please report it).");
  idprtl::cli::Commands cmds;
  cmds.Register(app);
  // Options that were removed: one line that says so, not CLI11's "The following arguments
  // were not expected".
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;
    if (arg == "--belief-lqr" || arg.rfind("--belief-lqr=", 0) == 0) {
      std::cerr << "idprtl: --belief-lqr was removed: the belief-LQR pass solved fewer active-perception "
                   "tasks, slower, without lower covariances (docs/feasibility_search.md, \"Belief-LQR: removed\")\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "idprtl: " << e.what() << " (see 'idprtl --help')\n";
    return 2;
  }
  try {
    return cmds.Run();
  } catch (const idprtl::SpecError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "idprtl: internal error: " << e.what() << "\n";
    return 4;
  }
}
