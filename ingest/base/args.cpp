// The argument parser shared by every subcommand.
#include "args.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "lf/error.hpp"

namespace lf {

namespace {

bool contains(const std::vector<std::string>& list, const std::string& s) {
  return std::find(list.begin(), list.end(), s) != list.end();
}

// "-0.5" and "-3" are values, not options.
bool looks_like_option(const std::string& s) {
  return s.size() > 1 && s[0] == '-' && !std::isdigit(static_cast<unsigned char>(s[1])) &&
         s[1] != '.';
}

std::string known_options(const std::vector<std::string>& with_value,
                          const std::vector<std::string>& flags) {
  std::string out;
  for (const auto& o : with_value) out += (out.empty() ? "" : ", ") + o + " VALUE";
  for (const auto& f : flags) {
    if (f != "--quiet") out += (out.empty() ? "" : ", ") + f;  // named once, with -q, below
  }
  return out + (out.empty() ? "" : ", ") + "-q/--quiet, -h/--help";
}

}  // namespace

Args::Args(const std::vector<std::string>& argv, const std::vector<std::string>& with_value,
           const std::vector<std::string>& flags, const std::vector<std::string>& repeatable) {
  bool only_positional = false;
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& arg = argv[i];
    if (only_positional || !looks_like_option(arg)) {
      positional_.push_back(arg);
      continue;
    }
    if (arg == "--") {
      only_positional = true;
      continue;
    }
    // "--size=512x512" is the same as "--size 512x512".
    std::string name = arg == "-q" ? std::string("--quiet") : arg;
    std::optional<std::string> inline_value;
    if (const size_t eq = arg.find('='); eq != std::string::npos && arg.rfind("--", 0) == 0) {
      name = arg.substr(0, eq);
      inline_value = arg.substr(eq + 1);
    }
    if (contains(flags, name) || name == "--quiet") {
      if (inline_value) throw Error("option " + name + " takes no value");
      flags_[name] = true;
    } else if (contains(with_value, name)) {
      std::string value;
      if (inline_value) {
        value = *inline_value;
      } else if (i + 1 < argv.size()) {
        value = argv[++i];
      } else {
        throw Error("option " + name + " needs a value");
      }
      auto& list = values_[name];
      if (!list.empty() && !contains(repeatable, name)) {
        throw Error("option " + name + " is given more than once");
      }
      list.push_back(value);
    } else {
      throw Error("unknown option '" + name +
                  "' (options here: " + known_options(with_value, flags) + ")");
    }
  }
}

bool Args::flag(const std::string& name) const { return flags_.count(name) > 0; }

std::optional<std::string> Args::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

std::vector<std::string> Args::values(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

const std::string& Args::need(size_t i, const std::string& what) const {
  if (i >= positional_.size()) throw Error("missing " + what);
  return positional_[i];
}

std::string Args::need_value(const std::string& name) const {
  auto v = value(name);
  if (!v) throw Error("missing option " + name);
  return *v;
}

void parse_size(const std::string& text, const std::string& option, int* width, int* height) {
  auto fail = [&] { return Error(option + ": expected WxH such as 512x512, got '" + text + "'"); };
  const size_t x = text.find_first_of("xX");
  if (x == std::string::npos || x == 0 || x + 1 >= text.size()) throw fail();
  auto parse = [&](const std::string& part) {
    if (part.size() > 6 ||
        !std::all_of(part.begin(), part.end(), [](unsigned char c) { return std::isdigit(c); })) {
      throw fail();
    }
    const int v = std::stoi(part);
    if (v < 1) throw Error(option + ": width and height must be at least 1, got '" + text + "'");
    return v;
  };
  const int w = parse(text.substr(0, x));
  const int h = parse(text.substr(x + 1));
  *width = w;
  *height = h;
}

double parse_number(const std::string& text, const std::string& option) {
  size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw Error(option + ": expected a number, got '" + text + "'");
  return v;
}

int parse_int(const std::string& text, const std::string& option) {
  size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size())
    throw Error(option + ": expected an integer, got '" + text + "'");
  return v;
}

int parse_positive_int(const std::string& text, const std::string& option) {
  const int v = parse_int(text, option);
  if (v < 1) throw Error(option + ": expected a positive whole number, got '" + text + "'");
  return v;
}

}  // namespace lf
