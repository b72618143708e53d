// The tree-sparse factorisation M = L^T D L (Featherstone 2008, 6.5, tables 6.3 and 6.4): with
// the joints in parent-before-child order the fill-in stays inside the tree's sparsity pattern,
// so the factor lives in the packed rows of Model::row_offset (row i: D_ii, then L_ij for the
// ancestors j of i, nearest first) and costs O(n d^2). C++11, freestanding.
#ifndef MBGEN_DYNAMICS_TREE_LTDL_HPP
#define MBGEN_DYNAMICS_TREE_LTDL_HPP

#include "mbgen/dynamics/tree/model.hpp"

namespace mbgen {
namespace tree {

/// Factors the packed M (crba.hpp, mass_matrix_packed) in place.
template <typename S, int C>
void factor_ltdl(const Model<S, C>& model, S* packed) {
  for (int k = model.n - 1; k >= 0; --k) {
    S* row_k = packed + model.row_offset[k];
    const int d = model.depth[k];
    const int* up = model.ancestor + model.row_offset[k];
    const S inverse_pivot = S(1) / row_k[0];   // one division per row, not per entry
    for (int t = 1; t <= d; ++t) {
      // Row i = ancestor t levels up from k: its entry u - t is k's entry u (u >= t).
      const S a = row_k[t] * inverse_pivot;
      S* row_i = packed + model.row_offset[up[t]];
      for (int u = t; u <= d; ++u) row_i[u - t] -= a * row_k[u];
      row_k[t] = a;
    }
  }
}

/// Solves M x = b in place (x holds b on entry) with the factor of factor_ltdl; `stride` is the
/// distance between consecutive entries of x (a column of a row-major matrix).
template <typename S, int C>
void solve_ltdl(const Model<S, C>& model, const S* packed, S* x, int stride = 1) {
  const int n = model.n;
  for (int i = n - 1; i >= 0; --i) {   // x = L^-T x
    const S* row = packed + model.row_offset[i];
    const int* up = model.ancestor + model.row_offset[i];
    const S xi = x[i * stride];
    for (int t = 1; t <= model.depth[i]; ++t) x[up[t] * stride] -= row[t] * xi;
  }
  for (int i = 0; i < n; ++i) {        // x = L^-1 D^-1 x
    const S* row = packed + model.row_offset[i];
    const int* up = model.ancestor + model.row_offset[i];
    S xi = x[i * stride] / row[0];
    for (int t = 1; t <= model.depth[i]; ++t) xi -= row[t] * x[up[t] * stride];
    x[i * stride] = xi;
  }
}

}  // namespace tree
}  // namespace mbgen

#endif  // MBGEN_DYNAMICS_TREE_LTDL_HPP
