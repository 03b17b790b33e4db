#include "fuzz_support.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "lf/lightfield.hpp"

namespace lf::fuzz {

namespace fs = std::filesystem;

namespace {

void remove_scratch() {
  std::error_code ec;
  fs::remove_all(scratch(), ec);
}

}  // namespace

const fs::path& scratch() {
  static const fs::path dir = [] {
    std::error_code ec;
    fs::path root = "/dev/shm";
    if (!fs::is_directory(root, ec)) root = fs::temp_directory_path();
    fs::path d = root / ("lfedit-fuzz-" + std::to_string(::getpid()));
    fs::remove_all(d, ec);
    fs::create_directories(d);
    std::atexit(remove_scratch);
    return d;
  }();
  return dir;
}

fs::path write_input(const std::string& name, const uint8_t* data, size_t size) {
  const fs::path file = scratch() / name;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", file.c_str());
    std::abort();
  }
  return file;
}

fs::path write_input(const std::string& name, std::string_view text) {
  return write_input(name, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

void expect_readable_lightfield(const fs::path& dir) {
  try {
    (void)read_manifest(dir / "lightfield.json");
  } catch (const lf::Error& e) {
    std::fprintf(stderr,
                 "fuzz: the ingest succeeded but wrote a light field that does not open: %s\n",
                 e.what());
    std::abort();
  }
}

}  // namespace lf::fuzz
