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

// Where a write into a folder whose contents must stay whole (a light field: NAME.lf) puts its
// temporary: beside the folder, on the same filesystem (so the rename into it is atomic), never
// inside it, since a process killed with SIGKILL cannot remove what it leaves:
// ".NAME.lf.texture.ktx2.tmp-PID-N" for `folder` NAME.lf and `file` texture.ktx2 (a `file` in a
// subfolder has its separators written as '.').
std::filesystem::path temp_beside(const std::filesystem::path& folder,
                                  const std::filesystem::path& file);

// The name an old folder is moved aside to while a new one takes its place, where the
// filesystem cannot swap the two in one step (replace_folder): ".NAME.old-PID-N".
std::filesystem::path backup_sibling(const std::filesystem::path& target);

// The process id in the name of an lfedit temporary or backup (a hidden name holding
// ".tmp-PID-N" or ".old-PID-N", as temp_sibling, temp_beside and backup_sibling make), or 0
// when `name` is not one. Readers of capture folders and light fields skip such names.
long lfedit_temporary_pid(const std::string& name);
inline bool is_lfedit_temporary(const std::filesystem::path& file) {
  return lfedit_temporary_pid(file.filename().string()) > 0;
}

// True when no process `pid` is running (kill(pid, 0) fails with ESRCH). A process of another
// user, or one whose id was reused, counts as running: its files are left alone.
bool process_gone(long pid);

// Removes the temporaries that earlier, killed lfedit runs left beside `target` (in its parent
// folder, named for it: ".NAME.EXT.tmp-PID-N...", ".NAME.tmp-PID-N.EXT", and the temp_beside
// names ".NAME.EXT.FILE.tmp-PID-N" when `target` is a folder), those of processes no longer
// running only. A backup (".NAME.EXT.old-PID-N") is put back at `target` where `target` is
// missing (a replace_folder killed between its two renames), else removed. Quiet and never
// fails (a file that cannot be removed stays). Returns how many it removed or put back.
int remove_stale_temporaries(const std::filesystem::path& target);
// The same for every lfedit temporary directly inside `folder`, whatever it was for (a light
// field folder holding what an older lfedit's pack left in it).
int remove_stale_temporaries_in(const std::filesystem::path& folder);

// Puts the complete folder `fresh` (a temp_sibling of `target`) in the place of `target`. Where
// `target` exists the two swap names in one step (renameat2 RENAME_EXCHANGE), so that the name
// always holds a complete folder, and the old one (now at `fresh`) is removed; where the
// filesystem cannot swap, the old folder is moved aside to a backup_sibling first (put back if
// the second rename fails, and by remove_stale_temporaries where a kill came between the two).
// Throws std::filesystem::filesystem_error.
void replace_folder(const std::filesystem::path& fresh, const std::filesystem::path& target);

// A file written piece by piece and put in place atomically: the pieces go to a temp_sibling of
// `target` (extension kept); commit() fsyncs, closes and renames it onto `target`. Creating one
// first removes the stale temporaries of `target` (remove_stale_temporaries). Destroyed
// without commit() (an error on the way), the temporary file is removed: nothing partial is
// ever left under either name. Errors are lf::Error "TARGET: cannot write: why".
class AtomicFile {
 public:
  explicit AtomicFile(const std::filesystem::path& target);
  // The pieces go to `temp` instead (temp_beside), which must lie on target's filesystem.
  AtomicFile(const std::filesystem::path& target, const std::filesystem::path& temp);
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

// write_file_atomic with the temporary at `temp` (temp_beside) rather than beside `file`.
void write_file_atomic_via(const std::filesystem::path& file, const std::string& bytes,
                           const std::filesystem::path& temp);

// The target with any trailing separator removed ("out.lf/" -> "out.lf"), so that parent_path()
// and filename() mean what they say.
std::filesystem::path without_trailing_slash(const std::filesystem::path& target);

// "pixel (3, 2) channel G is NaN" for the first non-finite channel of `image`, or "" when every
// channel is finite.
std::string first_nonfinite(const Image& image);

}  // namespace lf::detail
