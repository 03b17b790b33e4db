// The sanitized runs' leak settings (issue 22), in the sanitizer tree only: the suppressions of
// tests/fuzz/lsan.supp hide the GPU driver's process-lifetime allocations, and nothing of
// lfedit's. lf_leak_probe renders on the GPU and then, with --leak, loses four blocks of its own;
// run with this process's environment (ASAN_OPTIONS, LSAN_OPTIONS and LD_PRELOAD as .ci/sanitize
// and tests/suites.txt set them), LeakSanitizer must report exactly those four.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>

namespace {

struct ProbeRun {
  int exit_code = -1;
  std::string output;
};

ProbeRun run_probe(const std::string& args) {
  // The suppressions as CI gives them; where this process was started without them (by hand),
  // the same file.
  std::string lsan = std::getenv("LSAN_OPTIONS") ? std::getenv("LSAN_OPTIONS") : "";
  if (lsan.find("suppressions=") == std::string::npos) {
    lsan += std::string(lsan.empty() ? "" : ":") + "suppressions=" LF_LSAN_SUPPRESSIONS;
  }
  const std::string cmd =
      "LSAN_OPTIONS='" + lsan + ":print_suppressions=1' '" LF_LEAK_PROBE "' " + args + " 2>&1";
  ProbeRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Sanitizer, TheTestsRunWithEveryLibraryKeptLoaded) {
  const char* preload = std::getenv("LD_PRELOAD");
  ASSERT_NE(preload, nullptr) << "LD_PRELOAD is not set: run through .ci/sanitize or ctest";
  EXPECT_NE(std::string(preload).find(LF_KEEP_MODULES), std::string::npos) << preload;
}

TEST(Sanitizer, ARenderOnTheGpuLeaksNothingOutsideTheSuppressedLibraries) {
  const ProbeRun r = run_probe("");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("lf_leak_probe: rendered"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("ERROR: LeakSanitizer"), std::string::npos) << r.output;
}

TEST(Sanitizer, LfeditsOwnLeaksAreReportedAfterARenderOnTheGpu) {
  const ProbeRun r = run_probe("--leak");
  ASSERT_NE(r.output.find("lf_leak_probe: rendered, four blocks lost"), std::string::npos)
      << r.output;
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("ERROR: LeakSanitizer: detected memory leaks"), std::string::npos)
      << r.output;
  // Each block, by the function that lost it, and no other direct leak.
  for (const char* fn : {"lfedit_probe_leak_new", "lfedit_probe_leak_malloc",
                         "lfedit_probe_leak_calloc", "lfedit_probe_leak_realloc"}) {
    EXPECT_EQ(count(r.output, fn), 1) << fn << "\n" << r.output;
  }
  EXPECT_EQ(count(r.output, "Direct leak of"), 4) << r.output;
  EXPECT_EQ(count(r.output, "Indirect leak of"), 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m,
                                std::regex("SUMMARY: AddressSanitizer: ([0-9]+) byte\\(s\\) leaked "
                                           "in ([0-9]+) allocation\\(s\\)")))
      << r.output;
  EXPECT_EQ(m[1].str(), std::to_string(128 + 200 + 300 + 128)) << r.output;
  EXPECT_EQ(m[2].str(), "4") << r.output;
}

}  // namespace
