// Loads a topology (or resolved-model) file with mbgen's numeric runtime and prints the
// joint-space mass matrix M(q), one row per line, 17 significant digits.
//
//   mass_matrix FILE Q1 Q2 ... QN
#include "mbgen/dynamics/numeric_model.hpp"
#include "mbgen/topology/model_io.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: mass_matrix FILE Q1 ... QN\n");
    return 2;
  }
  try {
    const mbgen::ResolvedModel model = mbgen::load_model_file(argv[1]);
    const mbgen::NumericModel numeric(model);
    const int n = numeric.nv();
    if (argc != 2 + n) {
      std::fprintf(stderr, "%s has %d joints: give %d angles\n", argv[1], n, n);
      return 2;
    }
    std::vector<double> q(n), M(static_cast<std::size_t>(n) * n);
    for (int i = 0; i < n; ++i) q[i] = std::strtod(argv[2 + i], nullptr);
    numeric.mass_matrix(q.data(), M.data());
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) std::printf(c + 1 < n ? "%.17g " : "%.17g\n", M[r * n + c]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  return 0;
}
