#pragma once
// Start-up tuning of the C library's allocator for the command-line tool (not the library:
// the allocator is process-wide, so embedding programs keep their own settings).

namespace idprtl::cli {

/// On glibc/Linux: serves blocks up to 128 MiB from the heap instead of fresh mmap()s, keeps
/// freed memory for reuse instead of returning it to the system at once, and asks for
/// transparent huge pages on the first 64 MiB of heap. A Z3 context initializes about 17 MB
/// of tables when it is created; on a fresh heap that is thousands of page faults (tens of
/// milliseconds on virtual machines), with huge pages a few. Elsewhere it does nothing.
/// Never fails: every step is advice the system may ignore.
void PrepareHeap();

}  // namespace idprtl::cli
