// `lfedit matte` end to end: a synthetic camera array in front of a studio wall, matted against
// its plates, ingested as a grid and composited over another light field, against the truth;
// and bad input: a clear error naming the file, a non-zero exit, nothing written.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "lf/lightfield.hpp"
#include "lf/matting.hpp"
#include "lf/synthetic.hpp"
#include "matting_capture.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

std::string q(const fs::path& p) {
  std::string quoted(1, '\'');
  quoted.append(p.string()).push_back('\'');
  return quoted;
}

size_t files_in(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return 0;
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.is_regular_file() || e.is_directory();
  return n;
}

CaptureOptions small_array(int size) {
  CaptureOptions c;
  c.rows = c.cols = 3;
  c.spacing = 0.03;
  c.st_depth = 1.0;
  c.width = c.height = size;
  return c;
}

void write_scene(const fs::path& file, const std::string& front, const std::string& back) {
  std::ofstream(file) << "lightfield front = load(\"" << front << "\")\n"
                      << "lightfield back = load(\"" << back << "\")\n"
                      << "render project((0, 0, 0), plane(center: (0, 0, -1), right: (0.5, 0, "
                         "0), up: (0, 0.5, 0)), front over back)\n";
}

// The whole path the README shows: matte -> ingest grid -> over -> render, against the scene
// rendered from the object's true light field.
TEST(MatteCli, MattedCaptureCompositesOverAnotherLightFieldLikeTheTruth) {
  const fs::path dir = scratch_dir();
  const CaptureOptions options = small_array(96);
  const matting::MattingCapture capture = matting::render_matting_capture(
      synth_spheres(), matting::synth_studio_wall(), options, 0.01, 7);
  matting::write_matting_capture(capture, dir / "capture");
  write_lightfield(dir / "truth.lf", capture.truth.info, capture.truth.views);
  CaptureOptions back = options;
  const Capture backdrop = render_capture(synth_backdrop(), back);
  write_lightfield(dir / "backdrop.lf", backdrop.info, backdrop.views);

  auto r = run_lfedit("matte " + q(dir / "capture/images") + " --plates " +
                      q(dir / "capture/plates") + " -o " + q(dir / "capture/mattes"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("view_01_01.png"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("9 mattes"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "capture/mattes/matte.json"));
  r = run_lfedit("ingest grid " + q(dir / "capture/capture.json") + " -o " + q(dir / "object.lf"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // The light field remembers how its alpha was made.
  const LightFieldInfo object = read_manifest(dir / "object.lf/lightfield.json");
  const auto matting = nlohmann::json::parse(object.provenance.matting_json);
  EXPECT_EQ(matting["method"], "bayes");
  EXPECT_EQ(matting["views"], 9);
  EXPECT_EQ(matting["parameters"]["trimap"], "automatic");

  write_scene(dir / "matted.lfs", "object.lf", "backdrop.lf");
  write_scene(dir / "truth.lfs", "truth.lf", "backdrop.lf");
  for (const char* name : {"matted", "truth"}) {
    r = run_lfedit("render " + q(dir / (std::string(name) + ".lfs")) + " -o " +
                   q(dir / (std::string(name) + ".exr")) + " --size 96x96 --backend cpu");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const Image matted = read_image(dir / "matted.exr");
  const Image truth = read_image(dir / "truth.exr");
  const double psnr = psnr_srgb(matted, truth);
  RecordProperty("psnr_db", std::to_string(psnr));
  EXPECT_GE(psnr, 32.0);
  EXPECT_TRUE(all_finite(matted));

  // The matte's alpha against the object's own alpha, view by view.
  double sad = 0.0;
  size_t n = 0;
  for (int i = 0; i < 9; ++i) {
    const std::string name = matting::matting_view_file(i / 3, i % 3);
    const Image m = read_image(dir / "capture/mattes" / name);
    const Image& t = capture.truth.views[size_t(i)];
    for (size_t p = 0; p < m.pixels.size(); ++p, ++n)
      sad += std::abs(m.pixels[p].a - t.pixels[p].a);
  }
  EXPECT_LT(sad / double(n), 0.02);
}

// The mattes are views for `ingest rig` too (RIG.json "alpha": "straight"): identity
// homographies here, so the rectified light field's alpha is the mattes' own.
TEST(MatteCli, MattesAreViewsForIngestRig) {
  const fs::path dir = scratch_dir();
  const auto cap = matting::render_matting_capture(synth_spheres(), matting::synth_studio_wall(),
                                                   small_array(32), 0.01, 9);
  matting::write_matting_capture(cap, dir);
  auto r = run_lfedit("matte " + q(dir / "images") + " --plates " + q(dir / "plates") + " -o " +
                      q(dir / "mattes") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::ordered_json rig;
  rig["format"] = "lfedit-rig";
  rig["grid"] = {{"rows", 3}, {"cols", 3}};
  rig["st"] = {{"depth", 1.0}, {"half_width", 0.5}, {"half_height", 0.5}};
  rig["view_size"] = {{"width", 32}, {"height", 32}};
  rig["alpha"] = "straight";
  nlohmann::ordered_json cameras = nlohmann::ordered_json::array();
  for (int i = 0; i < 9; ++i) {
    const std::string name = matting::matting_view_file(i / 3, i % 3);
    cameras.push_back({{"image", name},
                       {"row", i / 3},
                       {"col", i % 3},
                       {"position", {0.03 * (i % 3 - 1), 0.03 * (1 - i / 3)}},
                       {"homography", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}});
  }
  rig["cameras"] = cameras;
  std::ofstream(dir / "RIG.json") << rig.dump(2);
  r = run_lfedit("ingest rig " + q(dir / "RIG.json") + " " + q(dir / "mattes") + " -o " +
                 q(dir / "rig.lf") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const LightFieldInfo info = read_manifest(dir / "rig.lf" / "lightfield.json");
  EXPECT_NE(info.alpha, AlphaMode::Opaque);
  EXPECT_NE(info.provenance.matting_json.find("\"bayes\""), std::string::npos);
  const Image matte = read_image(dir / "mattes/view_01_01.png");
  const Image view = read_image(dir / "rig.lf" / info.views[4].file);
  ASSERT_EQ(view.width, matte.width);
  double diff = 0.0;
  for (size_t p = 0; p < view.pixels.size(); ++p)
    diff = std::max(diff, double(std::abs(view.pixels[p].a - matte.pixels[p].a)));
  EXPECT_LT(diff, 1.5 / 255.0);
}

TEST(MatteCli, TriangulationAndDifferenceFromTheCommandLine) {
  const fs::path dir = scratch_dir();
  // The object over two different walls: the second a plain dark grey.
  const CaptureOptions options = small_array(48);
  SynthScene dark;
  dark.background = Rgba(0.05f, 0.05f, 0.06f, 1.0f);
  const auto one = matting::render_matting_capture(synth_spheres(), matting::synth_studio_wall(),
                                                   options, 0.0, 1);
  const auto two = matting::render_matting_capture(synth_spheres(), dark, options, 0.0, 2);
  matting::write_matting_capture(one, dir / "one");
  matting::write_matting_capture(two, dir / "two");
  auto r = run_lfedit("matte " + q(dir / "one/images") + "," + q(dir / "two/images") +
                      " --plates " + q(dir / "one/plates") + "," + q(dir / "two/plates") + " -o " +
                      q(dir / "tri") + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "");  // quiet
  std::ifstream in(dir / "tri/matte.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["method"], "triangulation");
  EXPECT_EQ(j["images"].size(), 9u);
  double err = 0.0;
  size_t n = 0;
  for (int i = 0; i < 9; ++i) {
    const std::string name = matting::matting_view_file(i / 3, i % 3);
    const Image m = read_image(dir / "tri" / name);
    for (size_t p = 0; p < m.pixels.size(); ++p, ++n)
      err += std::abs(m.pixels[p].a - one.truth.views[size_t(i)].pixels[p].a);
  }
  EXPECT_LT(err / double(n), 0.01);  // 8-bit files, no noise

  r = run_lfedit("matte " + q(dir / "one/images") + " --plates " + q(dir / "one/plates") + " -o " +
                 q(dir / "diff") + " --method difference --noise 0.01");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(files_in(dir / "diff"), 10u);  // 9 mattes and matte.json
}

// --propagation: recorded in matte.json, the mattes' error against the truth within 10% of the
// default's (measured on the hard suite it gains a little composite PSNR for a little SAD);
// refused for another method and for a weight that is not a number from 0 to 1e6.
TEST(MatteCli, PropagationFromTheCommandLine) {
  const fs::path dir = scratch_dir();
  const auto cap = matting::render_matting_capture(synth_spheres(), matting::synth_studio_wall(),
                                                   small_array(32), 0.01, 4);
  matting::write_matting_capture(cap, dir);
  auto mean_error = [&](const std::string& out, const std::string& extra) {
    const auto r = run_lfedit("matte " + q(dir / "images") + " --plates " + q(dir / "plates") +
                              " -o " + q(dir / out) + " --quiet" + extra);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    double err = 0.0;
    size_t n = 0;
    for (int i = 0; i < 9; ++i) {
      const Image m = read_image(dir / out / matting::matting_view_file(i / 3, i % 3));
      for (size_t p = 0; p < m.pixels.size(); ++p, ++n)
        err += std::abs(m.pixels[p].a - cap.truth.views[size_t(i)].pixels[p].a);
    }
    return err / double(n);
  };
  const double plain = mean_error("plain", "");
  const double propagated = mean_error("out", " --propagation 10");
  EXPECT_LE(propagated, 1.1 * plain + 0.002) << "default " << plain;
  std::ifstream in(dir / "out/matte.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["parameters"]["propagation_weight"], 10.0);
  for (const std::string bad : {"--propagation -1", "--propagation x", "--propagation 1e9",
                                "--method difference --propagation 5"}) {
    const auto r = run_lfedit("matte " + q(dir / "images") + " --plates " + q(dir / "plates") +
                              " -o " + q(dir / "bad") + " " + bad);
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_NE(r.output.find("--propagation"), std::string::npos) << bad << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir / "bad")) << bad;
  }
}

TEST(MatteCli, AUserTrimapIsHonoured) {
  const fs::path dir = scratch_dir();
  const auto cap = matting::render_matting_capture(synth_spheres(), matting::synth_studio_wall(),
                                                   small_array(32), 0.01, 3);
  matting::write_matting_capture(cap, dir);
  fs::create_directories(dir / "trimaps");
  // Everything foreground in the top half, background in the bottom half.
  for (int i = 0; i < 9; ++i) {
    matting::Trimap t(32, 32, matting::Trimap::kForeground);
    for (size_t p = 32 * 16; p < t.label.size(); ++p) t.label[p] = matting::Trimap::kBackground;
    const std::string name = matting::matting_view_file(i / 3, i % 3);
    matting::write_trimap(dir / "trimaps" / name, t);
  }
  auto r = run_lfedit("matte " + q(dir / "images") + " --plates " + q(dir / "plates") + " -o " +
                      q(dir / "out") + " --trimap " + q(dir / "trimaps") + " --bits 16");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Image m = read_image(dir / "out/view_01_01.png");
  EXPECT_EQ(read_image_header(dir / "out/view_01_01.png").bits, 16);
  EXPECT_EQ(m.at(5, 3).a, 1.0f);
  EXPECT_EQ(m.at(20, 30).a, 0.0f);
}

// --array: the synthetic array with a real hole and a plate-coloured patch, through the
// command line; the mattes are views for ingest grid through the same manifest.
TEST(MatteCli, AnArrayTellsTheHoleFromThePatch) {
  const fs::path dir = scratch_dir();
  matting::ArrayCaptureOptions o;
  o.size = 120;
  const matting::ArrayMattingCapture a =
      matting::array_matting_capture(std::string(LF_SOURCE_DIR) + "/../shared/data", o);
  matting::write_matting_capture(a.capture, dir);
  const std::string base =
      "matte " + q(dir / "images") + " --plates " + q(dir / "plates") + " -o " + q(dir / "mattes");
  auto r = run_lfedit(base + " --array " + q(dir / "capture.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("array: depth"), std::string::npos) << r.output;
  for (int v = 0; v < 9; ++v) {
    const Image m = read_image(dir / "mattes" / matting::matting_view_file(v / 3, v % 3));
    double hole = 0.0, patch = 0.0;
    size_t nh = 0, np = 0;
    for (size_t p = 0; p < m.pixels.size(); ++p) {
      if (a.hole[size_t(v)][p]) hole += m.pixels[p].a, ++nh;
      if (a.patch[size_t(v)][p]) patch += m.pixels[p].a, ++np;
    }
    ASSERT_GT(nh, 0u);
    ASSERT_GT(np, 0u);
    EXPECT_LE(hole / double(nh), 0.05) << "view " << v;
    EXPECT_GE(patch / double(np), 0.95) << "view " << v;
  }
  std::ifstream in(dir / "mattes/matte.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["array"]["depth_estimated"].get<bool>());
  EXPECT_LT(j["array"]["near_m"].get<double>(), 0.8);
  EXPECT_GT(j["array"]["far_m"].get<double>(), 0.8);
  EXPECT_GT(j["images"][4]["array_object"].get<int>(), 0);
  EXPECT_EQ(j["parameters"]["array"], (dir / "capture.json").string());
  r = run_lfedit("ingest grid " + q(dir / "capture.json") + " -o " + q(dir / "object.lf"));
  EXPECT_EQ(r.exit_code, 0) << r.output;

  // A given range; then the refusals, each naming what is wrong and writing nothing.
  r = run_lfedit(base + " --force --quiet --array " + q(dir / "capture.json") + " --depth 0.7:0.9");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream again(dir / "mattes/matte.json");
  const auto k = nlohmann::json::parse(again);
  EXPECT_FALSE(k["array"]["depth_estimated"].get<bool>());
  EXPECT_NEAR(k["array"]["near_m"].get<double>(), 0.7, 1e-9);
  const std::string out =
      "matte " + q(dir / "images") + " --plates " + q(dir / "plates") + " -o " + q(dir / "bad");
  const auto refused = [&](const std::string& args, const std::string& named) {
    const auto res = run_lfedit(out + " " + args);
    EXPECT_NE(res.exit_code, 0) << args;
    EXPECT_NE(res.output.find(named), std::string::npos) << args << "\n" << res.output;
    EXPECT_FALSE(fs::exists(dir / "bad")) << args;
  };
  refused("--depth 0.7:0.9", "only with --array");
  refused("--array " + q(dir / "capture.json") + " --depth 0.9:0.7", "--depth");
  refused("--array " + q(dir / "capture.json") + " --depth near", "--depth");
  refused("--array " + q(dir / "capture.json") + " --method difference", "--array");
  refused("--array " + q(dir / "nothing.json"), "nothing.json");
  std::ofstream(dir / "rig.json") << R"({"format": "lfedit-rig", "grid": {"rows": 3, "cols": 3}})";
  refused("--array " + q(dir / "rig.json"), "rig.json: st");
  std::ofstream(dir / "other.json") << R"({"images": "x/cam_{row}_{col}.png", "grid": )"
                                    << R"({"rows": 3, "cols": 3}, "spacing": 0.05, )"
                                    << R"("st": {"depth": 1.0, "half_width": 0.3}})";
  refused("--array " + q(dir / "other.json"), "cam_0_0");
  std::ofstream(dir / "broken.json") << R"({"images": "x/view_{row:02}_{col:02}.png", "grid": )"
                                     << R"({"rows": 3, "cols": "three"}})";
  refused("--array " + q(dir / "broken.json"), "grid.cols");
  fs::remove(dir / "images/view_01_02.png");
  fs::remove(dir / "plates/view_01_02.png");
  refused("--array " + q(dir / "capture.json"), "row 1, col 2");
}

// --array RIG.json: unrectified cameras (each turned, zoomed and shifted by its homography),
// rectified for the evidence, the labels carried back to each camera's pixels; the mattes are
// the rig's images for ingest rig.
TEST(MatteCli, ARigOfUnrectifiedCamerasTellsTheHoleFromThePatch) {
  const fs::path dir = scratch_dir();
  matting::ArrayCaptureOptions o;
  o.size = 120;
  o.rig = true;
  const matting::ArrayMattingCapture a =
      matting::array_matting_capture(std::string(LF_SOURCE_DIR) + "/../shared/data", o);
  matting::write_rig_capture(a, dir);
  auto r = run_lfedit("matte " + q(dir / "images") + " --plates " + q(dir / "plates") + " -o " +
                      q(dir / "mattes") + " --array " + q(dir / "rig.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (int v = 0; v < 9; ++v) {
    const Image m = read_image(dir / "mattes" / matting::matting_view_file(v / 3, v % 3));
    double hole = 0.0, patch = 0.0, sad = 0.0;
    size_t nh = 0, np = 0;
    for (size_t p = 0; p < m.pixels.size(); ++p) {
      if (a.raw_hole[size_t(v)][p]) hole += m.pixels[p].a, ++nh;
      if (a.raw_patch[size_t(v)][p]) patch += m.pixels[p].a, ++np;
      sad += std::abs(m.pixels[p].a - a.raw_truth[size_t(v)].pixels[p].a);
    }
    ASSERT_GT(nh, 0u);
    ASSERT_GT(np, 0u);
    EXPECT_LE(hole / double(nh), 0.05) << "view " << v;
    EXPECT_GE(patch / double(np), 0.95) << "view " << v;
    EXPECT_LT(sad / 1000.0, 0.2) << "view " << v;  // measured 0.09 to 0.11
  }
  r = run_lfedit("ingest rig " + q(dir / "rig.json") + " " + q(dir / "mattes") + " -o " +
                 q(dir / "object.lf"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

// Bad input: every case exits non-zero, names what is wrong and writes nothing.
class MatteCliBadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = scratch_dir();
    const auto cap = matting::render_matting_capture(synth_spheres(), matting::synth_studio_wall(),
                                                     small_array(16), 0.01, 4);
    matting::write_matting_capture(cap, dir);
  }
  void expect_failure(const std::string& args, const std::string& named) {
    const auto r = run_lfedit("matte " + args);
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
    EXPECT_EQ(files_in(dir / "out"), 0u) << r.output;
  }
  fs::path dir;
};

TEST_F(MatteCliBadInput, APlateMissingForAnImage) {
  fs::remove(dir / "plates/view_02_01.png");
  expect_failure(q(dir / "images") + " --plates " + q(dir / "plates") + " -o " + q(dir / "out"),
                 "view_02_01");
}

TEST_F(MatteCliBadInput, PlatesAndImagesOfDifferentSizes) {
  write_image(dir / "plates/view_00_02.png", Image(17, 16, Rgba(0.5f, 0.5f, 0.5f, 1.0f)));
  expect_failure(q(dir / "images") + " --plates " + q(dir / "plates") + " -o " + q(dir / "out"),
                 "17x16");
}

TEST_F(MatteCliBadInput, AnEmptyFolder) {
  fs::create_directories(dir / "empty");
  expect_failure(q(dir / "empty") + " --plates " + q(dir / "plates") + " -o " + q(dir / "out"),
                 "no images");
}

TEST_F(MatteCliBadInput, ACorruptImageLeavesNoPartialOutput) {
  // A truncated PNG among good ones: the error names it, and no matte of the good ones is left.
  std::ofstream(dir / "images/view_02_02.png", std::ios::trunc) << "\x89PNG\r\n";
  expect_failure(q(dir / "images") + " --plates " + q(dir / "plates") + " -o " + q(dir / "out"),
                 "view_02_02.png");
}

TEST_F(MatteCliBadInput, OptionsThatDoNotFit) {
  const std::string base =
      q(dir / "images") + " --plates " + q(dir / "plates") + " -o " + q(dir / "out");
  expect_failure(base + " --method triangulation", "two plate folders");
  expect_failure(base + " --method nonsense", "--method");
  expect_failure(base + " --window 4", "--window");
  expect_failure(base + " --noise -1", "--noise");
  expect_failure(base + " --method difference --trimap " + q(dir / "plates"), "--trimap");
  expect_failure(q(dir / "images") + " -o " + q(dir / "out"), "--plates");
  // The output folder may not be an input folder (its images would be overwritten).
  const auto r = run_lfedit("matte " + q(dir / "images") + " --plates " + q(dir / "plates") +
                            " -o " + q(dir / "images"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("input folder"), std::string::npos) << r.output;
  EXPECT_EQ(files_in(dir / "images"), 9u);
}

}  // namespace
}  // namespace lf::test
