#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace idprtl::cli {

// Registers the subcommands and runs the one that was chosen.
class Commands {
 public:
  void Register(CLI::App& app);
  int Run();

 private:
  std::function<int()> chosen_;
  std::string spec_, plan_, out_, dims_;
  int paths_ = 0;
};

}  // namespace idprtl::cli
