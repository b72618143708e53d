// The plant's software joint limits (docs/control.md): after every plant step, and after a
// disturbance, a joint beyond a limit is put back on it and its velocity into the limit is
// zeroed, so it is held there. Shared by the simulator and the firmware folder's host build.
// C++11, freestanding.
#pragma once

namespace mbgen {
namespace plant {

/// lower, upper, q, qd: n entries each (an infinite limit is none).
inline void apply_joint_limits(int n, const double* lower, const double* upper, double* q,
                               double* qd) {
  for (int i = 0; i < n; ++i) {
    if (q[i] >= upper[i]) {
      q[i] = upper[i];
      if (qd[i] > 0.0) qd[i] = 0.0;
    } else if (q[i] <= lower[i]) {
      q[i] = lower[i];
      if (qd[i] < 0.0) qd[i] = 0.0;
    }
  }
}

}  // namespace plant
}  // namespace mbgen
