// Chen & Yang's matrix form of the dynamics (I-M. Chen, G. Yang, "Automatic model generation for
// modular reconfigurable robot dynamics", 1998; Park, Bobrow & Ploen 1995): the reference
// engine, written for clarity, with dense 6n x 6n block matrices.
//
//   V  = T S q'                         body twists of all modules
//   V' = T_H0 V0' + T S q'' + T A1 V    body accelerations
//   F  = T^T F^e + T^T M V' + T^T A2 M V
//   tau = S^T F
// giving M = S^T T^T M T S, C = S^T T^T (M T A1 + A2 M) T S, N = S^T T^T M T_H0 V0' + S^T T^T F^e.
//
// Chen & Yang's C (A2 = diag(-ad^T_{V_i})) gives the right C q' but, in general, M' - 2C is not
// skew-symmetric. mbgen's C is the Christoffel-consistent one, and this engine gets it from the
// same matrices by replacing the block A2 M with the Niemeyer-Slotine body term
// B_i = 1/2 (M_i ad_{V_i} - ad^T_{V_i} M_i + (M_i V_i)x*) (docs/dynamics.md). Chen & Yang's own
// C is kept as C_chen_yang.
#pragma once

#include "mbgen/topology/resolved_model.hpp"

#include <Eigen/Core>

namespace mbgen {

struct ChenYangTerms {
  Eigen::MatrixXd M;             // n x n mass matrix
  Eigen::MatrixXd C;             // n x n Christoffel-consistent Coriolis matrix
  Eigen::MatrixXd C_chen_yang;   // n x n Coriolis matrix of Chen & Yang's A2 = diag(-ad^T_V)
  Eigen::VectorXd N;             // gravity (and external wrench) term
  Eigen::VectorXd bias;          // C q' + N
};

class ChenYangModel {
 public:
  explicit ChenYangModel(const ResolvedModel& model);

  int nv() const { return n_; }
  /// M, C and N at (q, q'). Allocates: this is the reference engine, not the runtime.
  ChenYangTerms evaluate(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const;
  /// tau = M q'' + C q' + N.
  Eigen::VectorXd inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                   const Eigen::VectorXd& qdd) const;
  /// q'' = M^-1 (tau - C q' - N) with a dense Cholesky factorisation.
  Eigen::VectorXd forward_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                   const Eigen::VectorXd& tau) const;

 private:
  int n_ = 0;
  ResolvedModel model_;
};

}  // namespace mbgen
