// Atomic-write names and small checks shared by the ingest libraries.
#include "files.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>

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

std::string first_nonfinite(const Image& image) {
  const size_t width = size_t(std::max(image.width, 1));
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    for (int c = 0; c < 4; ++c) {
      const float v = image.pixels[i][c];
      if (std::isfinite(v)) continue;
      return "pixel (" + std::to_string(i % width) + ", " + std::to_string(i / width) +
             ") channel " + "RGBA"[c] + " is " + (std::isnan(v) ? "NaN" : "infinite");
    }
  }
  return "";
}

}  // namespace lf::detail
