// The functions mbgen emits for every model, one row each in the order they are emitted: the name
// (the C function <prefix>_<name> and the C++ wrapper's member <name>), the inputs (n entries
// each), the outputs with their sizes in terms of n, and a line that says what it computes.
//
// Everything that lists the emitted functions reads this table: the emitter (emit.cpp: one
// derivation step per row), the C++ wrapper it writes (one member function per row), the loader
// of compiled code (compiled_model.cpp) and the profiler. docs/generator.md shows the same table;
// tests/test_function_registry.cpp holds the docs, mbgen::NumericModel and the loader to it.
#pragma once

#include <array>
#include <cstddef>
#include <string>

namespace mbgen::generator {

/// The emitted functions, in registry (and emission) order.
enum class FunctionId {
  kMassMatrix,
  kGravity,
  kBias,
  kCoriolis,
  kCoriolisTimes,
  kInverseDynamics,
  kInverseDynamicsDerivatives,
  kForwardDynamics,
  kStateJacobians,
  kDynamicsTerms,
  kEnergy,
};
inline constexpr int kFunctionCount = static_cast<int>(FunctionId::kEnergy) + 1;

/// An array's length in terms of the model's size n: per_n2 n^2 + per_n n + constant.
struct ArraySize {
  int per_n2 = 0;
  int per_n = 0;
  int constant = 0;
  constexpr long of(long n) const { return per_n2 * n * n + per_n * n + constant; }
};

/// One array argument: its C name, its length, what it holds.
struct ArraySpec {
  const char* name = nullptr;   // nullptr: an unused slot
  ArraySize size;
  const char* meaning = nullptr;
};

/// The inputs or the outputs of one function (at most three).
struct ArrayList {
  std::array<ArraySpec, 3> slots;

