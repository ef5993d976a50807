#pragma once
// Ctrl-C for the long commands (`solve`, `simulate`): while a SigintFlag lives, SIGINT raises
// its flag, which the library polls (idprtl/interrupt.h), and a second SIGINT ends the program
// at once (the system default).
#include <atomic>
#include <csignal>

namespace idprtl::cli {

class SigintFlag {
 public:
  SigintFlag();   // lowers the flag and installs the handler
  ~SigintFlag();  // restores the handler that was there before
  SigintFlag(const SigintFlag&) = delete;
  SigintFlag& operator=(const SigintFlag&) = delete;

  const std::atomic<bool>* flag() const;
  bool raised() const;

 private:
  struct sigaction previous_ {};
};

}  // namespace idprtl::cli
