// The checker: every form of the language reference checks and lowers to the IR it means, constants
// fold, params stay symbolic until bound, and loads of one file share an entry.
#include <fstream>

#include "lang_testing.hpp"

namespace lf::test {
namespace {

using ir::Op;
using ir::Type;

// The canonical pinhole's eye and screen, as ir::print writes them.
const std::string kCanonical = "(vec3 0 0 0) (plane (vec3 0 0 -1) (vec3 1 0 0) (vec3 0 1 0))";

// A declaration block using every declaration form.
const std::string kDeclarationBlock = R"(
lightfield flower = load("flower.lf")          # packed or unpacked, same syntax
lightfield flower2 = flower at translate(0.3, 0, 0) * rotate(axis: (0,1,0), degrees: 30)
param depth = 2.0 in [0.5, 10.0]               # overridable: lfedit render --set depth=3; a slider in the viewer
plane focal = plane(center: (0, 0, -depth), right: (depth, 0, 0), up: (0, depth, 0))
glsl apply screen2(vec4 a, vec4 b) { return a + b - a * b; }
glsl warp wobble(Ray r) { r.origin.x += 0.01 * sin(20.0 * r.origin.y); return r; }
glsl blend half(vec4 c) { return 0.5; }
render sum(i in disk(center: (0,0,0), right: (0.05,0,0), up: (0,0.05,0), samples: 64)) project(i, focal, flower2 over flower)
)";

TEST(LangCheck, LanguageDeclarationBlock) {
  Scene s = scene_of(kDeclarationBlock);
  ASSERT_EQ(s.lightfields.size(), 1u);
  EXPECT_EQ(s.lightfields[0].name, "flower");
  EXPECT_EQ(s.lightfields[0].path, "flower.lf");
  EXPECT_EQ(s.lightfields[0].loc.line, 2);
  EXPECT_EQ(s.lightfields[0].loc.column, 21);
  ASSERT_EQ(s.params.size(), 1u);
  EXPECT_EQ(s.params[0].name, "depth");
  EXPECT_EQ(s.params[0].value, 2.0);
  EXPECT_EQ(s.params[0].min, 0.5);
  EXPECT_EQ(s.params[0].max, 10.0);
  ASSERT_EQ(s.glsl.size(), 3u);
  EXPECT_EQ(s.glsl[0].kind, GlslFunction::Kind::Apply);
  EXPECT_EQ(s.glsl[1].kind, GlslFunction::Kind::Warp);
  EXPECT_EQ(s.glsl[2].kind, GlslFunction::Kind::Blend);
  EXPECT_EQ(s.glsl[2].body, " return 0.5; ");
  EXPECT_FALSE(s.implicit_project);
  EXPECT_EQ(s.render->type, Type::Image);
  EXPECT_EQ(ir::print(*s.render),
            "(sum i 0 (disk 64 (vec3 0 0 0) (vec3 0.05 0 0) (vec3 0 0.05 0)) "
            "(project (lens_var i 0) "
            "(plane (vec3 0 0 (neg (param depth))) (vec3 (param depth) 0 0) "
            "(vec3 0 (param depth) 0)) "
            "(over (at (load 0 \"flower.lf\") (compose (translate (vec3 0.3 0 0)) "
            "(rotate (vec3 0 1 0) 30))) (load 0 \"flower.lf\"))))");
}

TEST(LangCheck, DeclarationsAreSharedSubtrees) {
  Scene s = scene_of(kDeclarationBlock);
  const ir::Node& over = s.render->body().field();
  ASSERT_EQ(over.op, Op::PorterDuffOp);
  const ir::Node& flower2 = over.a();
  EXPECT_EQ(&flower2.field(), &over.b());  // `flower` is one node
}

TEST(LangCheck, Example1CentralView) {
  Scene s = scene_of(R"(# 1. the central view of a 9x9 HCI light field, reproduced exactly
lightfield cotton = load("cotton.lf")
render project((0,0,0), plane(center: (0,0,-4.25), right: (0.74375,0,0), up: (0,0.74375,0)), cotton)
)");
  EXPECT_EQ(ir::print(*s.render),
            "(project (vec3 0 0 0) (plane (vec3 0 0 -4.25) (vec3 0.74375 0 0) "
            "(vec3 0 0.74375 0)) (load 0 \"cotton.lf\"))");
}

TEST(LangCheck, Example2RefocusStaysSymbolicUntilBound) {
  Scene s = scene_of(R"(lightfield cotton = load("cotton.lf")
# 2. refocused on a plane at depth z through all 81 cameras (shift-and-sum)
param z = 4.25
render sum(i in cameras(cotton)) project(i, plane(center: (0,0,-z), right: (0.175*z,0,0), up: (0,0.175*z,0)), cotton)
)");
  EXPECT_EQ(ir::print(*s.render),
            "(sum i 0 (cameras (load 0 \"cotton.lf\")) (project (lens_var i 0) "
            "(plane (vec3 0 0 (neg (param z))) (vec3 (mul 0.175 (param z)) 0 0) "
            "(vec3 0 (mul 0.175 (param z)) 0)) (load 0 \"cotton.lf\")))");
  EXPECT_FALSE(s.params[0].min.has_value());

  set_param(s, "z", 2.0);
  ir::NodePtr bound = bind_params(s, s.render);
  EXPECT_EQ(ir::print(*bound),
            "(sum i 0 (cameras (load 0 \"cotton.lf\")) (project (lens_var i 0) "
            "(plane (vec3 0 0 -2) (vec3 0.35 0 0) (vec3 0 0.35 0)) (load 0 \"cotton.lf\")))");
  // Binding leaves the scene's own tree alone and reuses subtrees without params.
  EXPECT_NE(ir::print(*s.render), ir::print(*bound));
  EXPECT_EQ(&bound->lens(), &s.render->lens());
}

TEST(LangCheck, Example3MultiFocal) {
  Scene s = scene_of(R"(lightfield front = load("front.lf")
lightfield back = load("back.lf")
plane front_plane = plane(center: (0,0,-1), right: (0.5,0,0), up: (0,0.5,0))
plane back_plane = plane(center: (0,0,-3), right: (1.5,0,0), up: (0,1.5,0))
# 3. multi-focal: each light field has its own focal plane, one shared aperture
render sum(i in disk(center: (0,0,0), right: (0.04,0,0), up: (0,0.04,0), samples: 48))
         project(i, front_plane, front) over project(i, back_plane, back)
)");
  const ir::Node& sum = *s.render;
  ASSERT_EQ(sum.op, Op::Sum);
  EXPECT_EQ(sum.lens().samples(), 48);
  const ir::Node& over = sum.body();
  ASSERT_EQ(over.op, Op::PorterDuffOp);
  EXPECT_EQ(over.pd, ir::PorterDuff::Over);
  EXPECT_EQ(over.type, Type::Image);
  EXPECT_EQ(over.a().op, Op::Project);
  EXPECT_EQ(over.b().op, Op::Project);
  EXPECT_EQ(over.b().field().lightfield_index(), 1);
}

TEST(LangCheck, Example4Deformation) {
  Scene s = scene_of(R"(lightfield giraffe = load("giraffe.lf")
lightfield flower = load("flower.lf")
# 4. deformation: twisted giraffe over twisted flower
render project(warp(giraffe, twist(axis: (0,1,0), origin: (0,0,0), degrees_per_metre: 180))
               over warp(flower, twist(axis: (0,1,0), origin: (0,0,0), degrees_per_metre: 180)))
)");
  const std::string twist = "(twist (vec3 0 1 0) (vec3 0 0 0) 180)";
  EXPECT_EQ(ir::print(*s.render), "(project " + kCanonical +
                                      " (over (warp (load 0 \"giraffe.lf\") " + twist +
                                      ") (warp (load 1 \"flower.lf\") " + twist + ")))");
}

TEST(LangCheck, Example5RefractionAndHighlight) {
  Scene s = scene_of(R"(lightfield background = load("background.lf")
lightfield highlight = load("highlight.lf")
# 5. refraction plus a specular highlight through a glass sphere
render project(apply(add, warp(background, lut("sphere_refraction.lut")), warp(highlight, lut("sphere_reflection.lut"))))
)");
  EXPECT_EQ(ir::print(*s.render),
            "(project " + kCanonical +
                " (apply add (warp (load 0 \"background.lf\") (lut \"sphere_refraction.lut\")) "
                "(warp (load 1 \"highlight.lf\") (lut \"sphere_reflection.lut\"))))");
}

TEST(LangCheck, Example6Shadow) {
  Scene s = scene_of(R"(lightfield giraffe = load("giraffe.lf")
lightfield flower = load("flower.lf")
# 6. a hard shadow of the giraffe on the flower, composited over it
render project(giraffe over (warp(giraffe, to_light(light: (1,2,0), receiver: flower)) out flower))
)");
  EXPECT_EQ(ir::print(*s.render),
            "(project " + kCanonical +
                " (over (load 0 \"giraffe.lf\") (out (warp (load 0 \"giraffe.lf\") (to_light "
                "(vec3 1 2 0) (load 1 \"flower.lf\"))) (load 1 \"flower.lf\"))))");
}

// ---- precedence, lowered ----------------------------------------------------------------------

const std::string kFields = R"(
lightfield L = load("l.lf")
lightfield A = load("a.lf")
lightfield B = load("b.lf")
lightfield C = load("c.lf")
transform T1 = translate(1, 0, 0)
transform T2 = scale(2)
)";

