// The memory budget: what the machine has (MemAvailable, the cgroup's limit, LFEDIT_MEMORY_LIMIT),
// the check of an estimate against it, and the working set it allows.
#include "memory_budget.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "lf/error.hpp"

namespace lf {

namespace {

constexpr uint64_t kUnknown = std::numeric_limits<uint64_t>::max();

// The first line of a small file, or "" when it cannot be read.
std::string first_line(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  if (!in || !std::getline(in, line)) return "";
  return line;
}

// A whole decimal number, or kUnknown ("max", empty, junk).
uint64_t parse_count(const std::string& text) {
  if (text.empty() ||
      !std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c) != 0; }))
    return kUnknown;
  try {
    return std::stoull(text);
  } catch (...) {
    return kUnknown;
  }
}

uint64_t mem_available() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  uint64_t kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit) {
    if (key == "MemAvailable:") return kib * 1024;
  }
  return kUnknown;
}

// The cgroup v2 folder of this process ("0::/path" in /proc/self/cgroup).
std::string cgroup_v2_dir() {
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("0::", 0) == 0)
      return "/sys/fs/cgroup" + (line.size() > 3 ? line.substr(3) : "");
  }
  return "/sys/fs/cgroup";
}

// The cgroup's limit less its use; kUnknown without a (v2) limit.
uint64_t cgroup_room() {
  for (const std::string& dir : {cgroup_v2_dir(), std::string("/sys/fs/cgroup")}) {
    const uint64_t max = parse_count(first_line(dir + "/memory.max"));
    if (max == kUnknown) continue;
    const uint64_t used = parse_count(first_line(dir + "/memory.current"));
    return used == kUnknown ? max : (used >= max ? 0 : max - used);
  }
  return kUnknown;
}

// LFEDIT_MEMORY_LIMIT: "123", "64K", "512M", "3G"; a malformed value is an lf::Error.
uint64_t env_limit() {
  const char* v = std::getenv("LFEDIT_MEMORY_LIMIT");
  if (!v || !*v) return kUnknown;
  std::string text(v);
  uint64_t scale = 1;
  const char last = char(std::toupper(static_cast<unsigned char>(text.back())));
  if (last == 'K' || last == 'M' || last == 'G') {
    scale = last == 'K' ? 1ULL << 10 : last == 'M' ? 1ULL << 20 : 1ULL << 30;
    text.pop_back();
  }
  const uint64_t n = parse_count(text);
  if (n == kUnknown)
    throw Error(
        "LFEDIT_MEMORY_LIMIT: expected a number of bytes (optionally with K, M or G), got '" +
        std::string(v) + "'");
  return n * scale;
}

void write_peak_at_exit() {
  const char* file = std::getenv(kPeakFileVariable);
  if (!file || !*file) return;
  if (FILE* f = std::fopen(file, "w")) {
    std::fprintf(f, "%llu\n", (unsigned long long)peak_resident_bytes());
    std::fclose(f);
  }
}

// Registered when the program starts (this object file is in every lfedit program that
// checks memory).
[[maybe_unused]] const bool peak_hook = [] {
  const char* file = std::getenv(kPeakFileVariable);
  if (file && *file) std::atexit(write_peak_at_exit);
  return true;
}();

}  // namespace

uint64_t peak_resident_bytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) != 0) continue;
    std::istringstream fields(line.substr(6));
    uint64_t kib = 0;
    if (fields >> kib) return kib * 1024;
  }
  return 0;
}

MemoryAvailable memory_available() {
  MemoryAvailable out{kUnknown, "unknown"};
  const auto take = [&](uint64_t bytes, const char* source) {
    if (bytes != kUnknown && (out.bytes == kUnknown || bytes < out.bytes)) out = {bytes, source};
  };
  take(mem_available(), "MemAvailable");
  take(cgroup_room(), "the cgroup's memory.max less its use");
  // The override wins even when larger: a test or a user says how much lfedit may take.
  if (const uint64_t e = env_limit(); e != kUnknown) out = {e, "LFEDIT_MEMORY_LIMIT"};
  return out;
}

std::string gib_text(uint64_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = double(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 4) {
    v /= 1024.0;
    ++u;
  }
  char buf[32];
  if (u == 0) {
    std::snprintf(buf, sizeof buf, "%llu B", (unsigned long long)bytes);
  } else {
    std::snprintf(buf, sizeof buf,
                  v >= 100.0  ? "%.0f %s"
                  : v >= 10.0 ? "%.1f %s"
                              : "%.2f %s",
                  v, units[u]);
  }
  return buf;
}

void check_memory(const std::string& stage, uint64_t need, const std::string& what,
                  const std::string& advice) {
  const MemoryAvailable a = memory_available();
  if (!a.known() || need <= a.bytes) return;
  throw Error(stage + ": needs " + gib_text(need) + " (" + what + ") but " + gib_text(a.bytes) +
              " is available (" + a.source + ")" + (advice.empty() ? "" : "; " + advice));
}

int items_in_flight(uint64_t item_bytes, int max_items, uint64_t reserved) {
  const MemoryAvailable a = memory_available();
  uint64_t room = a.known() ? a.bytes / 4 : kWorkingSetCap;
  room = std::min(room, kWorkingSetCap);
  room = room > reserved ? room - reserved : 0;
  const uint64_t n = item_bytes == 0 ? uint64_t(max_items) : room / item_bytes;
  return int(std::clamp<uint64_t>(n, 1, uint64_t(std::max(1, max_items))));
}

}  // namespace lf
