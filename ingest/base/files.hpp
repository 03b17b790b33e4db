// Helpers shared by the ingest libraries (lf_base_private): atomic-write names, path tidying,
// finiteness checks. Not part of the public API.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "lf/geometry.hpp"
#include "lf/image.hpp"

namespace lf::detail {

// A fresh name beside `target`, hidden (leading dot) and unique within this process and among
// processes (it holds the process id): ".NAME.tmp-PID-N.EXT" when `keep_extension` (image
// writers choose the format by extension), else ".NAME.EXT.tmp-PID-N".
std::filesystem::path temp_sibling(const std::filesystem::path& target, bool keep_extension);

// A file written piece by piece and put in place atomically: the pieces go to a temp_sibling of
// `target` (extension kept); commit() fsyncs, closes and renames it onto `target`. Destroyed
// without commit() (an error on the way), the temporary file is removed: nothing partial is
// ever left under either name. Errors are lf::Error "TARGET: cannot write: why".
class AtomicFile {
 public:
  explicit AtomicFile(const std::filesystem::path& target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void write(const void* data, size_t bytes);
  void commit();
  uint64_t bytes_written() const { return written_; }
  const std::filesystem::path& temp_path() const { return tmp_; }

 private:
  std::filesystem::path target_, tmp_;
  int fd_ = -1;
  uint64_t written_ = 0;
  bool committed_ = false;
};

// The target with any trailing separator removed ("out.lf/" -> "out.lf"), so that parent_path()
// and filename() mean what they say.
std::filesystem::path without_trailing_slash(const std::filesystem::path& target);

// "pixel (3, 2) channel G is NaN" for the first non-finite channel of `image`, or "" when every
// channel is finite.
std::string first_nonfinite(const Image& image);

}  // namespace lf::detail
