// The IR's shared machinery: named accessors, the Mutator, the one warp push-down, the table of
// operator facts and the one constant folder.
#include <set>
#include <tuple>

#include "cpu_eval.hpp"
#include "eval_support.hpp"
#include "field_program.hpp"
#include "lang_testing.hpp"

namespace lf::test {
namespace {

using ir::Node;
using ir::NodePtr;
using ir::Op;

// The field a scene renders through the canonical pinhole (`render FIELD`).
NodePtr field_of(const Scene& s) {
  EXPECT_EQ(s.render->op, Op::Project);
  return s.render->field_ptr();
}

const std::string kLoads =
    "lightfield A = load(\"a.lf\")\nlightfield B = load(\"b.lf\")\nparam z = 1\n";

// ---- accessors --------------------------------------------------------------------------------

TEST(IrAccessors, NameTheirParts) {
  Scene s = scene_of(kLoads +
                     "render sum(i in points((0,0,0))) project(i, plane((0,0,-z),(1,0,0),(0,1,0)), "
                     "composite(alpha, 1, A at translate(z,0,0), warp(B, transform(scale(2)))))");
  const Node& sum = *s.render;
  EXPECT_EQ(sum.depth(), 0);
  EXPECT_EQ(sum.lens().op, Op::LensPoints);
  const Node& project = sum.body();
  EXPECT_EQ(project.eye().lens_depth(), 0);
  EXPECT_EQ(ir::print(project.screen().center()), "(vec3 0 0 (neg (param z)))");
  EXPECT_EQ(project.screen().center().z().operand().param_index(), 0);
  const Node& c = project.field();
  EXPECT_EQ(c.factor_a().op, Op::BlendAlpha);
  EXPECT_EQ(c.factor_b().op, Op::BlendOne);
  EXPECT_EQ(c.a().field().lightfield_index(), 0);
  EXPECT_EQ(ir::print(c.a().transform()), "(translate (vec3 (param z) 0 0))");
  EXPECT_EQ(c.b().field().lightfield_index(), 1);
  EXPECT_EQ(c.b().warp().transform().factor().number, 2.0);
}

TEST(IrAccessors, CheckTheOp) {
  Scene s = scene_of(kLoads + "render A over B");
  const Node& over = *field_of(s);
  EXPECT_THROW(over.eye(), InternalError);
  EXPECT_THROW(over.a().transform(), InternalError);
  EXPECT_THROW(over.glsl_index(), InternalError);
  try {
    over.a().param_index();
    ADD_FAILURE() << "param_index() of a load";
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("param_index() used on a load node"), std::string::npos)
        << e.what();
  }
}

// ---- the Mutator ------------------------------------------------------------------------------

// Replaces every Param by the constant 7, without folding, counting the nodes it visits.
class ParamsToSeven : public ir::Mutator {
 public:
  int visits = 0;

