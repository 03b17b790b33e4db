// The operators of the language against hand-computed answers, and their identities.
#include <gtest/gtest.h>

#include "eval_support.hpp"

namespace lf::test {
namespace {

const Rgba kA(0.42f, 0.14f, 0.07f, 0.7f);  // premultiplied: straight (0.6, 0.2, 0.1), alpha 0.7
const Rgba kB(0.04f, 0.12f, 0.32f, 0.4f);  // straight (0.1, 0.3, 0.8), alpha 0.4

LightFieldMap constants() {
  return {{"/mem/a.lf", constant_lightfield(kA)}, {"/mem/b.lf", constant_lightfield(kB)}};
}

const std::string kDecls =
    "lightfield A = load(\"/mem/a.lf\")\nlightfield B = load(\"/mem/b.lf\")\n";

Rgba centre_pixel(const std::string& expr) {
  Image im = render_text(kDecls + "render " + kPinhole + expr + ")\n", constants(), 4, 4);
  return im.at(1, 2);
}

void expect_rgba(const Rgba& got, const Rgba& want, const std::string& what) {
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], 1e-5) << what << " channel " << c;
}

struct PdCase {
  const char* expr;
  Rgba want;
};

// The Porter-Duff table written out with the numbers of kA and kB: alpha A = 0.7, B = 0.4.
TEST(Operators, AllTwelvePorterDuffOperatorsMatchHandComputedValues) {
  const Rgba a = kA, b = kB;
  const PdCase cases[] = {
      {"clear", Rgba(0.0f)},
      {"clear(A, B)", Rgba(0.0f)},
      {"copy(A)", a},
      {"dest(B)", b},
      {"A over B", a + 0.3f * b},
      {"dest_over(A, B)", 0.6f * a + b},
      {"A in B", 0.4f * a},
      {"dest_in(A, B)", 0.7f * b},
      {"A out B", 0.6f * a},
      {"dest_out(A, B)", 0.3f * b},
      {"A atop B", 0.4f * a + 0.3f * b},
      {"dest_atop(A, B)", 0.6f * a + 0.7f * b},
      {"A xor B", 0.6f * a + 0.3f * b},
      {"A + B", a + b},
  };
  for (const auto& c : cases) expect_rgba(centre_pixel(c.expr), c.want, c.expr);
}

TEST(Operators, CompositeWithEveryFactorEqualsTheNamedOperator) {
  const char* pairs[][2] = {
      {"composite(0, 0, A, B)", "clear"},
      {"composite(1, 0, A, B)", "copy(A)"},
      {"composite(0, 1, A, B)", "dest(B)"},
      {"composite(1, 1-alpha, A, B)", "A over B"},
      {"composite(1-alpha, 1, A, B)", "dest_over(A, B)"},
      {"composite(alpha, 0, A, B)", "A in B"},
      {"composite(0, alpha, A, B)", "dest_in(A, B)"},
      {"composite(1-alpha, 0, A, B)", "A out B"},
      {"composite(0, 1-alpha, A, B)", "dest_out(A, B)"},
      {"composite(alpha, 1-alpha, A, B)", "A atop B"},
      {"composite(1-alpha, alpha, A, B)", "dest_atop(A, B)"},
      {"composite(1-alpha, 1-alpha, A, B)", "A xor B"},
      {"composite(1, 1, A, B)", "A + B"},
  };
  for (const auto& p : pairs) expect_rgba(centre_pixel(p[0]), centre_pixel(p[1]), p[0]);
  // alpha and 1-alpha read the other operand: composite(alpha, alpha) = A*aB + B*aA.
  expect_rgba(centre_pixel("composite(alpha, alpha, A, B)"), 0.4f * kA + 0.7f * kB,
              "composite(alpha, alpha)");
}

