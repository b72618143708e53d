// The small model interface that the controllers and the estimator are written against. Three
// kinds of model offer it: mbgen::NumericModel (the recursive runtime), a generated model's C++
// wrapper (templates/model/model.hpp.in, Scalar float or double) and
// mbgen::generator::CompiledModel (a generated model loaded at run time, in double). Each declares
//
//   typedef ... Scalar;   int nv() const;   (the model's size: q, qd, tau have nv() entries)
//
// and the member functions of the emitted functions (generator/include/mbgen/generator/
// function_registry.hpp; row-major arrays, matrices nv() x nv())
//
//   mass_matrix(q, M)  gravity(q, N)  coriolis(q, qd, C)  coriolis_times(q, qd, v, Cv)
//   inverse_dynamics(q, qd, qdd, tau)  forward_dynamics(q, qd, tau, qdd)
//   state_jacobians(q, qd, tau, dfdx, dfdu)  dynamics_terms(q, qd, M, C, N)  ...
//
// tests/test_function_registry.cpp checks that all three offer every registry function with the
// same signature. C++11, freestanding.
#pragma once

#include "mbgen/control/matrix.hpp"   // MBGEN_CONTROL_BACKEND
