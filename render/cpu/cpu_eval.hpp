// The CPU reference evaluator's operators on premultiplied RGBA and its evaluation of a compiled
// field program. Private to the renderer (lf_cpu_private): the GPU is tested against these.
#pragma once

#include "field_program.hpp"
#include "lf/geometry.hpp"
#include "lf/image.hpp"

namespace lf::detail {

// The operators on premultiplied RGBA, shared by fields and images.
Rgba porter_duff(ir::PorterDuff op, const Rgba& a, const Rgba& b);
Rgba composite(ir::Op fa, ir::Op fb, const Rgba& a, const Rgba& b);
Rgba apply_builtin(ir::ApplyFn fn, const Rgba& a, const Rgba& b);
Rgba combine(const FieldNode& node, const Rgba& a, const Rgba& b);

// The radiance a field program gives a ray: node i of `program` (the root by default).
Rgba eval_field_node(const FieldProgram& program, int i, const Ray& ray);
inline Rgba eval_field(const FieldProgram& program, const Ray& ray) {
  return eval_field_node(program, int(program.nodes.size()) - 1, ray);
}

}  // namespace lf::detail
