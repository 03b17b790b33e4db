// Atomic-write names and small checks shared by the ingest libraries.
#include "files.hpp"

#include <fcntl.h>  // AT_FDCWD; renameat2 and RENAME_EXCHANGE come from <cstdio> (glibc, GNU)
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include "lf/error.hpp"

namespace lf::detail {

std::filesystem::path without_trailing_slash(const std::filesystem::path& target) {
  std::filesystem::path p = target;
  while (!p.empty() && p.filename().empty() && p.has_parent_path() && p != p.root_path()) {
    p = p.parent_path();
  }
  return p;
}

namespace {

namespace fs = std::filesystem;

// ".tmp-PID-N" (or ".old-PID-N"), N counting within the process.
std::string process_tag(const char* kind) {
  static std::atomic<unsigned> counter{0};
  std::string tag(1, '.');
  tag += kind;
  tag += '-';
  tag += std::to_string(::getpid());
  tag += '-';
  tag += std::to_string(counter.fetch_add(1));
  return tag;
}

}  // namespace

std::filesystem::path temp_beside(const std::filesystem::path& folder,
                                  const std::filesystem::path& file) {
  const fs::path f = without_trailing_slash(folder);
  std::string name(1, '.');
  name += f.filename().string();
  for (const fs::path& part : file.relative_path()) {
    name += '.';
    name += part.string();
  }
  name += process_tag("tmp");
  return f.parent_path() / name;
}

std::filesystem::path backup_sibling(const std::filesystem::path& target) {
  const fs::path t = without_trailing_slash(target);
  std::string name(1, '.');
  name += t.filename().string();
  name += process_tag("old");
  return t.parent_path() / name;
}

long lfedit_temporary_pid(const std::string& name) {
  if (name.size() < 2 || name[0] != '.') return 0;
  for (const char* kind : {".tmp-", ".old-"}) {
    for (size_t at = name.find(kind, 1); at != std::string::npos; at = name.find(kind, at + 1)) {
      // ".tmp-" then digits, '-', digits, then the end or a '.' (an extension follows).
      size_t i = at + 5, pid_end = i;
      while (pid_end < name.size() && std::isdigit(static_cast<unsigned char>(name[pid_end])))
        ++pid_end;
      if (pid_end == i || pid_end - i > 9 || pid_end >= name.size() || name[pid_end] != '-')
        continue;
      size_t n_end = pid_end + 1;
      while (n_end < name.size() && std::isdigit(static_cast<unsigned char>(name[n_end]))) ++n_end;
      if (n_end == pid_end + 1 || (n_end < name.size() && name[n_end] != '.')) continue;
      const long pid = std::stol(name.substr(i, pid_end - i));
      if (pid > 0) return pid;
    }
  }
  return 0;
}

bool process_gone(long pid) {
  if (pid <= 0) return false;
  return ::kill(pid_t(pid), 0) != 0 && errno == ESRCH;
}

namespace {

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.size() > prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}

// Removes (or, for a backup whose target is missing, puts back) one stale temporary.
int clear_stale(const fs::path& file, const fs::path* target) {
  std::error_code ec;
  const std::string name = file.filename().string();
  std::string backup(1, '.');
  if (target) backup.append(target->filename().string()).append(".old-");
  if (target && starts_with(name, backup) && !fs::exists(fs::symlink_status(*target, ec))) {
    fs::rename(file, *target, ec);
    return ec ? 0 : 1;
  }
  return fs::remove_all(file, ec) > 0 && !ec ? 1 : 0;
}

}  // namespace

int remove_stale_temporaries(const std::filesystem::path& target) {
  const fs::path t = without_trailing_slash(target);
  const std::string filename = t.filename().string();
  if (filename.empty() || filename == "." || filename == "..") return 0;
  const fs::path dir = t.parent_path().empty() ? fs::path(".") : t.parent_path();
  // ".NAME.EXT.tmp-...", ".NAME.EXT.FILE.tmp-..." and ".NAME.EXT.old-..." start ".NAME.EXT.";
  // temp_sibling with the extension kept writes ".NAME.tmp-PID-N.EXT".
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) about "." + std::string.
  std::string whole(1, '.'), kept(1, '.');
  whole.append(filename).push_back('.');
  kept.append(t.stem().string()).append(".tmp-");
  const std::string backup = whole + "old-";
  std::vector<fs::path> stale;
  std::error_code ec;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!starts_with(name, whole) && !starts_with(name, kept)) continue;
    // A backup is only ever this target's (".NAME.EXT.old-"), never a longer name's.
    if (name.find(".old-") != std::string::npos && !starts_with(name, backup)) continue;
    if (process_gone(lfedit_temporary_pid(name))) stale.push_back(it->path());
  }
  int done = 0;
  // Backups last, so that a restored backup is never mistaken for anything else.
  std::sort(stale.begin(), stale.end(), [](const fs::path& a, const fs::path& b) {
    const bool ao = a.filename().string().find(".old-") != std::string::npos;
    const bool bo = b.filename().string().find(".old-") != std::string::npos;
    return ao != bo ? bo : a < b;
  });
  for (const fs::path& file : stale) done += clear_stale(file, &t);
  return done;
}

int remove_stale_temporaries_in(const std::filesystem::path& folder) {
  std::vector<fs::path> stale;
  std::error_code ec;
  for (auto it = fs::directory_iterator(folder, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    if (process_gone(lfedit_temporary_pid(it->path().filename().string())))
      stale.push_back(it->path());
  }
  int done = 0;
  for (const fs::path& file : stale) done += clear_stale(file, nullptr);
  return done;
}

void replace_folder(const std::filesystem::path& fresh, const std::filesystem::path& target) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(target, ec))) {
    fs::rename(fresh, target);
    return;
  }
  if (::renameat2(AT_FDCWD, fresh.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(fresh, ec);  // the old folder; what a kill leaves of it is a stale temporary
    return;
  }
  const fs::path backup = backup_sibling(target);
  fs::rename(target, backup);
  try {
    fs::rename(fresh, target);
  } catch (...) {
    fs::rename(backup, target, ec);
    throw;
  }
  fs::remove_all(backup, ec);
}

std::filesystem::path temp_sibling(const std::filesystem::path& target, bool keep_extension) {
  const std::filesystem::path t = without_trailing_slash(target);
  const std::string tag = process_tag("tmp");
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
    : AtomicFile(target, temp_sibling(target, /*keep_extension=*/true)) {}

AtomicFile::AtomicFile(const std::filesystem::path& target, const std::filesystem::path& temp)
    : target_(target), tmp_(temp) {
  remove_stale_temporaries(target_);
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

void write_file_atomic_via(const std::filesystem::path& file, const std::string& bytes,
                           const std::filesystem::path& temp) {
  AtomicFile out(file, temp);
  out.write(bytes.data(), bytes.size());
  out.commit();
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