  constexpr int size() const {
    int count = 0;
    while (count < static_cast<int>(slots.size()) && slots[count].name) ++count;
    return count;
  }
  constexpr const ArraySpec& operator[](int i) const { return slots[i]; }
  const ArraySpec* begin() const { return slots.data(); }
  const ArraySpec* end() const { return slots.data() + size(); }
};

template <typename... Specs>
constexpr ArrayList arrays(Specs... specs) {
  static_assert(sizeof...(Specs) >= 1 && sizeof...(Specs) <= 3, "one to three arrays");
  return ArrayList{{{specs...}}};
}

struct FunctionSpec {
  FunctionId id;
  const char* name;      // "mass_matrix"
  ArrayList inputs;      // n entries each
  ArrayList outputs;
  const char* summary;   // one line; the comment above the C function and the wrapper's member
};

namespace registry_detail {
inline constexpr ArraySize kN{0, 1, 0};
inline constexpr ArraySize kNN{1, 0, 0};
inline constexpr ArraySpec kQ{"q", kN, "joint positions"};
inline constexpr ArraySpec kQd{"qd", kN, "joint velocities"};
inline constexpr ArraySpec kQdd{"qdd", kN, "joint accelerations"};
inline constexpr ArraySpec kTau{"tau", kN, "joint torques or forces"};
inline constexpr ArraySpec kV{"v", kN, "a second velocity vector"};
inline constexpr ArraySpec kMass{"M", kNN, "mass matrix, n x n"};
inline constexpr ArraySpec kCoriolis{"C", kNN, "Coriolis matrix, n x n"};
inline constexpr ArraySpec kGravity{"N", kN, "gravity forces"};
}  // namespace registry_detail

/// The registry. Matrices are row-major (M[i * n + j]); x = [q; qd].
inline constexpr FunctionSpec kEmittedFunctions[kFunctionCount] = {
    {FunctionId::kMassMatrix, "mass_matrix", arrays(registry_detail::kQ),
     arrays(registry_detail::kMass),
     "M(q): mass matrix, row-major n x n (symmetric; each entry computed once)."},
    {FunctionId::kGravity, "gravity", arrays(registry_detail::kQ),
     arrays(registry_detail::kGravity), "N(q): generalized gravity forces."},
    {FunctionId::kBias, "bias", arrays(registry_detail::kQ, registry_detail::kQd),
     arrays(ArraySpec{"b", registry_detail::kN, "bias forces C qd + N"}),
     "b(q, qd) = C(q, qd) qd + N(q)."},
    {FunctionId::kCoriolis, "coriolis", arrays(registry_detail::kQ, registry_detail::kQd),
     arrays(registry_detail::kCoriolis),
     "C(q, qd): Christoffel-consistent Coriolis matrix, row-major n x n."},
    {FunctionId::kCoriolisTimes, "coriolis_times",
     arrays(registry_detail::kQ, registry_detail::kQd, registry_detail::kV),
     arrays(ArraySpec{"Cv", registry_detail::kN, "C(q, qd) v"}),
     "Cv = C(q, qd) v for a second vector v."},
    {FunctionId::kInverseDynamics, "inverse_dynamics",
     arrays(registry_detail::kQ, registry_detail::kQd, registry_detail::kQdd),
     arrays(ArraySpec{"tau", registry_detail::kN, "joint torques or forces"}),
     "tau = M(q) qdd + C(q, qd) qd + N(q)."},
    {FunctionId::kInverseDynamicsDerivatives, "inverse_dynamics_derivatives",
     arrays(registry_detail::kQ, registry_detail::kQd, registry_detail::kQdd),
     arrays(ArraySpec{"dtau_dq", registry_detail::kNN, "d(tau)/dq, n x n"},
            ArraySpec{"dtau_dqd", registry_detail::kNN, "d(tau)/dqd, n x n"}),
     "d(tau)/dq and d(tau)/dqd of inverse dynamics, row-major n x n each."},
    {FunctionId::kForwardDynamics, "forward_dynamics",
     arrays(registry_detail::kQ, registry_detail::kQd, registry_detail::kTau),
     arrays(ArraySpec{"qdd", registry_detail::kN, "joint accelerations"}),
     "qdd = M(q)^-1 (tau - b(q, qd))."},
    {FunctionId::kStateJacobians, "state_jacobians",
     arrays(registry_detail::kQ, registry_detail::kQd, registry_detail::kTau),
     arrays(ArraySpec{"dfdx", {4, 0, 0}, "df/dx, 2n x 2n"},
            ArraySpec{"dfdu", {2, 0, 0}, "df/dtau, 2n x n"}),
     "Jacobians of x' = f(x) + g(x) tau, x = [q; qd]: dfdx 2n x 2n and dfdu 2n x n, "
     "row-major."},
    {FunctionId::kDynamicsTerms, "dynamics_terms",
     arrays(registry_detail::kQ, registry_detail::kQd),
     arrays(registry_detail::kMass, registry_detail::kCoriolis, registry_detail::kGravity),
     "M(q), C(q, qd) and N(q) together, sharing their common subexpressions."},
    {FunctionId::kEnergy, "energy", arrays(registry_detail::kQ, registry_detail::kQd),
     arrays(ArraySpec{"energy", {0, 0, 2}, "kinetic and potential energy"}),
     "Kinetic and potential energy: energy[0] = 1/2 qd^T M qd, energy[1] = -sum m g . c."},
};

namespace registry_detail {
constexpr bool in_id_order() {
  for (int i = 0; i < kFunctionCount; ++i)
    if (static_cast<int>(kEmittedFunctions[i].id) != i) return false;
  return true;
}
}  // namespace registry_detail
static_assert(registry_detail::in_id_order(), "kEmittedFunctions must follow FunctionId's order");

constexpr const FunctionSpec& function_spec(FunctionId id) {
  return kEmittedFunctions[static_cast<int>(id)];
}
constexpr const char* function_name(FunctionId id) { return function_spec(id).name; }

/// The registry entry named `name` ("mass_matrix"), or nullptr.
const FunctionSpec* find_function(const std::string& name);

/// A length as the docs and comments write it: "n", "n*n", "4*n*n", "2".
std::string size_text(ArraySize size);

}  // namespace mbgen::generator
