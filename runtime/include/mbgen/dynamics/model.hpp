// The host's numeric model, split as Pinocchio and MuJoCo split it: an immutable Model built
// once from the resolved model, and a Data workspace with every buffer the algorithms use and
// their results as Eigen objects. Both wrap the freestanding tree runtime (tree/*.hpp, the same
// source the firmware folder carries) at the host's capacity; the algorithms (dynamics.hpp)
// never allocate.
#pragma once

#include "mbgen/dynamics/tree/joint_spec.hpp"
#include "mbgen/dynamics/tree/model.hpp"
#include "mbgen/dynamics/tree/workspace.hpp"
#include "mbgen/topology/resolved_model.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace mbgen {

/// The most joints the host's numeric runtime holds (the tree runtime's compile-time capacity).
constexpr int kNumericCapacity = 128;

using TreeModel = tree::Model<double, kNumericCapacity>;
using TreeWorkspace = tree::Workspace<double, kNumericCapacity>;

struct Model {
  int nv = 0;                                     // degrees of freedom (= nq)
  std::string name;
  std::vector<std::string> joint_name;
  std::shared_ptr<const TreeModel> tree;          // frames, inertias, sparsity (tree/model.hpp)
};

/// The joint specifications of the tree runtime (tree/joint_spec.hpp) for a resolved model: the
/// same numbers, in the same order.
std::vector<tree::JointSpec> tree_joint_specs(const ResolvedModel& resolved);

/// Builds the model from a resolved model. Throws std::invalid_argument naming the joint when
/// the tree runtime rejects it (tree::BuildError), e.g. a parent that does not come first, or
/// more than kNumericCapacity joints.
Model build_model(const ResolvedModel& resolved);

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Data {
  explicit Data(const Model& model);
  Data(const Data& other);
  Data& operator=(const Data& other);

  std::unique_ptr<TreeWorkspace> ws;   // the tree runtime's buffers

  Eigen::VectorXd tau;                 // inverse dynamics
  Eigen::VectorXd bias;                // C(q, q') q' + N(q)
  Eigen::VectorXd gravity_torque;      // N(q)
  Eigen::VectorXd Cv;                  // C(q, q') v
  Eigen::VectorXd qdd;                 // forward dynamics
  RowMatrix M;                         // mass matrix, both triangles filled
  RowMatrix C;                         // Coriolis matrix (Christoffel-consistent)
  RowMatrix dtau_dq, dtau_dqd;         // partial derivatives of inverse dynamics
  RowMatrix dfdx;                      // 2n x 2n Jacobian of f(x) = [q'; M^-1 (tau - b)]
  RowMatrix dfdu;                      // 2n x n Jacobian of f with respect to tau
};

}  // namespace mbgen
