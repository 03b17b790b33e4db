// The memory budget (memory_budget.hpp): the override, the refusal with its numbers before any
// output exists, the working set it allows; and pack's streamed KTX2 write (Ktx2Writer), byte
// for byte the in-memory texture's.
#include "memory_budget.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>

#include "ingest_support.hpp"
#include "lf/ktx2.hpp"
#include "lf/pack.hpp"
#include "lf/synthetic.hpp"
#include "test_support.hpp"

namespace lf::test {
namespace {

namespace fs = std::filesystem;

std::string file_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Every file under `dir`, as relative names (temporary files included: they start with '.').
std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(MemoryBudget, TheMachineSaysAndTheOverrideWins) {
  {
    const MemoryAvailable a = memory_available();
    if (!std::getenv("LFEDIT_MEMORY_LIMIT")) {
      // Linux always has /proc/meminfo's MemAvailable.
      ASSERT_TRUE(a.known());
      EXPECT_GT(a.bytes, 16ULL << 20);
    }
  }
  {
    const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "3G");
    const MemoryAvailable a = memory_available();
    EXPECT_EQ(a.bytes, 3ULL << 30);
    EXPECT_EQ(a.source, "LFEDIT_MEMORY_LIMIT");
  }
  {
    const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "64m");
    EXPECT_EQ(memory_available().bytes, 64ULL << 20);
  }
  {
    const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "12345");
    EXPECT_EQ(memory_available().bytes, 12345u);
  }
  {
    const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "lots");
    const std::string e = error_of([] { memory_available(); });
    EXPECT_NE(e.find("LFEDIT_MEMORY_LIMIT"), std::string::npos) << e;
    EXPECT_NE(e.find("'lots'"), std::string::npos) << e;
  }
}

TEST(MemoryBudget, RefusesWithTheNumbers) {
  const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "2G");
  EXPECT_NO_THROW(check_memory("render", 2ULL << 30, "all of it", "nothing"));
  const std::string e = error_of([] {
    check_memory("render --backend cpu", (17ULL << 30) / 4, "1024 decoded views of 1024x1024",
                 "use --backend gpu");
  });
  EXPECT_EQ(e,
            "render --backend cpu: needs 4.25 GiB (1024 decoded views of 1024x1024) but 2.00 GiB "
            "is available (LFEDIT_MEMORY_LIMIT); use --backend gpu");
  EXPECT_EQ(gib_text(17), "17 B");
  EXPECT_EQ(gib_text(3 << 10), "3.00 KiB");
  EXPECT_EQ(gib_text(512ULL << 20), "512 MiB");
}

TEST(MemoryBudget, WorkingSetFollowsTheBudgetNotTheCount) {
  {
    const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "100M");  // a quarter: 25 MiB
    EXPECT_EQ(items_in_flight(1 << 20, 1000), 25);
    EXPECT_EQ(items_in_flight(1 << 20, 8), 8);
    EXPECT_EQ(items_in_flight(1 << 20, 1000, 5 << 20), 20);  // 5 MiB held anyway
    EXPECT_EQ(items_in_flight(200 << 20, 1000), 1);          // never below one
  }
  {
    const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "64G");  // the working set stops at 1 GiB
    EXPECT_EQ(items_in_flight(1 << 20, 100000), 1024);
  }
}

PackOptions stb_options(PackFormat format) {
  PackOptions o;
  o.format = format;
  o.encoder = BlockEncoder::StbHq;
  o.quiet = true;
  return o;
}

fs::path write_views(const fs::path& dir, int rows, int cols, int size, bool soft_alpha) {
  LightFieldInfo info = grid_info(rows, cols, size, size, ColorSpace::Srgb);
  info.alpha = soft_alpha ? AlphaMode::Premultiplied : AlphaMode::Opaque;
  write_lightfield(dir, info, make_views(info, [&](int v, int x, int y) {
                     const float a = soft_alpha ? std::clamp(0.05f * float(x + y), 0.0f, 1.0f) : 1;
                     return Rgba(a * (0.1f + 0.02f * float(x % 13) + 0.01f * float(v)),
                                 a * (0.7f - 0.015f * float(y)), a * 0.3f, a);
                   }));
  return dir;
}

TEST(PackStreams, TheFileIsTheInMemoryTextureByteForByte) {
  struct Case {
    const char* what;
    PackFormat format;
    bool soft_alpha;
    int max_layers;
  };
  const Case cases[] = {{"bc1", PackFormat::Bc1, false, 2048},
                        {"bc3 soft alpha", PackFormat::Bc3, true, 2048},
                        {"rgba8", PackFormat::Rgba8, true, 2048},
                        {"bc1 tiled 4 layers", PackFormat::Bc1, false, 4},
                        {"auto", PackFormat::Auto, true, 2048}};
  for (const Case& c : cases) {
    const fs::path dir = write_views(scratch_dir() / "p.lf", 3, 4, 36, c.soft_alpha);
    PackOptions o = stb_options(c.format);
    o.max_layers = c.max_layers;
    // A budget of about one view per batch: many batches, each written as it is encoded.
    const PackReport report = [&] {
      const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "160K");
      return pack_lightfield(dir, o);
    }();
    const std::string streamed = file_bytes(dir / "texture.ktx2");

    // The in-memory path over the same views, with the manifest the streamed one carries.
    auto lf = LightField::open_view_files(dir);
    lf->load_all_views(Channels::Rgba);
    Ktx2Texture tex = pack_texture(*lf, o, nullptr);
    LightFieldInfo info = lf->info();
    info.texture = report.texture;
    tex.key_values.emplace_back("lfedit.lightfield", manifest_to_json(info));
    const std::string in_memory = encode_ktx2(tex);
    EXPECT_EQ(streamed.size(), in_memory.size()) << c.what;
    EXPECT_TRUE(streamed == in_memory) << c.what;
    // And the manifest beside it is the one inside it.
    EXPECT_EQ(file_bytes(dir / "lightfield.json"), manifest_to_json(info)) << c.what;
    fs::remove_all(dir.parent_path());
  }
}

