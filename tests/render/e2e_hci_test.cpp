// End to end on the real HCI light field (../shared/data/hci/cotton): ingest with the lfedit
// program, then the README's examples 1 and 2 rendered by `lfedit render` against the captured
// centre view and against a shift-and-sum of the 81 views computed here, independently of the
// renderer. Skipped where the data is absent.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lf/image.hpp"
#include "parallel.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

const char* kExample1 =
    "lightfield cotton = load(\"cotton.lf\")\n"
    "render project((0,0,0), plane(center: (0,0,-4.25), right: (0.74375,0,0), up: (0,0.74375,0)), "
    "cotton)\n";
const char* kExample2 =
    "lightfield cotton = load(\"cotton.lf\")\n"
    "param z = 4.25\n"
    "render sum(i in cameras(cotton)) project(i, plane(center: (0,0,-z), right: (0.175*z,0,0), "
    "up: (0,0.175*z,0)), cotton)\n";

// cotton.lf, ingested once per build tree and shared by the tests (a lock keeps two test
// processes from ingesting at the same time).
std::filesystem::path cotton_dir() {
  std::filesystem::path cache = std::filesystem::path(LF_BINARY_DIR) / "test-cache";
  std::filesystem::create_directories(cache);
  int fd = ::open((cache / ".lock").c_str(), O_CREAT | O_RDWR, 0644);
  EXPECT_GE(fd, 0);
  ::flock(fd, LOCK_EX);
  if (!std::filesystem::exists(cache / "cotton.lf" / "lightfield.json")) {
    auto r = run_lfedit("ingest hci '" + (shared_data() / "hci" / "cotton").string() + "' -o '" +
                        (cache / "cotton.lf").string() + "' --quiet");
    EXPECT_EQ(r.exit_code, 0) << r.output;
  }
  ::flock(fd, LOCK_UN);
  ::close(fd);
  std::ofstream(cache / "example1.lfs") << kExample1;
  std::ofstream(cache / "example2.lfs") << kExample2;
  return cache;
}

class HciCottonBackend : public ::testing::TestWithParam<const char*> {};

