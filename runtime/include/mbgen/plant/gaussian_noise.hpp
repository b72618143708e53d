// The measurement noise (docs/control.md): N(0, 1) draws from std::mt19937_64, whose sequence
// the standard fixes exactly, through mbgen's own Box-Muller transform (the standard library's
// normal distributions differ between implementations), so a seed gives the same draws
// everywhere: in the simulator and in the firmware folder's host build. C++11, no heap.
#pragma once

#include <math.h>
#include <stdint.h>

#include <random>

namespace mbgen {
namespace plant {

class GaussianNoise {
 public:
  explicit GaussianNoise(uint64_t seed) : engine_(seed), has_spare_(false), spare_(0.0) {}

  /// The next draw; they come in pairs (cos, then sin, of one Box-Muller angle).
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double two_pi = 6.283185307179586476925286766559;
    const double u1 = uniform(), u2 = uniform();
    const double r = sqrt(-2.0 * log(u1));
    spare_ = r * sin(two_pi * u2);
    has_spare_ = true;
    return r * cos(two_pi * u2);
  }

 private:
  double uniform() {   // 53 random bits, offset by half a unit: never 0, never 1
    return (static_cast<double>(engine_() >> 11) + 0.5) * (1.0 / 9007199254740992.0);
  }
  std::mt19937_64 engine_;
  bool has_spare_;
  double spare_;
};

}  // namespace plant
}  // namespace mbgen
