// Plots through gnuplot for the benchmarks (lf_base_private): finding the program on PATH and
// running a script that writes a PNG atomically. Not part of the public API.
#pragma once

#include <filesystem>
#include <string>

namespace lf::detail {

// Whether an executable named `program` is in one of PATH's folders.
bool on_path(const std::string& program);

// Writes `data` to a scratch file and runs gnuplot on a script that sets the pngcairo terminal
// (width x height pixels), sends the output to a temporary sibling of `png` and defines the
// gnuplot string variable `datafile` (the scratch file's name) before `commands`; the PNG then
// replaces `png` in one rename. Returns one line for the benchmark's table: "plot: PNG", or
// why there is no plot ("plot skipped: gnuplot is not on PATH", "plot failed: ...").
std::string gnuplot_png(const std::filesystem::path& png, const std::string& data,
                        const std::string& commands, int width = 900, int height = 600);

}  // namespace lf::detail
