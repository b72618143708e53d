// What changes at a reconfiguration besides the controller (docs/reconfiguration.md): whether a
// shape is the organism with modules docked or undocked, which joints persist (by module id),
// the plant's state at the instant of change, the legs of a shape, and the desired
// trajectory's rows for the new shape. One rule for the simulator (sim::reconfiguration_problem,
// previous_joint_indices, carry_plant_state, find_legs, reshape_trajectory) and for the
// firmware (mbgen_fw_reconfigure, its host build's plant). C++11, freestanding: no heap, no
// exceptions, no recursion.
#pragma once

#include "mbgen/control/trajectory_table.hpp"
#include "mbgen/dynamics/tree/joint_spec.hpp"

#include <math.h>
#include <string.h>

namespace mbgen {
namespace control {

/// How long a joint that arrives takes to ease into its pattern (ramp_in), s: long enough that
/// the reaction of its acceleration on the persisting joints stays a fraction of their effort,
/// short against the patterns' periods (docs/reconfiguration.md).
const double kRampInDuration = 0.3;

/// How one module is docked, as the organism rule below compares it. Type and docks are
/// numbered consistently for the two shapes compared (the descriptor's indices on the module,
/// the names interned on the host); rotation in any one unit.
struct Docking {
  const char* id;
  const char* parent_id;   // "" for the base
  int type, parent_dock, dock;
  double rotation;
  bool locked;
};

/// Why a shape is not the organism's with modules docked or undocked, or kSameOrganism.
enum OrganismChange {
  kSameOrganism = 0,
  kOtherBase,             // its base module is another one
  kOtherGravity,
  kOtherType,             // a module in both shapes is another type
  kOtherDocking,          // ... hangs from another parent or dock, or by another dock
  kOtherRotationOrLock    // ... is turned or locked otherwise
};

struct OrganismCheck {
  OrganismChange change;
  int module;       // the module of the new shape it concerns, or -1
  int persisting;   // modules of the new shape found in the old (by id), when the same organism
};

namespace reshape_detail {
template <typename Shape>
int base_module(const Shape& s) {
  for (int m = 0; m < s.modules(); ++m)
    if (s.module(m).parent_id[0] == '\0') return m;
  return -1;
}
inline OrganismChange docking_change(const Docking& a, const Docking& b) {
  if (a.type != b.type) return kOtherType;
  if (strcmp(a.parent_id, b.parent_id) != 0 || a.parent_dock != b.parent_dock || a.dock != b.dock)
    return kOtherDocking;
  if (a.rotation != b.rotation || a.locked != b.locked) return kOtherRotationOrLock;
  return kSameOrganism;
}
}  // namespace reshape_detail

/// Whether `after` is `before` with modules docked or undocked (docs/reconfiguration.md): the
/// same base module and gravity, and every module in both docked the same way. The one rule of
/// the simulator (sim::reconfiguration_problem) and the firmware (mbgen_fw_reconfigure). A
/// Shape has modules(), module(m) (a Docking) and gravity() (3 doubles).
template <typename Shape>
OrganismCheck organism_change(const Shape& before, const Shape& after) {
  const int base_before = reshape_detail::base_module(before);
  const int base_after = reshape_detail::base_module(after);
  OrganismCheck check = {kOtherBase, base_after, 0};
  if (base_before < 0 || base_after < 0 ||
      strcmp(before.module(base_before).id, after.module(base_after).id) != 0)
    return check;
  check.module = -1;
  for (int k = 0; k < 3; ++k)
    if (before.gravity()[k] != after.gravity()[k]) {
      check.change = kOtherGravity;
      return check;
    }
  check.change = kSameOrganism;
  for (int m = 0; m < after.modules(); ++m) {
    const Docking b = after.module(m);
    for (int k = 0; k < before.modules(); ++k) {
      const Docking a = before.module(k);
      if (strcmp(a.id, b.id) != 0) continue;
      ++check.persisting;
      check.change = reshape_detail::docking_change(a, b);
      if (check.change != kSameOrganism) {
        check.module = m;
        return check;
      }
    }
  }
  return check;
}

/// Per joint of the new shape (n_after ids): the index of the joint of the same module before
/// (n_before ids), or -1 for a joint whose module docked. Joints are matched by module id.
inline void previous_joint_indices(const char* const* before, int n_before,
                                   const char* const* after, int n_after, int* previous) {
  for (int j = 0; j < n_after; ++j) {
    previous[j] = -1;
    for (int i = 0; i < n_before; ++i)
      if (strcmp(before[i], after[j]) == 0) previous[j] = i;
  }
}

/// The plant's state at the instant of change: a persisting joint keeps q and qd, a docking
/// module's joint arrives at rest at q = 0 relative to its dock (it was brought to the dock
/// moving with it and latches straight), an undocked subtree's joints are dropped (undocking
/// releases it without an impulse). q_old, qd_old: the old joints'; q, qd: the n new joints'.
inline void carry_plant_state(const int* previous, int n, const double* q_old,
                              const double* qd_old, double* q, double* qd) {
  for (int i = 0; i < n; ++i) {
    const int p = previous[i];
    q[i] = p >= 0 ? q_old[p] : 0.0;
    qd[i] = p >= 0 ? qd_old[p] : 0.0;
  }
}

/// One leg of a legged shape: its hip and knee joints, its diagonal group (0 or 1) and the
/// signs that make a positive hip value move the foot forward and a positive knee value lift it.
struct Leg {
  int hip, knee, group;
  double hip_sign, knee_sign;
};

namespace reshape_detail {
inline double dot(const double* a, const double* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
// (a x (b - c)) . d
inline double cross_dot(const double* a, const double* b, const double* c, const double* d) {
  const double r[3] = {b[0] - c[0], b[1] - c[1], b[2] - c[2]};
  const double x[3] = {a[1] * r[2] - a[2] * r[1], a[2] * r[0] - a[0] * r[2],
                       a[0] * r[1] - a[1] * r[0]};
  return dot(x, d);
}
}  // namespace reshape_detail

/// The legs of a shape (the gait's, docs/control.md): a knee is a revolute joint with a
/// horizontal axis whose parent joint is revolute with a vertical axis, its leg's hip. Legs
/// are front/rear by the hip's x and left/right by its y relative to the hips' centre; diagonal
/// legs (front-left with rear-right) form group 0. `legs` holds up to n entries; returns the
/// count, in the order of the knees.
inline int find_legs(const tree::JointSpec* joints, int n, const double* gravity, Leg* legs) {
  using reshape_detail::dot;
  const double g = sqrt(dot(gravity, gravity));
  double down[3] = {0.0, 0.0, -1.0};
  if (g > 0.0)
    for (int k = 0; k < 3; ++k) down[k] = gravity[k] / g;
  const double up[3] = {-down[0], -down[1], -down[2]}, x[3] = {1.0, 0.0, 0.0};
  int count = 0;
  for (int k = 0; k < n; ++k) {
    const tree::JointSpec& knee = joints[k];
    if (knee.type != tree::kRevolute || knee.parent < 0 || !(fabs(dot(knee.axis, down)) < 0.1))
      continue;
    const tree::JointSpec& hip = joints[knee.parent];
    if (hip.type != tree::kRevolute || !(fabs(dot(hip.axis, down)) > 0.9)) continue;
    Leg& leg = legs[count++];
    leg.hip = knee.parent;
    leg.knee = k;
    // A positive hip velocity moves the knee's body forward (+x); a positive knee velocity
    // lifts its body (against gravity).
    leg.hip_sign = reshape_detail::cross_dot(hip.axis, knee.com, hip.point, x) < 0.0 ? -1.0 : 1.0;
    leg.knee_sign = reshape_detail::cross_dot(knee.axis, knee.com, knee.point, up) < 0.0 ? -1.0
                                                                                         : 1.0;
    leg.group = 0;
  }
  double centre[3] = {0.0, 0.0, 0.0};
  for (int l = 0; l < count; ++l)
    for (int k = 0; k < 3; ++k) centre[k] += joints[legs[l].hip].point[k];
  for (int k = 0; k < 3 && count > 0; ++k) centre[k] /= static_cast<double>(count);
  for (int l = 0; l < count; ++l) {
    const double* p = joints[legs[l].hip].point;
    const bool front = p[0] - centre[0] > 0.0, left = p[1] - centre[1] > 0.0;
    legs[l].group = front == left ? 0 : 1;   // front-left with rear-right
  }
  return count;
}

/// What a step, sine or gait trajectory is made of (sim::Pattern without its rows).
enum PatternKind { kNoPattern = -1, kStepPattern = 0, kSinePattern = 1, kGaitPattern = 2 };
struct PatternShape {
  int kind;              // PatternKind
  double amplitude;      // rad
  double omega;          // rad/s
  double phase;          // rad: between neighbouring joints (sine), hip to knee (gait)
  double knee_offset;    // rad (gait)
};

/// The trajectory's table (trajectory_table.hpp) for n joints, with each joint's ramp-in start
/// (ramp_in over kRampInDuration; -HUGE_VAL for a joint there from the start).
template <int MaxDof>
struct TrajectoryRows {
  int n;
  double step[MaxDof], amplitude[MaxDof], omega[MaxDof], phase[MaxDof];
  double ramp_start[MaxDof];
};

/// Joint i's desired q, qd, qdd at t: its row (t_step: the step's time) with its ramp-in.
template <int MaxDof, typename Scalar>
void evaluate_trajectory_row(const TrajectoryRows<MaxDof>& rows, int i, double t_step, double t,
                             Scalar& q, Scalar& qd, Scalar& qdd) {
  evaluate_trajectory_joint(rows.step[i], rows.amplitude[i], rows.omega[i], rows.phase[i],
                            t_step, t, q, qd, qdd);
  ramp_in(rows.ramp_start[i], kRampInDuration, t, q, qd, qdd);
}

namespace reshape_detail {
template <int MaxDof>
void set_row(TrajectoryRows<MaxDof>& t, int i, double step, double amplitude, double omega,
             double phase) {
  t.step[i] = step;
  t.amplitude[i] = amplitude;
  t.omega[i] = omega;
  t.phase[i] = phase;
}

// The pattern's rows of the joints that arrived (previous[i] < 0); the others are set already.
template <int MaxDof>
void new_rows(const PatternShape& p, const tree::JointSpec* joints, const double* gravity,
              const int* previous, TrajectoryRows<MaxDof>& t) {
  const double pi = 3.14159265358979323846;
  if (p.kind == kSinePattern) {
    // Parents come before children in q: a new joint follows its parent one phase later.
    for (int i = 0; i < t.n; ++i) {
      if (previous[i] >= 0) continue;
      const int parent = joints[i].parent;
      set_row(t, i, 0.0, p.amplitude, p.omega, parent < 0 ? 0.0 : t.phase[parent] - p.phase);
    }
  } else if (p.kind == kGaitPattern) {
    Leg legs[MaxDof];
    const int count = find_legs(joints, t.n, gravity, legs);
    for (int l = 0; l < count; ++l) {
      const Leg& leg = legs[l];
      if (previous[leg.hip] >= 0 || previous[leg.knee] >= 0) continue;
      set_row(t, leg.hip, 0.0, leg.hip_sign * p.amplitude, p.omega, leg.group * pi);
      set_row(t, leg.knee, -leg.knee_sign * p.knee_offset, leg.knee_sign * p.amplitude, p.omega,
              leg.group * pi + p.phase);
    }
  }   // a step holds new joints at 0
}
}  // namespace reshape_detail

/// The rows for the new shape (n joints, `joints` its joint table, previous[i] as
/// previous_joint_indices) from the rows before: a persisting joint keeps its row and ramp, so
/// its desired motion goes on unchanged (even where the pattern would now classify it
/// otherwise: a bump-free switch comes first); a joint that arrived ramps in from t_event into
/// its pattern's row: the sine's row of its parent joint one phase further along the chain, the
/// gait's row of a leg whose hip and knee both arrived (legs found on the new shape), else a
/// hold at 0. False (nothing written) for kNoPattern or n beyond MaxDof.
template <int MaxDof>
bool reshape_trajectory_rows(const PatternShape& p, const TrajectoryRows<MaxDof>& before,
                             const tree::JointSpec* joints, int n, const double* gravity,
                             const int* previous, double t_event, TrajectoryRows<MaxDof>& after) {
  if (p.kind == kNoPattern || n < 0 || n > MaxDof) return false;
  after.n = n;
  for (int i = 0; i < n; ++i) {
    const int k = previous[i];
    if (k < 0 || k >= before.n) {
      reshape_detail::set_row(after, i, 0.0, 0.0, 0.0, 0.0);
      after.ramp_start[i] = t_event;
      continue;
    }
    reshape_detail::set_row(after, i, before.step[k], before.amplitude[k], before.omega[k],
                            before.phase[k]);
    after.ramp_start[i] = before.ramp_start[k];
  }
  reshape_detail::new_rows(p, joints, gravity, previous, after);
  return true;
}

}  // namespace control
}  // namespace mbgen
