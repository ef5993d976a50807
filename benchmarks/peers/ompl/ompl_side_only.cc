// The OMPL half of the peer comparison alone: SST / LTLPlanner on the deterministic specs,
// each path re-checked by the harness. Useful when the idprtl solver is not built.
//
//   ompl_side_only [--seeds 5] [--time-limit 10] [--source-dir DIR]

#include <iostream>
#include <string>
#include <vector>

#include "deterministic_task.h"
#include "idprtl/spec.h"
#include "ompl_planners.h"

#ifndef IDPRTL_SOURCE_DIR
#define IDPRTL_SOURCE_DIR "."
#endif

int main(int argc, char** argv) {
  using namespace idprtl::peers;
  int seeds = 5;
  double time_limit = 10.0;
  std::string source_dir = IDPRTL_SOURCE_DIR;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--seeds")
      seeds = std::stoi(argv[i + 1]);
    else if (flag == "--time-limit")
      time_limit = std::stod(argv[i + 1]);
    else if (flag == "--source-dir")
      source_dir = argv[i + 1];
    else {
      std::cerr << "usage: ompl_side_only [--seeds N] [--time-limit T] [--source-dir DIR]\n";
      return 2;
    }
  }
  struct Case {
    std::string spec;
    std::vector<std::string> avoid, sequence;
    bool avoid_always, ltl;
  };
  const std::vector<Case> cases = {
      {"reach_avoid_deterministic.yaml", {"obstacle"}, {"goal"}, false, false},
      {"narrow_passage_deterministic.yaml", {"wall1", "wall2"}, {"goal"}, false, false},
      {"sequencing_deterministic.yaml", {"obstacle"}, {"a", "b", "c"}, true, true},
  };
  int rejected = 0;
  try {
    for (const Case& c : cases) {
      const idprtl::Problem problem =
          idprtl::LoadSpec(source_dir + "/benchmarks/peers/ompl/specs/" + c.spec);
      const DeterministicTask task = MakeTask(problem, c.avoid, c.sequence, c.avoid_always);
      for (int seed = 1; seed <= seeds; ++seed) {
        const OmplRun run = c.ltl ? RunLtl(task, seed, time_limit) : RunSst(task, seed, time_limit);
        std::cout << task.name << " " << run.planner << " seed " << seed << ": " << run.message
                  << " in " << run.seconds << " s";
        if (run.solved) {
          const CheckResult check = CheckRun(task, run.inputs, run.reported);
          if (!check.ok) ++rejected;
          std::cout << ", " << run.inputs.size() << " steps, check " << check.message;
        }
        std::cout << "\n";
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "ompl_side_only: " << e.what() << "\n";
    return 1;
  }
  return rejected == 0 ? 0 : 1;
}
