#include "temp_path.hpp"

#include <unistd.h>

#include <atomic>
#include <string>

namespace lf::detail {

std::filesystem::path without_trailing_slash(const std::filesystem::path& target) {
  std::filesystem::path p = target;
  while (!p.empty() && p.filename().empty() && p.has_parent_path() && p != p.root_path()) {
    p = p.parent_path();
  }
  return p;
}

std::filesystem::path temp_sibling(const std::filesystem::path& target, bool keep_extension) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path t = without_trailing_slash(target);
  const std::string tag =
      ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) about "." + std::string.
  std::string name(1, '.');
  if (keep_extension) {
    name += t.stem().string();
    name += tag;
    name += t.extension().string();
  } else {
    name += t.filename().string();
    name += tag;
  }
  return t.parent_path() / name;
}

}  // namespace lf::detail