// The field under the implicit projection of `render EXPR`.
std::string lowered_field(const std::string& expr) {
  Scene s = scene_of(kFields + "render " + expr);
  EXPECT_TRUE(s.implicit_project);
  EXPECT_EQ(s.render->op, Op::Project);
  return ir::print(s.render->field());
}

TEST(LangCheck, PrecedenceLowered) {
  EXPECT_EQ(lowered_field("L at T1 * T2 over B"),
            "(over (at (load 0 \"l.lf\") (compose (translate (vec3 1 0 0)) (scale 2))) "
            "(load 2 \"b.lf\"))");
  EXPECT_EQ(lowered_field("A over B + C"),
            "(over (load 1 \"a.lf\") (plus (load 2 \"b.lf\") (load 3 \"c.lf\")))");
  EXPECT_EQ(lowered_field("A over B over C"),
            "(over (load 1 \"a.lf\") (over (load 2 \"b.lf\") (load 3 \"c.lf\")))");
  EXPECT_EQ(lowered_field("A * B"), "(multiply (load 1 \"a.lf\") (load 2 \"b.lf\"))");
}

TEST(LangCheck, SumBodyExtentLowered) {
  Scene s = scene_of(kFields +
                     "render sum(i in points((0,0,0), (1,0,0))) project(i, plane(center: "
                     "(0,0,-1), right: (1,0,0), up: (0,1,0)), A) over project(B)");
  ASSERT_EQ(s.render->op, Op::Sum);
  EXPECT_EQ(s.render->lens().op, Op::LensPoints);
  EXPECT_EQ(s.render->lens().points().size(), 2u);
  EXPECT_EQ(s.render->body().op, Op::PorterDuffOp);  // the over is inside the sum
}

