#include "test_util.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "idprtl/error.h"
#include "idprtl/spec.h"

namespace idprtl::testing {

std::string SourcePath(const std::string& relative) {
  return std::string(IDPRTL_SOURCE_DIR) + "/" + relative;
}

Problem ClosedLoopDouble() { return LoadSpec(SourcePath("tests/data/specs/closed_loop_double.yaml")); }

std::string TempDir() {
  char tmpl[] = "/tmp/idprtl-test-XXXXXX";
  char* d = mkdtemp(tmpl);
  return d ? std::string(d) : std::string("/tmp");
}

static std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CommandResult RunCli(const std::string& args) {
  std::string dir = TempDir();
  std::string cmd = std::string(IDPRTL_CLI) + " " + args + " >" + dir + "/out 2>" + dir + "/err </dev/null";
  int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = Slurp(dir + "/out");
  r.err = Slurp(dir + "/err");
  std::remove((dir + "/out").c_str());
  std::remove((dir + "/err").c_str());
  rmdir(dir.c_str());
  return r;
}

Problem SpecFromText(const std::string& yaml) { return ParseSpec(yaml, "test.yaml"); }

std::string SpecErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const SpecError& e) {
    return e.what();
  }
  return "";
}

}  // namespace idprtl::testing
