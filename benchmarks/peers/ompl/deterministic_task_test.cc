// The harness's independent plan check rejects what it must (run by run.sh before the
// comparison; plain asserts, so that this project needs nothing beyond OMPL and idprtl).

#include "deterministic_task.h"

#include <cstdlib>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

namespace {

using idprtl::peers::Box;
using idprtl::peers::CheckResult;
using idprtl::peers::CheckRun;
using idprtl::peers::DeterministicTask;
using idprtl::peers::ReportedState;

int failures = 0;

void Expect(bool ok, const CheckResult& r, const std::string& name, const std::string& needle) {
  const bool pass = r.ok == ok && r.message.find(needle) != std::string::npos;
  std::cout << (pass ? "pass: " : "FAIL: ") << name << " -> " << r.message << "\n";
  if (!pass) ++failures;
}

Box MakeBox(const std::string& name, double x0, double x1, double y0, double y1) {
  Box b{name, Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y1)};
  return b;
}

std::vector<Eigen::VectorXd> Repeat(std::vector<Eigen::VectorXd> plan, double ux, double uy,
                                    int times) {
  for (int i = 0; i < times; ++i) plan.push_back(Eigen::Vector2d(ux, uy));
  return plan;
}

}  // namespace

int main() {
  // A single integrator x += u on [0, 10]^2, inputs in [-1, 1]^2, from (0.5, 0.5): a wall
  // [2, 3] x [0, 5] between the start and the goal [4, 5] x [0, 1].
  DeterministicTask task;
  task.name = "test";
  task.A = Eigen::Matrix2d::Identity();
  task.B = Eigen::Matrix2d::Identity();
  task.input_lower = Eigen::Vector2d(-1, -1);
  task.input_upper = Eigen::Vector2d(1, 1);
  task.state_lower = Eigen::Vector2d(0, 0);
  task.state_upper = Eigen::Vector2d(10, 10);
  task.start = Eigen::Vector2d(0.5, 0.5);
  task.avoid = {MakeBox("wall", 2, 3, 0, 5)};
  task.sequence = {MakeBox("goal", 4, 5, 0, 1)};
  task.avoid_always = false;

  const auto around = Repeat(Repeat(Repeat({}, 0, 1, 5), 1, 0, 4), 0, -1, 5);
  Expect(true, CheckRun(task, around), "around the wall reaches the goal", "goal at 14");
  Expect(false, CheckRun(task, Repeat({}, 1, 0, 4)), "straight through the wall",
         "not outside 'wall'");
  Expect(false, CheckRun(task, {}), "the empty plan", "'goal' is never reached");
  Expect(false, CheckRun(task, Repeat({}, 1.5, 0, 1)), "input outside the box", "input box");
  Expect(false, CheckRun(task, Repeat({}, -1, 0, 1)), "state outside the bounds", "state box");

  // Reported states must match the re-simulation.
  Expect(true, CheckRun(task, around, {{5, Eigen::Vector2d(0.5, 5.5)}}), "correct reported state",
         "ok");
  Expect(false, CheckRun(task, around, {{5, Eigen::Vector2d(0.5, 5.4)}}), "wrong reported state",
         "differs from the re-simulated");

  // U: after the goal the wall no longer matters; G: it does.
  const auto back_through = Repeat(around, -1, 0, 2);  // (4.5, 0.5) -> (2.5, 0.5): in the wall
  Expect(true, CheckRun(task, back_through), "U: wall after the goal is fine", "ok");
  task.avoid_always = true;
  Expect(false, CheckRun(task, back_through), "G: wall after the goal", "not outside 'wall'");

  // Boundaries: strictly inside a target, strictly outside an obstacle.
  task.avoid_always = false;
  DeterministicTask edge = task;
  edge.sequence = {MakeBox("goal", 4.5, 5, 0, 1)};  // the plan ends at x = 4.5 exactly
  Expect(false, CheckRun(edge, around), "ending exactly on the goal's boundary", "never reached");
  DeterministicTask touch = task;
  touch.avoid = {MakeBox("wall", 2, 3, 0, 5.5)};  // the plan passes y = 5.5 exactly above it
  Expect(false, CheckRun(touch, around), "touching the wall's top face", "not outside 'wall'");

  // Sequences in order; loops must close.
  DeterministicTask seq = task;
  seq.avoid_always = true;
  seq.sequence = {MakeBox("high", 0, 1, 5, 6), MakeBox("goal", 4, 5, 0, 1)};
  Expect(true, CheckRun(seq, around), "high, then goal", "high at 5, goal at 14");
  seq.sequence = {MakeBox("goal", 4, 5, 0, 1), MakeBox("high", 0, 1, 5, 6)};
  Expect(false, CheckRun(seq, around), "goal, then high: wrong order", "'high' is never reached");
  const auto rest = Repeat(around, 0, 0, 1);
  Expect(true, CheckRun(task, rest, {}, 14), "a closed loop (u = 0 at rest)", "ok");
  Expect(false, CheckRun(task, around, {}, 13), "an open loop", "does not close");

  std::cout << (failures ? "deterministic_task_test: FAILED\n" : "deterministic_task_test: ok\n");
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
