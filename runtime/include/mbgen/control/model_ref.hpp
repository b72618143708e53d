// A handle to any model of the model interface (model_interface.hpp): an object pointer and a
// table of function pointers, one per function of the generator's registry, built for a model
// type by a template. Control<ModelRef<T>, ...> is one controller type that runs a generated
// model, the numeric runtime or CompiledModel, and can swap one for another at a
// reconfiguration (Control::reconfigure, docs/reconfiguration.md). The tables are constant
// statics (no initialisation at run time, no guard), the handle is two pointers and an int.
// C++11, freestanding: no heap, no exceptions, no RTTI.
#pragma once

#include "mbgen/control/model_interface.hpp"

namespace mbgen {
namespace control {
inline namespace MBGEN_CONTROL_BACKEND {

/// The functions of one model type, each taking the model object as `const void*`.
template <typename T>
struct ModelTable {
  void (*mass_matrix)(const void*, const T* q, T* M);
  void (*gravity)(const void*, const T* q, T* N);
  void (*bias)(const void*, const T* q, const T* qd, T* b);
  void (*coriolis)(const void*, const T* q, const T* qd, T* C);
  void (*coriolis_times)(const void*, const T* q, const T* qd, const T* v, T* Cv);
  void (*inverse_dynamics)(const void*, const T* q, const T* qd, const T* qdd, T* tau);
  void (*inverse_dynamics_derivatives)(const void*, const T* q, const T* qd, const T* qdd,
                                       T* dtau_dq, T* dtau_dqd);
  void (*forward_dynamics)(const void*, const T* q, const T* qd, const T* tau, T* qdd);
  void (*state_jacobians)(const void*, const T* q, const T* qd, const T* tau, T* dfdx,
                          T* dfdu);
  void (*dynamics_terms)(const void*, const T* q, const T* qd, T* M, T* C, T* N);
  void (*energy)(const void*, const T* q, const T* qd, T* kinetic_potential);
};

namespace model_ref_detail {
// The table of Model: each entry casts the object back and calls its member.
template <typename Model, typename T>
struct Thunks {
  static const Model& m(const void* p) { return *static_cast<const Model*>(p); }
  static void mass_matrix(const void* p, const T* q, T* M) { m(p).mass_matrix(q, M); }
  static void gravity(const void* p, const T* q, T* N) { m(p).gravity(q, N); }
  static void bias(const void* p, const T* q, const T* qd, T* b) { m(p).bias(q, qd, b); }
  static void coriolis(const void* p, const T* q, const T* qd, T* C) { m(p).coriolis(q, qd, C); }
  static void coriolis_times(const void* p, const T* q, const T* qd, const T* v, T* Cv) {
    m(p).coriolis_times(q, qd, v, Cv);
  }
  static void inverse_dynamics(const void* p, const T* q, const T* qd, const T* qdd, T* tau) {
    m(p).inverse_dynamics(q, qd, qdd, tau);
  }
  static void inverse_dynamics_derivatives(const void* p, const T* q, const T* qd, const T* qdd,
                                           T* dq, T* dqd) {
    m(p).inverse_dynamics_derivatives(q, qd, qdd, dq, dqd);
  }
  static void forward_dynamics(const void* p, const T* q, const T* qd, const T* tau, T* qdd) {
    m(p).forward_dynamics(q, qd, tau, qdd);
  }
  static void state_jacobians(const void* p, const T* q, const T* qd, const T* tau, T* dfdx,
                              T* dfdu) {
    m(p).state_jacobians(q, qd, tau, dfdx, dfdu);
  }
  static void dynamics_terms(const void* p, const T* q, const T* qd, T* M, T* C, T* N) {
    m(p).dynamics_terms(q, qd, M, C, N);
  }
  static void energy(const void* p, const T* q, const T* qd, T* kinetic_potential) {
    m(p).energy(q, qd, kinetic_potential);
  }
  static const ModelTable<T> table;
};

template <typename Model, typename T>
const ModelTable<T> Thunks<Model, T>::table = {
    &Thunks::mass_matrix,      &Thunks::gravity,          &Thunks::bias,
    &Thunks::coriolis,         &Thunks::coriolis_times,   &Thunks::inverse_dynamics,
    &Thunks::inverse_dynamics_derivatives,                &Thunks::forward_dynamics,
    &Thunks::state_jacobians,  &Thunks::dynamics_terms,   &Thunks::energy};
}  // namespace model_ref_detail

/// Any model of Scalar T behind one type. The model must outlive the handle; a default
/// handle is empty (bound() false, nv() 0) and must not be called.
template <typename T>
class ModelRef {
 public:
  typedef T Scalar;

  ModelRef() : object_(0), table_(0), nv_(0) {}
  template <typename Model>
  explicit ModelRef(const Model& model)
      : object_(&model), table_(&model_ref_detail::Thunks<Model, T>::table), nv_(model.nv()) {}

  bool bound() const { return table_ != 0; }
  /// The model behind the handle, to tell two handles apart (same object: same model).
  const void* object() const { return object_; }
  int nv() const { return nv_; }

  void mass_matrix(const T* q, T* M) const { table_->mass_matrix(object_, q, M); }
  void gravity(const T* q, T* N) const { table_->gravity(object_, q, N); }
  void bias(const T* q, const T* qd, T* b) const { table_->bias(object_, q, qd, b); }
  void coriolis(const T* q, const T* qd, T* C) const { table_->coriolis(object_, q, qd, C); }
  void coriolis_times(const T* q, const T* qd, const T* v, T* Cv) const {
    table_->coriolis_times(object_, q, qd, v, Cv);
  }
  void inverse_dynamics(const T* q, const T* qd, const T* qdd, T* tau) const {
    table_->inverse_dynamics(object_, q, qd, qdd, tau);
  }
  void inverse_dynamics_derivatives(const T* q, const T* qd, const T* qdd, T* dtau_dq,
                                    T* dtau_dqd) const {
    table_->inverse_dynamics_derivatives(object_, q, qd, qdd, dtau_dq, dtau_dqd);
  }
  void forward_dynamics(const T* q, const T* qd, const T* tau, T* qdd) const {
    table_->forward_dynamics(object_, q, qd, tau, qdd);
  }
  void state_jacobians(const T* q, const T* qd, const T* tau, T* dfdx, T* dfdu) const {
    table_->state_jacobians(object_, q, qd, tau, dfdx, dfdu);
  }
  void dynamics_terms(const T* q, const T* qd, T* M, T* C, T* N) const {
    table_->dynamics_terms(object_, q, qd, M, C, N);
  }
  void energy(const T* q, const T* qd, T* kinetic_potential) const {
    table_->energy(object_, q, qd, kinetic_potential);
  }

 private:
  const void* object_;
  const ModelTable<T>* table_;
  int nv_;
};

}  // inline namespace MBGEN_CONTROL_BACKEND
}  // namespace control
}  // namespace mbgen
