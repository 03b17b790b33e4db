// Names of the IR's enumerations and the IR printer.
#include <sstream>

#include "diagnostics.hpp"
#include "ir.hpp"
#include "lf/scene.hpp"

namespace lf::ir {

const char* type_name(Type t) {
  switch (t) {
    case Type::Number:
      return "number";
    case Type::Vec3:
      return "vector";
    case Type::Plane:
      return "plane";
    case Type::Lens:
      return "lens";
    case Type::Transform:
      return "transform";
    case Type::Warp:
      return "warp";
    case Type::LightField:
      return "lightfield";
    case Type::Image:
      return "image";
    case Type::Clear:
      return "clear";
    case Type::BlendFactor:
      return "blend factor";
    case Type::ApplyFn:
      return "apply function";
  }
  return "?";
}

const char* porter_duff_name(PorterDuff op) {
  // The spelling of the function form in the language.
  switch (op) {
    case PorterDuff::Clear:
      return "clear";
    case PorterDuff::Copy:
      return "copy";
    case PorterDuff::Dest:
      return "dest";
    case PorterDuff::Over:
      return "over";
    case PorterDuff::DestOver:
      return "dest_over";
    case PorterDuff::In:
      return "in";
    case PorterDuff::DestIn:
      return "dest_in";
    case PorterDuff::Out:
      return "out";
    case PorterDuff::DestOut:
      return "dest_out";
    case PorterDuff::Atop:
      return "atop";
    case PorterDuff::DestAtop:
      return "dest_atop";
    case PorterDuff::Xor:
      return "xor";
    case PorterDuff::Plus:
      return "plus";
  }
  return "?";
}

const char* op_name(Op op) {
  switch (op) {
    case Op::Constant:
      return "constant";
    case Op::Param:
      return "param";
    case Op::LensVar:
      return "lens_var";
    case Op::Neg:
      return "neg";
    case Op::Add:
      return "add";
    case Op::Sub:
      return "sub";
    case Op::Mul:
      return "mul";
    case Op::Div:
      return "div";
    case Op::MakeVec3:
      return "vec3";
    case Op::MakePlane:
      return "plane";
    case Op::Translate:
      return "translate";
    case Op::Rotate:
      return "rotate";
    case Op::Scale:
      return "scale";
    case Op::Compose:
      return "compose";
    case Op::LensCameras:
      return "cameras";
    case Op::LensDisk:
      return "disk";
    case Op::LensPoints:
      return "points";
    case Op::WarpTransform:
      return "transform";
    case Op::WarpTwist:
      return "twist";
    case Op::WarpBlend:
      return "blend";
    case Op::WarpGlsl:
      return "glsl_warp";
    case Op::WarpLut:
      return "lut";
    case Op::WarpToLight:
      return "to_light";
    case Op::BlendZero:
      return "blend_zero";
    case Op::BlendOne:
      return "blend_one";
    case Op::BlendAlpha:
      return "blend_alpha";
    case Op::BlendOneMinusAlpha:
      return "blend_one_minus_alpha";
    case Op::BlendGlsl:
      return "glsl_blend";
    case Op::Load:
      return "load";
    case Op::ClearField:
      return "clear_field";
    case Op::At:
      return "at";
    case Op::PorterDuffOp:
      return "porter_duff";
    case Op::Composite:
      return "composite";
    case Op::Multiply:
      return "multiply";
    case Op::Apply:
      return "apply";
    case Op::Warp:
      return "warp";
    case Op::Project:
      return "project";
    case Op::Sum:
      return "sum";
  }
  return "?";
}

namespace {

const char* apply_fn_name(ApplyFn fn) {
  switch (fn) {
    case ApplyFn::Multiply:
      return "multiply";
    case ApplyFn::Screen:
      return "screen";
    case ApplyFn::Add:
      return "add";
    case ApplyFn::Min:
      return "min";
    case ApplyFn::Max:
      return "max";
    case ApplyFn::Glsl:
      return "glsl";
  }
  return "?";
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void print_node(const Node& n, std::ostringstream& out) {
  using lang::format_number;
  if (n.op == Op::Constant) {
    if (n.type == Type::Vec3) {
      out << "(vec3 " << format_number(n.vec.x) << " " << format_number(n.vec.y) << " "
          << format_number(n.vec.z) << ")";
    } else {
      out << format_number(n.number);
    }
    return;
  }
  out << "(" << (n.op == Op::PorterDuffOp ? porter_duff_name(n.pd) : op_name(n.op));
  // The attributes that are not kids, in the order scene.hpp documents them.
  switch (n.op) {
    case Op::Param:
      out << " ";
      if (n.text.empty()) {
        out << "#" << n.index;
      } else {
        out << n.text;
      }
      break;
    case Op::LensVar:
    case Op::Sum:
      out << " " << n.text << " " << n.index;
      break;
    case Op::Load:
      out << " " << n.index << " " << quoted(n.text);
      break;
    case Op::WarpLut:
      out << " " << quoted(n.text);
      break;
    case Op::WarpGlsl:
    case Op::BlendGlsl:
      out << " " << n.text;
      break;
    case Op::Apply:
      out << " " << (n.apply_fn == ApplyFn::Glsl ? n.text : apply_fn_name(n.apply_fn));
      break;
    case Op::LensDisk:
      out << " " << format_number(n.number);
      break;
    default:
      break;
  }
  for (const auto& k : n.kids) {
    out << " ";
    print_node(*k, out);
  }
  out << ")";
}

}  // namespace

std::string print(const Node& n) {
  std::ostringstream out;
  print_node(n, out);
  return out.str();
}

}  // namespace lf::ir
