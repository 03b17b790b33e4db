// The memory a long step may use (lf_base_private): what the machine has, the check of a step's
// estimate against it before any work starts, and the working set (items in flight) it allows.
// Not part of the public API.
//
// Available memory is the smallest of: /proc/meminfo's MemAvailable; the cgroup v2 limit of this
// process's cgroup (/sys/fs/cgroup/memory.max when it is a number) less what the cgroup uses
// now (memory.current); and LFEDIT_MEMORY_LIMIT (bytes, or with a K, M or G suffix for KiB, MiB,
// GiB), which tests use to force the refusal cheaply and a user may set to keep lfedit small.
// Unknown (none of them readable): no limit.
#pragma once

#include <cstdint>
#include <string>

namespace lf {

struct MemoryAvailable {
  uint64_t bytes = 0;  // UINT64_MAX when nothing says
  // Where the figure comes from: "MemAvailable", "the cgroup's memory.max", "LFEDIT_MEMORY_LIMIT"
  // or "unknown".
  std::string source;
  bool known() const { return source != "unknown"; }
};

// Read afresh on every call (cheap: two small files and the environment).
MemoryAvailable memory_available();

// "4.25 GiB", "512 MiB", "3.0 KiB", "17 B" (binary units, three significant digits).
std::string gib_text(uint64_t bytes);

// Throws lf::Error when `need` bytes exceed what is available:
//   "STAGE: needs 4.25 GiB (WHAT) but 2.10 GiB is available (MemAvailable); ADVICE"
// `what` says what the bytes are for ("1024 decoded views of 1024x1024, 4 bytes a texel"),
// `advice` what to do instead ("pack it first (lfedit pack) or use --backend gpu").
void check_memory(const std::string& stage, uint64_t need, const std::string& what,
                  const std::string& advice);

// How many items of `item_bytes` each a step may hold at once: the working set is a quarter of
// the available memory less `reserved` (what the step holds anyway), and at most 1 GiB, so that
// a large machine does not invite a huge working set; at least 1 and at most `max_items`.
// A step whose single item does not fit must have been refused by check_memory first.
int items_in_flight(uint64_t item_bytes, int max_items, uint64_t reserved = 0);

// The working-set cap items_in_flight uses (1 GiB), for estimates.
constexpr uint64_t kWorkingSetCap = 1ULL << 30;

// This process's peak resident memory so far (VmHWM of /proc/self/status, bytes); 0 unknown.
// A process-wide high-water mark: it never falls.
uint64_t peak_resident_bytes();

// When LFEDIT_PEAK_FILE names a file, every lfedit process writes its peak_resident_bytes()
// there (a decimal number) as it exits normally: how `lfedit bench render`'s scale rows measure
// a child's own peak. (wait4's ru_maxrss cannot: the kernel carries the parent's high-water mark
// over fork and exec into the child's figure.)
inline constexpr const char* kPeakFileVariable = "LFEDIT_PEAK_FILE";

}  // namespace lf