TEST(LangCheck, AllTwelvePorterDuffOperatorsAndPlus) {
  using PD = ir::PorterDuff;
  const std::pair<std::string, PD> forms[] = {
      {"clear(A, B)", PD::Clear},
      {"copy(A, B)", PD::Copy},
      {"dest(A, B)", PD::Dest},
      {"over(A, B)", PD::Over},
      {"dest_over(A, B)", PD::DestOver},
      {"in(A, B)", PD::In},
      {"dest_in(A, B)", PD::DestIn},
      {"out(A, B)", PD::Out},
      {"dest_out(A, B)", PD::DestOut},
      {"atop(A, B)", PD::Atop},
      {"dest_atop(A, B)", PD::DestAtop},
      {"xor(A, B)", PD::Xor},
      {"plus(A, B)", PD::Plus},
      {"A in B", PD::In},
      {"A out B", PD::Out},
      {"A atop B", PD::Atop},
      {"A xor B", PD::Xor},
      {"A + B", PD::Plus},
  };
  for (const auto& [form, pd] : forms) {
    Scene s = scene_of(kFields + "render project(" + form + ")");
    const ir::Node& n = s.render->field();
    EXPECT_EQ(n.op, Op::PorterDuffOp) << form;
    EXPECT_EQ(n.pd, pd) << form;
    EXPECT_EQ(n.type, Type::LightField) << form;
  }
}