 protected:
  NodePtr visit(const NodePtr& n) override {
    ++visits;
    if (n->op == Op::Param) return ir::constant(7.0, n->loc);
    return mutate_kids(n);
  }
};

TEST(IrMutator, SharesUnchangedSubtreesAndRebuildsChangedOnes) {
  Scene s = scene_of(kLoads +
                     "number w = 2 * z\n"
                     "render project((0,0,0), plane((0,0,-1),(1,0,0),(0,1,0)), "
                     "(A at translate(w,0,0)) over (B at scale(w)))");
  ParamsToSeven m;
  NodePtr out = m.mutate(s.render);
  EXPECT_NE(out, s.render);
  // Untouched: the eye, the screen and the loads are the input's nodes.
  EXPECT_EQ(&out->eye(), &s.render->eye());
  EXPECT_EQ(&out->screen(), &s.render->screen());
  const Node& over_in = s.render->field();
  const Node& over_out = out->field();
  EXPECT_EQ(&over_out.a().field(), &over_in.a().field());
  EXPECT_EQ(&over_out.b().field(), &over_in.b().field());
  // Rebuilt: everything above a param.
  EXPECT_NE(&over_out, &over_in);
  EXPECT_NE(&over_out.a(), &over_in.a());
  EXPECT_EQ(ir::print(over_out.a().transform()), "(translate (vec3 (mul 2 7) 0 0))");
  EXPECT_EQ(ir::print(over_out.b().transform()), "(scale (mul 2 7))");
  // `w` is one node in the input, so it is one node in the output, rewritten once.
  const Node& w_a = over_out.a().transform().offset().x();
  const Node& w_b = over_out.b().transform().factor();
  EXPECT_EQ(&w_a, &w_b);
  int visits = m.visits;
  ParamsToSeven again;
  again.mutate(s.render);
  EXPECT_EQ(again.visits, visits);
  std::set<const Node*> distinct;
  struct Collect : ir::Visitor {
    std::set<const Node*>* seen;
    void visit(const Node& n) override {
      seen->insert(&n);
      ir::Visitor::visit(n);
    }
  } collect;
  collect.seen = &distinct;
  collect.visit(*s.render);
  EXPECT_EQ(size_t(visits), distinct.size());
}

TEST(IrMutator, ReturnsTheInputWhenNothingChanges) {
  Scene s = scene_of(kLoads + "render project((0,0,0), plane((0,0,-1),(1,0,0),(0,1,0)), A)");
  ParamsToSeven m;
  EXPECT_EQ(m.mutate(s.render), s.render);
  // bind_params is a Mutator: a tree without params comes back as it is.
  EXPECT_EQ(bind_params(s, s.render), s.render);
}

// ---- the warp push-down -----------------------------------------------------------------------

TEST(IrPushDown, WarpAndAtReachTheLeaves) {
  Scene s = scene_of(kLoads + "render warp(A over B, twist((0,1,0), (0,0,0), 10)) at scale(z)");
  NodePtr lowered = ir::push_warps_to_leaves(field_of(s));
  EXPECT_EQ(ir::print(*lowered),
            "(over "
            "(at (warp (load 0 \"a.lf\") (twist (vec3 0 1 0) (vec3 0 0 0) 10)) (scale (param z))) "
            "(at (warp (load 1 \"b.lf\") (twist (vec3 0 1 0) (vec3 0 0 0) 10)) "
            "(scale (param z))))");
  // The moved nodes keep their places and share their warps and transforms with the input.
  const Node& at = *field_of(s);
  EXPECT_EQ(lowered->a().loc.column, at.loc.column);
  EXPECT_EQ(&lowered->a().transform(), &at.transform());
  EXPECT_EQ(&lowered->b().field().warp(), &at.field().warp());
}

TEST(IrPushDown, NestedCombinersAndClear) {
  Scene s = scene_of(kLoads +
                     "render warp(plus(composite(alpha, 1, A at translate(1,0,0), clear), B), "
                     "transform(rotate((0,1,0), 30)))");
  NodePtr lowered = ir::push_warps_to_leaves(field_of(s));
  const std::string warp = "(transform (rotate (vec3 0 1 0) 30))";
  EXPECT_EQ(ir::print(*lowered),
            "(plus (composite (blend_alpha) (blend_one) "
            "(warp (at (load 0 \"a.lf\") (translate (vec3 1 0 0))) " +
                warp +
                ") "
                "(warp (clear_field) " +
                warp +
                ")) "
                "(warp (load 1 \"b.lf\") " +
                warp + "))");
  // Each operand is now one ray chain, outermost step first.
  const ir::RayChain a = ir::ray_chain(lowered->a().a());
  ASSERT_EQ(a.steps.size(), 2u);
  EXPECT_EQ(a.steps[0]->op, Op::Warp);
  EXPECT_EQ(a.steps[1]->op, Op::At);
  EXPECT_EQ(a.leaf->op, Op::Load);
  EXPECT_TRUE(a.rigid());
  EXPECT_EQ(ir::ray_chain(lowered->a().b()).leaf->op, Op::ClearField);
  EXPECT_EQ(ir::ray_chain(lowered->b()).steps.size(), 1u);
}

TEST(IrPushDown, SharesWhatItDoesNotMove) {
  Scene s = scene_of(kLoads + "render warp(A at scale(2), twist((0,1,0),(0,0,0),5)) over B");
  NodePtr field = field_of(s);
  EXPECT_EQ(ir::push_warps_to_leaves(field), field);
  const ir::RayChain c = ir::ray_chain(field->a());
  ASSERT_EQ(c.steps.size(), 2u);
  EXPECT_FALSE(c.affine(0));
  EXPECT_TRUE(c.affine(1));
  EXPECT_FALSE(c.rigid());
}

TEST(IrPushDown, RayChainsNeedALoweredField) {
  Scene s = scene_of(kLoads + "render (A over B) at scale(2)");
  EXPECT_THROW(ir::ray_chain(*field_of(s)), InternalError);
  EXPECT_NO_THROW(ir::ray_chain(ir::push_warps_to_leaves(field_of(s))->a()));
}

// The CPU's compile_field works on the lowered form: one leaf per light field reference, each
// with the whole chain above it.
TEST(IrPushDown, CompileFieldGetsOneLeafPerChain) {
  Scene s = scene_of(kLoads +
                     "render (warp(A over B, twist((0,1,0), (0,0,0), 10)) at "
                     "translate(0, 0, z)) + clear");
  SceneNeeds needs;
  needs.lightfields.resize(2);
  needs.lightfields[0].lf = constant_lightfield(Rgba(1.0f));
  needs.lightfields[1].lf = constant_lightfield(Rgba(0.5f));
  detail::EvalContext cx{&s, &needs};
  detail::FieldProgram prog = detail::compile_field(cx, *field_of(s), detail::Env{});
  ASSERT_EQ(prog.nodes.size(), 5u);  // A, B, over, clear, plus
  for (size_t i : {size_t(0), size_t(1)}) {
    const detail::FieldNode& leaf = prog.nodes[i];
    ASSERT_EQ(leaf.kind, detail::FieldNode::Kind::Leaf);
    EXPECT_EQ(leaf.lightfield_index, int(i));
    ASSERT_EQ(leaf.chain.size(), 2u);
    EXPECT_EQ(leaf.chain[0].kind, detail::RayOp::Kind::Affine);  // at: translate(0, 0, 1)^-1
    EXPECT_EQ(leaf.chain[0].m[3][2], -1.0);
    EXPECT_EQ(leaf.chain[1].kind, detail::RayOp::Kind::Twist);
    EXPECT_FALSE(leaf.rigid);
  }
  EXPECT_EQ(prog.nodes[2].kind, detail::FieldNode::Kind::Combine);
  EXPECT_EQ(prog.nodes[2].a, 0);
  EXPECT_EQ(prog.nodes[2].b, 1);
  EXPECT_EQ(prog.nodes[3].kind, detail::FieldNode::Kind::Clear);
  EXPECT_EQ(prog.nodes[4].pd, ir::PorterDuff::Plus);
}

// ---- operator facts ---------------------------------------------------------------------------

TEST(IrFacts, EveryOpHasAnEntryWithItsOwnName) {
  std::set<std::string> names;
  for (int i = 0; i < ir::kOpCount; ++i) {
    const ir::OpFacts& f = ir::op_facts(Op(i));
    EXPECT_STRNE(f.name, "?") << "op " << i;
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    EXPECT_STREQ(ir::op_name(Op(i)), f.name);
  }
  std::set<std::string> pd_names;
  for (int i = 0; i < ir::kPorterDuffCount; ++i)
    EXPECT_TRUE(pd_names.insert(ir::op_facts(ir::PorterDuff(i)).name).second);
  for (int i = 0; i < ir::kApplyFnCount; ++i) EXPECT_STRNE(ir::op_facts(ir::ApplyFn(i)).name, "?");
  EXPECT_THROW(ir::op_facts(Op(ir::kOpCount)), InternalError);
}

TEST(IrFacts, PorterDuffNamesAreTheCheckersFunctions) {
  for (int i = 0; i < ir::kPorterDuffCount; ++i) {
    const ir::PorterDuff pd = ir::PorterDuff(i);
    const std::string name = ir::op_facts(pd).name;
    Scene s = scene_of(kLoads + "render " + name + "(A, B)");
    const Node& n = *field_of(s);
    ASSERT_EQ(n.op, Op::PorterDuffOp) << name;
    EXPECT_EQ(n.pd, pd);
    EXPECT_EQ(ir::operator_name(n), name);
  }
}

// The colour a Porter-Duff operator or composite() gives changes with an operand's alpha exactly
// where the table says it reads that alpha (the CPU's formulas are the definitions).
TEST(IrFacts, AlphaReadersAgreeWithTheEvaluator) {
  const Rgba a(0.2f, 0.3f, 0.1f, 0.5f), b(0.1f, 0.2f, 0.4f, 0.6f);
  Rgba a2 = a, b2 = b;
  a2.a = 0.9f;
  b2.a = 0.1f;
  auto rgb_differs = [](const Rgba& x, const Rgba& y) {
    return x.r != y.r || x.g != y.g || x.b != y.b;
  };
  for (int i = 0; i < ir::kPorterDuffCount; ++i) {
    const ir::PorterDuff pd = ir::PorterDuff(i);
    const ir::OpFacts& f = ir::op_facts(pd);
    const Rgba base = detail::porter_duff(pd, a, b);
    EXPECT_EQ(f.reads_alpha_a, rgb_differs(base, detail::porter_duff(pd, a2, b))) << f.name;
    EXPECT_EQ(f.reads_alpha_b, rgb_differs(base, detail::porter_duff(pd, a, b2))) << f.name;
  }
  for (Op factor : {Op::BlendZero, Op::BlendOne, Op::BlendAlpha, Op::BlendOneMinusAlpha}) {
    const Rgba base = detail::composite(factor, Op::BlendOne, a, b);
    EXPECT_EQ(ir::op_facts(factor).reads_other_alpha,
              rgb_differs(base, detail::composite(factor, Op::BlendOne, a, b2)))
        << ir::op_name(factor);
  }
}

// The checker's composite() forms that equal a Porter-Duff operator read the same alphas.
TEST(IrFacts, CompositeFormsReadTheAlphaOfTheirOperator) {
  const std::pair<const char*, const char*> same[] = {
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
  for (const auto& [composite, pd] : same) {
    Scene c = scene_of(kLoads + "render " + composite);
    Scene p = scene_of(kLoads + "render " + pd);
    for (int k = 0; k < 2; ++k)
      EXPECT_EQ(ir::reads_alpha(*field_of(c), k), ir::reads_alpha(*field_of(p), k))
          << composite << ", operand " << k;
  }
}

TEST(IrFacts, BackendRefusals) {
  // Every built-in warp renders on both backends; only GLSL is the GPU's alone.
  for (Op op : {Op::WarpLut, Op::WarpToLight, Op::WarpBlend, Op::WarpTransform}) {
    EXPECT_EQ(ir::op_facts(op).cpu_refusal, nullptr) << ir::op_name(op);
    EXPECT_EQ(ir::op_facts(op).gpu_refusal, nullptr) << ir::op_name(op);
  }
  EXPECT_EQ(ir::op_facts(Op::WarpGlsl).gpu_refusal, nullptr);
  EXPECT_NE(ir::op_facts(Op::WarpGlsl).cpu_refusal, nullptr);
  EXPECT_EQ(ir::op_facts(Op::WarpTwist).cpu_refusal, nullptr);
  EXPECT_EQ(ir::op_facts(Op::WarpTwist).gpu_refusal, nullptr);
}

TEST(IrFacts, ApplyFunctionsCarryTheirRefusalsOnTheNode) {
  Scene glsl = scene_of(kLoads +
                        "glsl apply mix2(vec4 a, vec4 b) { return a; }\n"
                        "render apply(mix2, project(A), project(B))");
  Scene builtin = scene_of(kLoads + "render apply(screen, project(A), project(B))");
  ASSERT_EQ(glsl.render->op, Op::Apply);
  EXPECT_STREQ(ir::operator_name(*glsl.render), "apply");
  EXPECT_NE(ir::op_facts(*glsl.render).cpu_refusal, nullptr);
  EXPECT_EQ(ir::op_facts(*builtin.render).cpu_refusal, nullptr);
  EXPECT_TRUE(ir::reads_alpha(*builtin.render, 0));
  Scene add = scene_of(kLoads + "render apply(add, project(A), project(B))");
  EXPECT_FALSE(ir::reads_alpha(*add.render, 0));
}

// ---- folding ----------------------------------------------------------------------------------

// What the checker folds from literals, bind_params folds from params: the same tree.
TEST(IrFold, CheckerAndBindParamsAgree) {
  const std::string body =
      "render project((0,0,0), plane((1, 2, w) * w, (w * 0.5,0,0), (0,-w,0)), A at scale(w))";
  Scene literal = scene_of(kLoads + "number w = (1 + 2) * 3 / 2 - 1\n" + body);
  Scene param = scene_of(kLoads + "number w = (1 + 2) * 3 / z - 1\n" + body);
  EXPECT_NE(ir::print(*param.render), ir::print(*literal.render));
  set_param(param, "z", 2.0);
  EXPECT_EQ(ir::print(*bind_params(param, param.render)), ir::print(*literal.render));
  EXPECT_TRUE(literal.render->screen().right().is_constant());
}

// A fold that fails reports the same error at the same place from either.
TEST(IrFold, ErrorsAtTheSamePlace) {
  auto first_line = [](const std::string& s) { return s.substr(0, s.find('\n')); };
  const std::tuple<const char*, const char*, double, const char*> cases[] = {
      {"number w = 10 / ", "0", 0.0, "division by zero"},
      {"number w = 1e308 * ", "10", 10.0, "this value is not a finite number"},
  };
  for (const auto& [decl, literal, value, expected] : cases) {
    const std::string render = "\nrender A at scale(w)";
    std::string checker = scene_error(kLoads + decl + literal + render);
    EXPECT_NE(checker.find(expected), std::string::npos) << checker;
    Scene s = scene_of(kLoads + decl + "z" + render);
    set_param(s, "z", value);
    std::string bound;
    try {
      bind_params(s, s.render);
      ADD_FAILURE() << "bind_params folded " << decl << value;
    } catch (const Error& e) {
      bound = e.what();
    }
    EXPECT_EQ(first_line(bound), first_line(checker));
  }
}

TEST(IrFold, ArithmeticIsSharedWithEvaluation) {
  EXPECT_EQ(ir::arithmetic(Op::Sub, 5.0, 3.0), 2.0);
  EXPECT_EQ(ir::arithmetic(Op::Div, Vec3(2.0, 4.0, 6.0), Vec3(2.0)), Vec3(1.0, 2.0, 3.0));
  EXPECT_EQ(ir::arithmetic(Op::MakeVec3, Vec3(1.0), Vec3(2.0), Vec3(3.0)), Vec3(1.0, 2.0, 3.0));
  EXPECT_THROW(ir::arithmetic(Op::Load, 1.0, 2.0), InternalError);
}

}  // namespace
}  // namespace lf::test
