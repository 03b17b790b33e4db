// Atomic-write names and small checks shared by the ingest libraries.
#include "files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>

#include "lf/error.hpp"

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

AtomicFile::AtomicFile(const std::filesystem::path& target)
    : target_(target), tmp_(temp_sibling(target, /*keep_extension=*/true)) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(target_.string() + ": cannot create: " + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  if (fd_ >= 0) ::close(fd_);
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

void AtomicFile::write(const void* data, size_t bytes) {
  LF_CHECK(fd_ >= 0 && !committed_, "AtomicFile::write after commit");
  const char* p = static_cast<const char*>(data);
  size_t done = 0;
  while (done < bytes) {
    const ssize_t n = ::write(fd_, p + done, bytes - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw Error(target_.string() + ": cannot write: " + std::strerror(errno));
    done += size_t(n);
  }
  written_ += bytes;
}

void AtomicFile::commit() {
  LF_CHECK(fd_ >= 0 && !committed_, "AtomicFile::commit twice");
  // fsync before the rename: after a crash the name holds the old or the whole new content.
  if (::fsync(fd_) != 0) throw Error(target_.string() + ": cannot write: " + std::strerror(errno));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw Error(target_.string() + ": cannot write: " + std::strerror(errno));
  std::error_code ec;
  std::filesystem::rename(tmp_, target_, ec);
  if (ec) throw Error(target_.string() + ": cannot write: " + ec.message());
  committed_ = true;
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