TEST(Operators, MultiplyAndApplyBuiltins) {
  const Rgba a = kA, b = kB;
  expect_rgba(centre_pixel("A * B"), a * b, "A * B");
  expect_rgba(centre_pixel("apply(multiply, A, B)"), a * b, "multiply");
  expect_rgba(centre_pixel("apply(screen, A, B)"), a + b - a * b, "screen");
  expect_rgba(centre_pixel("apply(add, A, B)"), a + b, "add");
  expect_rgba(centre_pixel("apply(min, A, B)"), glm::min(a, b), "min");
  expect_rgba(centre_pixel("apply(max, A, B)"), glm::max(a, b), "max");
}

// Identities on a light field with varying colour and soft alpha.
class Identities : public ::testing::Test {
 protected:
  void SetUp() override {
    lfs_ = {{"/mem/s.lf", synthetic_lightfield(synth_spheres(), 3, 24)},
            {"/mem/w.lf", synthetic_lightfield(synth_backdrop(), 3, 24)},
            // Alpha only 0 or 1: a hard-edged pattern.
            {"/mem/h.lf", make_lightfield(3, 3, 24, 24, [](int v, int x, int y) {
               bool on = ((x / 3 + y / 5 + v) % 3) != 0;
               return on ? Rgba(0.2f + 0.03f * x, 0.5f, 0.01f * y, 1.0f) : Rgba(0.0f);
             })}};
  }
  Image render(const std::string& expr) {
    return render_text(
        "lightfield S = load(\"/mem/s.lf\")\nlightfield W = load(\"/mem/w.lf\")\n"
        "lightfield H = load(\"/mem/h.lf\")\nrender " +
            std::string(kPinhole) + expr + ")\n",
        lfs_, 24, 24);
  }
  static Image alpha_of(const Image& im) {
    Image out = im;
    for (auto& p : out.pixels) p = Rgba(p.a);
    return out;
  }
  LightFieldMap lfs_;
};

TEST_F(Identities, OverClearIsIdentity) {
  Image s = render("S");
  expect_images_near(render("S over clear"), s, 1e-6f, "S over clear");
  expect_images_near(render("clear over S"), s, 1e-6f, "clear over S");
  expect_images_near(render("S + clear"), s, 1e-6f, "S + clear");
  expect_images_near(render("copy(S)"), s, 1e-6f, "copy(S)");
}

TEST_F(Identities, InCommutesInAlpha) {
  expect_images_near(alpha_of(render("S in W")), alpha_of(render("W in S")), 1e-6f, "alpha of in");
  expect_images_near(alpha_of(render("S in H")), alpha_of(render("H in S")), 1e-6f, "alpha of in");
}

TEST_F(Identities, OutOfItselfIsClearForBinaryAlpha) {
  Image h = render("H");
  bool has_both = false, has_zero = false;
  for (const auto& p : h.pixels) {
    has_both |= p.a == 1.0f;
    has_zero |= p.a == 0.0f;
  }
  ASSERT_TRUE(has_both && has_zero) << "the test light field must have alpha 0 and 1";
  expect_images_near(render("H out H"), Image(24, 24), 1e-6f, "H out H");
  expect_images_near(render("H xor H"), Image(24, 24), 1e-6f, "H xor H");
  expect_images_near(render("H in H"), h, 1e-6f, "H in H");
}

TEST_F(Identities, OverIsAssociativeAndAtopKeepsDestinationAlpha) {
  expect_images_near(render("(S over H) over W"), render("S over (H over W)"), 1e-5f, "assoc");
  expect_images_near(alpha_of(render("S atop H")), alpha_of(render("H")), 1e-6f, "atop alpha");
}

TEST_F(Identities, OperatorsCommuteWithProjection) {
  // An image is a light field indexed by pixel: combining before or after projection agrees.
  std::string p = std::string(kPinhole);
  for (const char* op : {"over", "in", "out", "atop", "xor", "+", "*"}) {
    Image before = render(std::string("S ") + op + " W");
    Image after = render_text(
        "lightfield S = load(\"/mem/s.lf\")\nlightfield W = load(\"/mem/w.lf\")\nrender " + p +
            "S) " + op + " " + p + "W)\n",
        lfs_, 24, 24);
    expect_images_near(before, after, 1e-6f, op);
  }
}

}  // namespace
}  // namespace lf::test