TEST(LangCheck, OneOperandFormsKeepTheOtherAsClear) {
  EXPECT_EQ(lowered_field("copy(A)"), "(copy (load 1 \"a.lf\") (clear_field))");
  EXPECT_EQ(lowered_field("dest(B)"), "(dest (clear_field) (load 2 \"b.lf\"))");
  Scene s = scene_of(kFields + "render clear()");
  EXPECT_EQ(s.render->op, Op::ClearField);
  EXPECT_EQ(s.render->type, Type::Clear);
  EXPECT_FALSE(s.implicit_project);
}

TEST(LangCheck, ClearCombinesWithEitherKind) {
  Scene s = scene_of(kFields +
                     "image i = clear over project(A)\nlightfield l = clear\n"
                     "render i over project(l at T1) over clear");
  EXPECT_EQ(s.render->type, Type::Image);
  Scene only_clear = scene_of("render clear over clear");
  EXPECT_EQ(only_clear.render->type, Type::Clear);
}

TEST(LangCheck, CompositeFactorsAndApplyFunctions) {
  Scene s = scene_of(kFields +
                     "glsl blend half(vec4 c) { return 0.5; }\n"
                     "glsl apply mix2(vec4 a, vec4 b) { return a; }\n"
                     "render project(composite(0, 1 - alpha, A, composite(alpha, half, "
                     "B, apply(mix2, C, apply(max, A, B)))))");
  EXPECT_EQ(ir::print(s.render->field()),
            "(composite (blend_zero) (blend_one_minus_alpha) (load 1 \"a.lf\") (composite "
            "(blend_alpha) (glsl_blend half) (load 2 \"b.lf\") (apply mix2 (load 3 \"c.lf\") "
            "(apply max (load 1 \"a.lf\") (load 2 \"b.lf\")))))");
  const ir::Node& inner = s.render->field().b();
  EXPECT_EQ(inner.factor_b().glsl_index(), 0);  // half is glsl[0]
  EXPECT_EQ(inner.b().apply_fn, ir::ApplyFn::Glsl);
  EXPECT_EQ(inner.b().glsl_index(), 1);  // mix2 is glsl[1]
  EXPECT_EQ(lowered_field("composite(1, 0, A, B)"),
            "(composite (blend_one) (blend_zero) (load 1 \"a.lf\") (load 2 \"b.lf\"))");
}

TEST(LangCheck, WarpsOfEveryKind) {
  Scene s = scene_of(kFields +
                     "glsl warp wobble(Ray r) { return r; }\n"
                     "warp w = blend(transform(T1), wobble, w1: (0,0,0), w2: (1,0,0))\n"
                     "render project(warp(A, w) over warp(B, wobble))");
  EXPECT_EQ(ir::print(s.render->field()),
            "(over (warp (load 1 \"a.lf\") (blend (transform (translate (vec3 1 0 0))) "
            "(glsl_warp wobble) (vec3 0 0 0) (vec3 1 0 0))) (warp (load 2 \"b.lf\") "
            "(glsl_warp wobble)))");
  EXPECT_EQ(s.render->field().a().warp().f2().glsl_index(), 0);
}

