// Shared pieces of the libFuzzer targets (tests/fuzz/README.md): a scratch folder per process
// under /dev/shm for parsers that read a path, and the one rule of every target: lf::Error is the
// parser's answer to bad input and is caught; anything else escaping (a library's raw exception,
// std::bad_alloc, lf::InternalError from an LF_CHECK) terminates the run and is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "lf/error.hpp"

namespace lf::fuzz {

// This process's scratch folder (/dev/shm/lfedit-fuzz-PID, or under $TMPDIR where /dev/shm is
// missing), created on first use and removed when the process exits normally.
const std::filesystem::path& scratch();

// Writes `size` bytes to scratch() / name (replacing it) and returns the path.
std::filesystem::path write_input(const std::string& name, const uint8_t* data, size_t size);
std::filesystem::path write_input(const std::string& name, std::string_view text);

// After an ingest that succeeded: the light field written at `dir` must open again (its manifest
// reads back and validates: no NaN or Inf, a consistent grid). Aborts, a finding, otherwise.
void expect_readable_lightfield(const std::filesystem::path& dir);

// Runs `body`, catching lf::Error only.
template <typename Body>
void expect_errors_only(Body&& body) {
  try {
    body();
  } catch (const lf::Error&) {
  }
}

}  // namespace lf::fuzz
