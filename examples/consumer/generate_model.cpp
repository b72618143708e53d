// Generates a model's C code with mbgen's symbolic generator and prints each emitted
// function's name and operation count, as `mbgen generate --stats` reports them.
//
//   generate_model FILE
#include "mbgen/generator/emit.hpp"
#include "mbgen/topology/model_io.hpp"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: generate_model FILE\n");
    return 2;
  }
  try {
    const mbgen::ResolvedModel model = mbgen::load_model_file(argv[1]);
    const mbgen::generator::GeneratedCode code =
        mbgen::generator::generate(model, mbgen::generator::GenerateOptions{});
    for (const auto& f : code.functions)
      std::printf("%s %ld\n", f.name.c_str(), static_cast<long>(f.ops.total()));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  return 0;
}
