// The names of the control code's enumerations (StrategyKind in strategies.hpp, EstimatorKind in
// control.hpp): each enum and its table of names are expanded from one list, so the command line,
// the output files and the firmware writer never keep a parallel array. C++11, freestanding.
#pragma once

#include "mbgen/control/matrix.hpp"   // MBGEN_CONTROL_BACKEND

namespace mbgen {
namespace control {
inline namespace MBGEN_CONTROL_BACKEND {

struct EnumName {
  int value;
  const char* name;         // on the command line and in output files: "computed-torque"
  const char* identifier;   // the enumerator in C++: "kComputedTorque"
  const char* meaning;      // one line
};

/// The row of `value` in table[0 .. count), or 0.
inline const EnumName* find_enum_value(const EnumName* table, int count, int value) {
  for (int i = 0; i < count; ++i)
    if (table[i].value == value) return &table[i];
  return 0;
}

/// The row named `name` in table[0 .. count), or 0.
inline const EnumName* find_enum_name(const EnumName* table, int count, const char* name) {
  for (int i = 0; i < count; ++i) {
    const char* a = table[i].name;
    const char* b = name;
    while (*a && *a == *b) {
      ++a;
      ++b;
    }
    if (*a == *b) return &table[i];
  }
  return 0;
}

}  // inline namespace MBGEN_CONTROL_BACKEND
}  // namespace control
}  // namespace mbgen

// One EnumName row of an X-macro list entry X(identifier, name, meaning).
#define MBGEN_CONTROL_ENUM_NAME(identifier, name, meaning) {identifier, name, #identifier, meaning},
#define MBGEN_CONTROL_ENUMERATOR(identifier, name, meaning) identifier,
#define MBGEN_CONTROL_ENUM_COUNT(identifier, name, meaning) +1