TEST_P(HciCottonBackend, Example1ReproducesTheCentreView) {
  LF_REQUIRE_DATA("hci/cotton");
  auto dir = cotton_dir();
  auto out = scratch_dir() / "example1.png";
  auto r = run_lfedit("render '" + (dir / "example1.lfs").string() + "' -o '" + out.string() +
                      "' --size 512x512 --backend " + GetParam() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Image got = read_image(out);
  Image want = read_image(shared_data() / "hci" / "cotton" / "input_Cam040.png");
  // A pinhole at the centre camera through the ST rectangle reads each texel at its centre:
  // identical pixels, alpha included (the README's claim), on both backends.
  const double psnr = psnr_rgba(got, want);
  EXPECT_EQ(max_abs_diff(got, want), 0.0f);
  EXPECT_EQ(psnr, INFINITY);
  std::cerr << "example 1 on " << GetParam() << ": PSNR " << psnr << " dB, max abs diff "
            << max_abs_diff(got, want) << "\n";
  RecordProperty("psnr_db", std::to_string(psnr));
}

TEST(HciCotton, ExplainShowsOneViewForThePinholeAtTheCentreCamera) {
  LF_REQUIRE_DATA("hci/cotton");
  auto dir = cotton_dir();
  auto r = run_lfedit("render '" + (dir / "example1.lfs").string() + "' --explain --size 512x512");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("views read: 1 of 81 (row 4 col 4)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("RGB (opaque: alpha is never read)"), std::string::npos) << r.output;
}

// Bilinear sample of a view at pixel coordinates (x, y) (texel centres at integers); zero where
// the point lies beyond the half-texel border, edge texels inside it — the ST rectangle's rule.
Rgba bilinear(const Image& v, double x, double y) {
  if (x < -0.5 || y < -0.5 || x > v.width - 0.5 || y > v.height - 0.5) return Rgba(0.0f);
  x = std::clamp(x, 0.0, double(v.width - 1));
  y = std::clamp(y, 0.0, double(v.height - 1));
  int x0 = std::min(int(std::floor(x)), v.width - 2),
      y0 = std::min(int(std::floor(y)), v.height - 2);
  double fx = x - x0, fy = y - y0;
  return float((1 - fx) * (1 - fy)) * v.at(x0, y0) + float(fx * (1 - fy)) * v.at(x0 + 1, y0) +
         float((1 - fx) * fy) * v.at(x0, y0 + 1) + float(fx * fy) * v.at(x0 + 1, y0 + 1);
}

TEST_P(HciCottonBackend, Example2EqualsAnIndependentShiftAndSum) {
  LF_REQUIRE_DATA("hci/cotton");
  auto dir = cotton_dir();
  std::vector<Image> views(81);
  parallel_for(0, 81, [&](size_t i) {
    char name[32];
    std::snprintf(name, sizeof name, "input_Cam%03zu.png", i);
    views[i] = read_image(shared_data() / "hci" / "cotton" / name);
  });
  const int w = views[0].width, h = views[0].height;
  for (double d : {-1.0, 0.0, 0.5, 1.0}) {
    // The focal plane with disparity d (from the benchmark's baseline and focal length): z = 4.25 /
    // (1 + d / 8.605).
    double z = 4.25 / (1.0 + d / 8.605);
    std::ostringstream set;
    set.precision(17);
    set << z;
    auto out = scratch_dir() / "example2.exr";
    auto r = run_lfedit("render '" + (dir / "example2.lfs").string() + "' -o '" + out.string() +
                        "' --size 512x512 --set z=" + set.str() + " --backend " + GetParam() +
                        " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    Image got = read_image(out);
    // Shift-and-sum: view (row, col) shows the point at p of the centre view at
    // p - d * (col - 4, row - 4).
    Image want(w, h);
    parallel_for(0, size_t(h), [&](size_t y) {
      for (int x = 0; x < w; ++x) {
        Rgba acc(0.0f);
        for (int row = 0; row < 9; ++row)
          for (int col = 0; col < 9; ++col)
            acc += bilinear(views[size_t(row * 9 + col)], x - d * (col - 4),
                            double(y) - d * (row - 4));
        want.at(x, int(y)) = acc / 81.0f;
      }
    });
    // The README's figures (colour PSNR, measured on this machine), less 1 dB. At disparity 0.5
    // the half-texel shifts put samples of the outer cameras exactly on the ST rectangle's
    // edge, where the CPU and this computation round differently: the image border's colour
    // and alpha differ there, so that case has its own, lower figures; inside the border the
    // two agree to the half-float EXR's precision.
    const bool cpu = std::string(GetParam()) == "cpu";
    const bool edge_tie = d == 0.5 && cpu;
    const double colour_db = cpu ? (edge_tie ? 52.1 : 88.9) : 60.1;
    // Measured: colour 89.9 / 89.9 / 53.1 / 89.9 dB (CPU), 61.1 to 61.3 dB (GPU); alpha 91.7 dB
    // or more, but 37.2 dB on the CPU at disparity 0.5.
    const double alpha_db = edge_tie ? 36.2 : 88.9;
    const double colour = psnr_srgb(got, want), alpha = psnr_alpha(got, want);
    EXPECT_GE(colour, colour_db) << "disparity " << d;
    EXPECT_GE(alpha, alpha_db) << "disparity " << d;
    float inner = 0.0f;
    for (int y = 2; y < h - 2; ++y)
      for (int x = 2; x < w - 2; ++x)
        for (int c = 0; c < 4; ++c)
          inner = std::max(inner, std::abs(got.at(x, y)[c] - want.at(x, y)[c]));
    EXPECT_LE(inner, cpu ? 5e-4f : 2e-3f) << "disparity " << d;
    std::cerr << "example 2 on " << GetParam() << " at disparity " << d << ": colour PSNR "
              << colour << " dB, alpha PSNR " << alpha << " dB, inside the border max abs diff "
              << inner << "\n";
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, HciCottonBackend, ::testing::Values("cpu", "gpu"));

TEST(HciCotton, PackedWithBc1RendersExample1OnBothBackends) {
  LF_REQUIRE_DATA("hci/cotton");
  auto cache = cotton_dir();
  auto dir = scratch_dir();
  std::filesystem::copy(cache / "cotton.lf", dir / "cotton.lf",
                        std::filesystem::copy_options::recursive);
  std::filesystem::copy_file(cache / "example1.lfs", dir / "example1.lfs");
  auto p = run_lfedit("pack '" + (dir / "cotton.lf").string() +
                      "' --format bc1 --encoder squish-cluster --quiet");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  ASSERT_TRUE(std::filesystem::exists(dir / "cotton.lf" / "texture.ktx2"));
  Image want = read_image(shared_data() / "hci" / "cotton" / "input_Cam040.png");
  Image got[2];
  const char* backends[2] = {"cpu", "gpu"};
  for (int k = 0; k < 2; ++k) {
    auto out = dir / (std::string(backends[k]) + ".exr");
    auto r = run_lfedit("render '" + (dir / "example1.lfs").string() + "' -o '" + out.string() +
                        "' --size 512x512 --quiet --backend " + backends[k]);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    got[k] = read_image(out);
    // Measured 43.77 dB (CPU) and 43.75 dB (GPU); the README says 43.8 on both.
    double psnr = psnr_rgba(got[k], want);
    EXPECT_GE(psnr, 42.7) << backends[k];
    std::cerr << "packed bc1 example 1 on " << backends[k] << ": PSNR " << psnr << " dB\n";
  }
  const double gpu_vs_cpu = psnr_rgba(got[1], got[0]);
  std::cerr << "packed bc1 example 1, GPU against CPU: PSNR " << gpu_vs_cpu << " dB\n";
  EXPECT_GE(gpu_vs_cpu, 59.9);  // measured 60.9 dB
}

TEST(HciCotton, BenchPeerComputesTheSameRefocusAsLfedit) {
  LF_REQUIRE_DATA("hci/cotton");
  // The OpenCV shift-and-sum and lfedit's 81-camera refocus (GPU) of the same scene: measured
  // 56.9 dB apart (llvmpipe's sRGB decoding; OpenCV's bilinear weights in fixed point).
  // Its temporary files go to a folder of the process's own under TMPDIR, removed after: a
  // file where the benchmark once put its light field stays as it was, and nothing is left.
  const auto tmp = scratch_dir() / "tmp";
  std::filesystem::create_directories(tmp);
  std::ofstream(tmp / "lfedit-bench-cotton.lf") << "another run's\n";
  const char* old_tmpdir = std::getenv("TMPDIR");
  const std::string saved = old_tmpdir ? old_tmpdir : "";
  ::setenv("TMPDIR", tmp.c_str(), 1);
  auto r = run_lfedit("bench render --quick --quiet --backend gpu --hci '" +
                      (shared_data() / "hci" / "cotton").string() + "'");
  if (old_tmpdir) {
    ::setenv("TMPDIR", saved.c_str(), 1);
  } else {
    ::unsetenv("TMPDIR");
  }
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(tmp))
    left.push_back(e.path().filename());
  EXPECT_EQ(left, std::vector<std::string>{"lfedit-bench-cotton.lf"});
  std::ifstream kept(tmp / "lfedit-bench-cotton.lf");
  std::string line;
  std::getline(kept, line);
  EXPECT_EQ(line, "another run's");
  const size_t at = r.output.find("lfedit refocus (gpu)");
  ASSERT_NE(at, std::string::npos) << r.output;
  const size_t db = r.output.find("same refocus: PSNR ", at);
  ASSERT_NE(db, std::string::npos) << r.output;
  const double psnr = std::strtod(r.output.c_str() + db + 19, nullptr);
  std::cerr << "bench peer: OpenCV against lfedit " << psnr << " dB\n";
  EXPECT_GE(psnr, 55.9) << r.output;
  EXPECT_NE(r.output.find("OpenCV shift-and-sum "), std::string::npos) << r.output;
}

}  // namespace
}  // namespace lf::test
