#pragma once
#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace idprtl::cli {

struct SolveArgs {
  std::string spec, out, plot;
  std::optional<std::uint64_t> seed;
  std::optional<double> time_limit;
  std::optional<int> max_bound, samples;
  std::string disjunctions;  // "auto", "dnf", "milp" or empty (auto)
  std::string milp_solver;   // "glpk", "cbc" or empty (cbc)
  std::string stage;  // "portfolio", "convex_first", "sparse_rrt" or empty (the default: portfolio)
  bool quiet = false;
  bool no_decompose = false;
  bool no_noise_margin = false;
  bool no_margin_fallback = false;
  std::optional<double> noise_margin_eps_factor;
  std::optional<int> threads, restart_unit, search_attempts;
  std::optional<double> information_share;
  bool no_statistical_check = false;
  bool no_deadline_pruning = false;
  std::optional<int> statistical_runs;
  std::optional<double> statistical_beta;
};

// Registers the subcommands and runs the one that was chosen.
class Commands {
 public:
  void Register(CLI::App& app);
  int Run();

 private:
  std::function<int()> chosen_;
  std::string spec_, plan_, out_, dims_;
  int paths_ = 0;
  SolveArgs solve_;
};

}  // namespace idprtl::cli
