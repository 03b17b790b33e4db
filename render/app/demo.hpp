// `lfedit demo`: the whole pipeline on built-in synthetic captures (render/app/demo.cpp).
#pragma once

#include <string>
#include <vector>

namespace lf {

int run_demo(const std::vector<std::string>& args);
extern const char* const kDemoUsageText;

}  // namespace lf
