#pragma once
// Optional process-wide tuning of the C library's allocator for programs that solve.
//
// Every DiscretePlanner creates a Z3 context, and a Z3 4.8 context initializes about 17 MB
// of tables (two hash tables of 2^19 cells) that it frees again when it is deleted. With
// glibc's default, adaptive settings those blocks are often served by fresh mmap()s, or the
// heap top holding them is trimmed and returned to the system after the context is freed;
// the next context then faults the 17 MB in again page by page. On virtual machines with
// slow page faults that is 40-60 ms per solve, ten times what solving a small problem
// takes. Which solves pay depends on the process's allocation history.
//
// The library never changes the allocator by itself (the setting is process-wide, and the
// embedding program may have its own). `idprtl solve` and the other commands call
// TuneProcessAllocator() at start-up; a program that solves many problems in sequence can do
// the same, once, at the start of main().

namespace idprtl {

/// On glibc/Linux: serves blocks below 32 MiB from the heap instead of fresh mmap()s (a
/// fixed threshold; this also turns glibc's adaptive one off), keeps up to 512 MiB of freed
/// heap for reuse instead of returning it at once, and asks for transparent huge pages on
/// the next 64 MiB of heap (reserved, not touched: no memory is used until it is needed).
/// Returns true if the allocator accepted the settings; false (and does nothing) elsewhere.
/// Safe to call more than once; call it before starting threads.
bool TuneProcessAllocator();

}  // namespace idprtl
