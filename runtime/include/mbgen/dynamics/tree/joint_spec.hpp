// The input of the numeric runtime: a plain array of joint specifications, the resolved model's
// form (docs/model-json.md) without names: everything in world coordinates at q = 0. The host
// fills it from a resolved model (mbgen::tree_joint_specs); a module can fill it from any other
// description of its organism (docs/dynamics.md, "Building on the module"). This struct, the
// error codes and build_model (model.hpp) are the stable interface; C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_JOINT_SPEC_HPP
#define MBGEN_DYNAMICS_TREE_JOINT_SPEC_HPP

namespace mbgen {
namespace tree {

enum JointType { kRevolute = 0, kPrismatic = 1 };

/// One joint and the rigid body it moves. Units SI; angles in radians.
struct JointSpec {
  int parent;             // index of the parent joint, -1 for the world; must be below this one
  int type;               // kRevolute or kPrismatic
  double axis[3];         // joint axis (need not be unit), world, at q = 0
  double point[3];        // a point on the axis, world, at q = 0 (any point for a prismatic joint)
  double mass;            // of the body the joint moves, kg (>= 0)
  double com[3];          // its centre of mass, world, at q = 0
  double inertia[6];      // about the centre of mass, world axes: xx, yy, zz, xy, xz, yz
  double lower, upper;    // software position limits (-HUGE_VAL, HUGE_VAL: none)
  double effort;          // actuator effort limit, N m or N (HUGE_VAL: none)
};

/// Why a model could not be built. kOk is 0.
enum BuildError {
  kOk = 0,
  kTooManyJoints,         // more joints than the model's compile-time capacity
  kNegativeJointCount,
  kParentNotBefore,       // parent < -1 or parent >= the joint's own index
  kUnknownJointType,
  kZeroAxis,
  kNotFinite,             // a NaN or infinite entry (limits and effort excepted)
  kNegativeMass,
  kInertiaNotPhysical,    // not positive semi-definite or violating the triangle inequality
  kLimitsReversed         // lower > upper
};

/// What build_model reports: the error and the joint it concerns (-1 for the whole model).
struct BuildStatus {
  BuildError error;
  int joint;
};

/// A short English description of an error, for messages.
inline const char* build_error_text(BuildError error) {
  switch (error) {
    case kOk: return "ok";
    case kTooManyJoints: return "more joints than the model's capacity";
    case kNegativeJointCount: return "a negative number of joints";
    case kParentNotBefore: return "its parent does not come before it";
    case kUnknownJointType: return "unknown joint type";
    case kZeroAxis: return "zero axis";
    case kNotFinite: return "a value is not finite";
    case kNegativeMass: return "negative mass";
    case kInertiaNotPhysical:
      return "the inertia is not physical (not positive semi-definite, or the triangle "
             "inequality fails)";
    case kLimitsReversed: return "the lower limit is above the upper limit";
  }
  return "unknown error";
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_JOINT_SPEC_HPP