TEST(PackStreams, OverTheBudgetNothingIsWritten) {
  const fs::path dir = write_views(scratch_dir() / "p.lf", 2, 2, 64, false);
  const auto before = files_in(dir);
  const std::string manifest = file_bytes(dir / "lightfield.json");
  const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "20K");
  const std::string e = error_of([&] { pack_lightfield(dir, stb_options(PackFormat::Bc1)); });
  // One view of 64x64 (16 KiB) and its BC1 layer, encoded (2 KiB) and decoded (16 KiB).
  EXPECT_EQ(e.rfind("pack: needs 34.0 KiB (1 decoded view of 64x64 and a bc1 layer of 64x64 at "
                    "a time) but 20.0 KiB is available (LFEDIT_MEMORY_LIMIT)",
                    0),
            0u)
      << e;
  EXPECT_EQ(files_in(dir), before);  // no texture, no temporary file
  EXPECT_EQ(file_bytes(dir / "lightfield.json"), manifest);
}

TEST(Ktx2Writer, SameBytesAndNothingPartialOnError) {
  Ktx2Texture tex;
  tex.format = TextureFormat::Bc3Srgb;
  tex.width = 8;
  tex.height = 12;
  tex.layers = 5;
  tex.alpha_premultiplied = true;
  tex.key_values = {{"b", "two"}, {"a", "one"}};
  tex.data.resize(tex.layer_bytes() * 5);
  for (size_t i = 0; i < tex.data.size(); ++i) tex.data[i] = uint8_t(i * 7 + 3);
  const fs::path dir = scratch_dir();
  {
    Ktx2Texture fields = tex;
    fields.data.clear();
    Ktx2Writer w(dir / "t.ktx2", fields);
    w.write_layers(tex.data.data(), 2);
    w.write_layers(tex.data.data() + 2 * tex.layer_bytes(), 3);
    EXPECT_FALSE(fs::exists(dir / "t.ktx2"));  // not before finish()
    w.finish();
    EXPECT_EQ(w.bytes_written(), encode_ktx2(tex).size());
  }
  EXPECT_TRUE(file_bytes(dir / "t.ktx2") == encode_ktx2(tex));
  EXPECT_EQ(read_ktx2(dir / "t.ktx2").data, tex.data);
  {
    Ktx2Texture fields = tex;
    fields.data.clear();
    Ktx2Writer w(dir / "u.ktx2", fields);
    w.write_layers(tex.data.data(), 4);
    // Destroyed unfinished, as when an encode throws.
  }
  EXPECT_EQ(files_in(dir), std::vector<std::string>{"t.ktx2"});
}

TEST(WriteLightField, RefusedBeforeAnythingIsWrittenWhenAViewDoesNotFit) {
  const fs::path dir = scratch_dir();
  LightFieldInfo info = grid_info(2, 2, 64, 64, ColorSpace::Srgb);
  const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "100K");
  const std::string e = error_of([&] {
    write_lightfield(dir / "w.lf", info,
                     std::function<Image(int)>([&](int) { return Image(64, 64); }));
  });
  EXPECT_NE(e.find("needs 144 KiB (one view of 64x64 in flight"), std::string::npos) << e;
  EXPECT_NE(e.find("100 KiB is available (LFEDIT_MEMORY_LIMIT)"), std::string::npos) << e;
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(WriteSyntheticCapture, ViewByViewTheSamePixelsAsInMemory) {
  CaptureOptions c;
  c.rows = 2;
  c.cols = 3;
  c.width = 20;
  c.height = 12;
  const fs::path base = scratch_dir();
  const fs::path dir = base / "s.lf";
  // Few views in flight: each is rendered as it is written.
  const ScopedEnv limit("LFEDIT_MEMORY_LIMIT", "40K");
  const LightFieldInfo info = write_synthetic_capture(dir, synth_backdrop(), c, true);
  EXPECT_EQ(info.alpha, AlphaMode::Opaque);
  const Capture whole = render_capture(synth_backdrop(), c);
  auto lf = LightField::open(dir);
  auto expected = LightField::from_views(whole.info, whole.views);
  lf->load_all_views(Channels::Rgba);
  for (int v = 0; v < info.view_count(); ++v) {
    // Both stored as 8-bit sRGB: the files hold what the in-memory capture rounds to.
    EXPECT_EQ(lf->view_texels(v).srgb8, expected->view_texels(v).srgb8) << "view " << v;
  }
  // A scene with soft edges is not opaque: refused, naming the view, nothing left behind.
  const std::string e =
      error_of([&] { write_synthetic_capture(base / "t.lf", synth_spheres(), c, true); });
  EXPECT_NE(e.find("has alpha below 1"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(base / "t.lf"));
  EXPECT_EQ(files_in(base).size(), files_in(dir).size() > 0 ? files_in(base).size() : 0u);
  for (const std::string& f : files_in(base)) EXPECT_EQ(f.rfind("s.lf/", 0), 0u) << f;
}

}  // namespace
}  // namespace lf::test
