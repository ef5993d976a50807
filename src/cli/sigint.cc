#include "cli/sigint.h"

namespace idprtl::cli {
namespace {

std::atomic<bool> g_sigint{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the handler stores into it");

extern "C" void OnSigint(int) {
  g_sigint.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the program at once
}

}  // namespace

SigintFlag::SigintFlag() {
  g_sigint.store(false);
  struct sigaction ours {};
  ours.sa_handler = OnSigint;
  sigemptyset(&ours.sa_mask);
  sigaction(SIGINT, &ours, &previous_);
}

SigintFlag::~SigintFlag() { sigaction(SIGINT, &previous_, nullptr); }

const std::atomic<bool>* SigintFlag::flag() const { return &g_sigint; }
bool SigintFlag::raised() const { return g_sigint.load(); }

}  // namespace idprtl::cli
