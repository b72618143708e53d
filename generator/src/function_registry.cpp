// Look-ups in the registry of emitted functions (function_registry.hpp).
#include "mbgen/generator/function_registry.hpp"

#include <fmt/format.h>

namespace mbgen::generator {

const FunctionSpec* find_function(const std::string& name) {
  for (const FunctionSpec& f : kEmittedFunctions)
    if (name == f.name) return &f;
  return nullptr;
}

std::string size_text(ArraySize size) {
  std::string text;
  auto term = [&text](int factor, const char* unit) {
    if (factor == 0) return;
    if (!text.empty()) text += " + ";
    if (*unit == '\0') text += std::to_string(factor);
    else text += factor == 1 ? std::string(unit) : fmt::format("{}*{}", factor, unit);
  };
  term(size.per_n2, "n*n");
  term(size.per_n, "n");
  term(size.constant, "");
  return text.empty() ? "0" : text;
}

}  // namespace mbgen::generator
