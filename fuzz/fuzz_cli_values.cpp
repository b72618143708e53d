// libFuzzer target: the command line's value parsers (number lists, gains). The first input
// byte picks the parser and a size, the rest is the option's text. Each parser either returns
// finite numbers of the size it promises or throws UsageError (exit 2 in the tool); anything
// else is a bug (docs/fuzzing.md).
#include "cli_common.hpp"
#include "scenario_options.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

namespace {

void require_finite(const Eigen::MatrixXd& m) {
  if (!m.allFinite()) __builtin_trap();
}

void parse(std::uint8_t selector, const std::string& text) {
  using namespace mbgen::cli;
  const int n = 1 + (selector >> 2) % 8;
  switch (selector & 3) {
    case 0: {
      const Eigen::VectorXd v = parse_vector("--q", text, n);
      if (!text.empty() && v.size() != n) __builtin_trap();
      require_finite(v);
      break;
    }
    case 1:
      require_finite(parse_numbers("--amplitude", text));
      break;
    default: {
      const Eigen::MatrixXd K = parse_gain("--kp", text, n);
      if (K.rows() != n || K.cols() != n) __builtin_trap();
      require_finite(K);
      break;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  try {
    parse(data[0], std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  } catch (const mbgen::cli::UsageError&) {
    // A refusal with a message.
  }
  return 0;
}
