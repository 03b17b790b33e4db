// Names of the temporary siblings that atomic writes build before renaming into place.
#pragma once

#include <filesystem>

namespace lf::detail {

// A fresh name beside `target`, hidden (leading dot) and unique within this process and among
// processes (it holds the process id): ".NAME.tmp-PID-N.EXT" when `keep_extension` (image
// writers choose the format by extension), else ".NAME.EXT.tmp-PID-N".
std::filesystem::path temp_sibling(const std::filesystem::path& target, bool keep_extension);

// The target with any trailing separator removed ("out.lf/" -> "out.lf"), so that parent_path()
// and filename() mean what they say.
std::filesystem::path without_trailing_slash(const std::filesystem::path& target);

}  // namespace lf::detail
