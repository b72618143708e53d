// The structural analysis of an organism at its operating point (docs/analyze.md), what
// `mbgen analyze` prints: the relative degree of each output y_i = q_i and the decoupling
// matrix, the zero dynamics, the linearisation and its eigenvalues, the Hautus tests of
// controllability and of the EKF's observability (control_design.hpp), and the closed loop of
// the chosen law with its gains (closed_loop.hpp). Host-side (Eigen).
#pragma once

#include "mbgen/design/closed_loop.hpp"
#include "mbgen/design/control_design.hpp"

#include <Eigen/Core>

#include <vector>

namespace mbgen {

/// The relative degrees of the outputs y = H x of x' = f(x) + g(x) u, from the Markov
/// parameters H A^(k-1) B of its linearisation (A = df/dx, B = g): output i's relative degree
/// r_i is the first k whose row i is not zero, 0 if none up to rows(A) (the input never
/// reaches y_i). For the mechanical system with H = [I 0] the first two are exactly the
/// Lie derivatives L_g h = H g = 0 and L_g L_f h = H (df/dx) g = M^-1: H f = q' is linear in x,
/// so its gradient is H A at every state.
struct RelativeDegree {
  std::vector<int> degree;            // per output; 0: none
  Eigen::MatrixXd decoupling;         // row i: row i of H A^(r_i - 1) B (zero for none)
  Eigen::VectorXd singular_values;    // of the decoupling matrix, descending
  bool nonsingular = false;           // every output has one and the matrix has full rank
  int total() const;                  // the sum of the r_i
};

/// A row or singular value counts as non-zero above tolerance * (the size its entries would
/// have: ||B|| (1 + ||A||)^(k-1), at least 1).
RelativeDegree relative_degrees(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                const Eigen::MatrixXd& H, double tolerance = 1e-9);

/// The zero dynamics' dimension: the state's minus the total relative degree, when the vector
/// relative degree is defined (a non-singular decoupling matrix); -1 when it is not.
int zero_dynamics_dimension(const RelativeDegree& r, int state_dimension);

/// H = [I 0] (n x 2n): the joint encoders measure q, the EKF's measurement.
Eigen::MatrixXd angle_measurement(int n);

struct StructuralAnalysis {
  Linearization at;                 // at x_s = [q_s; 0], u_s = N(q_s)
  Eigen::MatrixXd H;                // angle_measurement(n)
  RelativeDegree relative_degree;   // of y = q
  double inverse_mass_residual = 0; // ||D M(q_s) - I||: the decoupling matrix D is M^-1
  int zero_dynamics = -1;           // zero_dynamics_dimension
  Eigen::VectorXcd eigenvalues;     // of A, sorted_eigenvalues
  HautusResult controllability;     // (A, B), at `eigenvalues`
  HautusResult observability;       // (A, H) by (A^T, H^T), at `eigenvalues`
  ClosedLoop closed_loop;
};

/// Everything but the closed loop, from the linearisation at the operating point.
StructuralAnalysis analyze_linearization(const Linearization& at);

template <typename Model>
StructuralAnalysis analyze_structure(const Model& model, const Eigen::VectorXd& q_s,
                                     control::StrategyKind kind, const FeedbackGains& gains) {
  StructuralAnalysis s = analyze_linearization(linearize_at_rest(model, q_s));
  s.closed_loop = linearize_closed_loop(model, kind, q_s, gains);
  return s;
}

}  // namespace mbgen