TEST(LangCheck, TransformsAndTranslateForms) {
  Scene s = scene_of(kFields +
                     "vector v = (1, 2, 3)\n"
                     "render L at translate(v) * translate(x: 1, z: 3, y: 2) * "
                     "rotate(degrees: 90, axis: (0, 0, 1)) * scale(s: 0.5)");
  EXPECT_EQ(ir::print(s.render->field()),
            "(at (load 0 \"l.lf\") (compose (compose (compose (translate (vec3 1 2 3)) "
            "(translate (vec3 1 2 3))) (rotate (vec3 0 0 1) 90)) (scale 0.5)))");
}

TEST(LangCheck, CamerasOfAnInstance) {
  Scene s = scene_of(kFields +
                     "lightfield moved = L at T1 at T2\n"
                     "render sum(i in cameras(moved)) project(i, plane((0,0,-1), "
                     "(1,0,0), (0,1,0)), moved)");
  EXPECT_EQ(s.render->lens().op, Op::LensCameras);
  EXPECT_EQ(s.render->lens().instance().op, Op::At);
}

TEST(LangCheck, NestedSumsIndexLensVariablesByDepth) {
  Scene s = scene_of(kFields +
                     "render sum(i in points((0,0,0))) sum(j in disk(center: i, right: "
                     "(1,0,0), up: (0,1,0), samples: 4)) project(i + j, plane((0,0,-1), "
                     "(1,0,0), (0,1,0)), A)");
  const ir::Node& outer = *s.render;
  const ir::Node& inner = outer.body();
  EXPECT_EQ(outer.depth(), 0);
  EXPECT_EQ(inner.depth(), 1);
  EXPECT_EQ(ir::print(inner.lens().center()), "(lens_var i 0)");
  EXPECT_EQ(ir::print(inner.body().eye()), "(add (lens_var i 0) (lens_var j 1))");
}

// ---- folding ----------------------------------------------------------------------------------

TEST(LangCheck, ConstantArithmeticFolds) {
  Scene s = scene_of(
      "number a = 2 * 3 - 1 / 4\n"
      "vector v = (a, -a, 1) * 2 + (1, 1, 1) / 2 - -(0, 0, 1)\n"
      "point p = 2 * v\n"
      "render project(p, plane(p, v * (1, 1, 0), (0, a, 0)), clear)");
  const ir::Node& project = *s.render;
  ASSERT_TRUE(project.eye().is_constant());
  EXPECT_EQ(project.eye().vec, Vec3(24.0, -22.0, 7.0));
  EXPECT_EQ(ir::print(project.screen()), "(plane (vec3 24 -22 7) (vec3 12 -11 0) (vec3 0 5.75 0))");
}

TEST(LangCheck, ParamsStaySymbolicAndFoldWhenBound) {
  Scene s = scene_of(
      "param z = 4.25 in [1, 10]\nnumber w = 0.175 * z\n"
      "render project((0, 0, 1 - 1), plane((0, 0, -z), (w, 0, 0), (0, w, 0)), "
      "(clear at rotate((0, 1, 0), w)) over (clear at rotate((1, 0, 0), w)))");
  const ir::Node& screen = s.render->screen();
  EXPECT_EQ(ir::print(screen.right()), "(vec3 (mul 0.175 (param z)) 0 0)");
  EXPECT_TRUE(s.render->eye().is_constant());

  set_param_assignment(s, "z=2");
  EXPECT_EQ(s.params[0].value, 2.0);
  ir::NodePtr bound = bind_params(s, s.render);
  EXPECT_EQ(ir::print(bound->screen()), "(plane (vec3 0 0 -2) (vec3 0.35 0 0) (vec3 0 0.35 0))");
  // The bound tree keeps the sharing of `w`.
  const ir::Node& over = bound->field();
  EXPECT_TRUE(over.a().transform().degrees().is_constant());
  EXPECT_EQ(&over.a().transform().degrees(), &over.b().transform().degrees());
}

