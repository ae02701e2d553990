// Peak resident memory of one piece of work inside a long-running process (the sweep renders
// many points in one process, and getrusage's peak never goes down).
#pragma once

#include <cstdint>

namespace reyes {

// Resets the kernel's resident high-water mark of this process (Linux /proc/self/clear_refs,
// "5"); false where that is not possible (then peak_rss_since_reset is the process's peak).
bool reset_peak_rss();
// The high-water mark in bytes since the last reset (VmHWM), or getrusage's peak as a fallback.
uint64_t peak_rss_since_reset();

}  // namespace reyes