TEST(LangCheck, BindParamsKeepsLensVariables) {
  Scene s = scene_of(
      "param k = 1\nrender sum(i in points((0,0,0))) project(i * k, "
      "plane((0,0,-1),(1,0,0),(0,1,0)), clear)");
  ir::NodePtr bound = bind_params(s, s.render);
  EXPECT_EQ(ir::print(bound->body().eye()), "(mul (lens_var i 0) 1)");
}

TEST(LangCheck, LongChainsWithinTheDepthBoundCheck) {
  std::string sum = "1", over = "clear";
  for (int i = 0; i < 900; ++i) {
    sum += " + 1";
    over += " over clear";
  }
  Scene s = scene_of("number n = " + sum + "\nrender " + over + " at scale(n)");
  EXPECT_EQ(s.render->op, Op::PorterDuffOp);
  const ir::Node* last = s.render.get();
  while (last->op == Op::PorterDuffOp) last = &last->b();
  EXPECT_EQ(ir::print(*last), "(at (clear_field) (scale 901))");
}

// ---- loads and paths --------------------------------------------------------------------------

TEST(LangCheck, LoadsOfOneFileShareAnEntry) {
  Scene s = parse_scene_text(
      "lightfield a = load(\"data/x.lf\")\n"
      "lightfield b = load(\"data/./x.lf\")\n"
      "lightfield c = load(\"/abs/y.lf\")\n"
      "render project(a over b over c over load(\"data/sub/../x.lf\"))",
      "/scenes/s.lfs");
  ASSERT_EQ(s.lightfields.size(), 2u);
  EXPECT_EQ(s.lightfields[0].path, "/scenes/data/x.lf");
  EXPECT_EQ(s.lightfields[0].name, "a");
  EXPECT_EQ(s.lightfields[1].path, "/abs/y.lf");
  EXPECT_EQ(s.lightfields[1].name, "c");
  const ir::Node& over = s.render->field();
  EXPECT_EQ(over.a().lightfield_index(), 0);
  EXPECT_EQ(over.b().a().lightfield_index(), 0);
  EXPECT_EQ(over.b().b().a().lightfield_index(), 1);
  EXPECT_EQ(over.b().b().b().lightfield_index(), 0);
}

TEST(LangCheck, InlineLoadHasNoName) {
  Scene s = parse_scene_text("render load(\"x.lf\")", "dir/s.lfs");
  ASSERT_EQ(s.lightfields.size(), 1u);
  EXPECT_EQ(s.lightfields[0].name, "");
  EXPECT_EQ(s.lightfields[0].path, "dir/x.lf");
  EXPECT_TRUE(s.implicit_project);
  EXPECT_EQ(s.render_loc.line, 1);
  EXPECT_EQ(s.render_loc.column, 8);
}

TEST(LangCheck, LutPathsResolveAgainstTheSceneFolder) {
  Scene s = parse_scene_text("render warp(load(\"a.lf\"), lut(\"t/r.lut\"))", "/s/x.lfs");
  EXPECT_EQ(s.render->field().warp().lut_path(), "/s/t/r.lut");
}

TEST(LangCheck, ParseSceneReadsTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / "lf_lang_check_test";
  std::filesystem::create_directories(dir);
  const auto file = dir / "s.lfs";
  {
    std::ofstream out(file);
    out << "lightfield a = load(\"a.lf\")\nrender a\n";
  }
  Scene s = parse_scene(file);
  EXPECT_EQ(s.file, file);
  EXPECT_EQ(s.lightfields[0].path, dir / "a.lf");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lf::test
