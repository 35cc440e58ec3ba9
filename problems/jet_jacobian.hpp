#pragma once
/// Forward-mode autodiff of a small vector function with ceres::Jet, in chunks of kJetChunk directions, so the input
/// dimension need not be known at compile time. f is a generic callable: `template <class T> VecX<T> f(const VecX<T>&)`.
/// Second derivatives (jet_weighted_hessian): forward over forward with a flat second-order scalar.
#include <ceres/jet.h>

#include <algorithm>
#include <vector>

#include "models/spatial.hpp"
#include "problems/hessian_jet.hpp"

namespace aakd {

/// Directions per autodiff pass: 8 keeps a Jet in a few cache lines and needs ⌈n/8⌉ passes.
inline constexpr int kJetChunk = 8;
using ChunkJet = ceres::Jet<double, kJetChunk>;

/// Value y = f(x) and Jacobian J = ∂f/∂x (dim y × x).
template <class F>
void jet_jacobian(const F& f, const VecXd& x, VecXd& y, MatXd& J) {
  const int n = static_cast<int>(x.size());
  VecX<ChunkJet> xj(n);
  for (int start = 0; start < n; start += kJetChunk) {
    for (int i = 0; i < n; ++i) {
      xj[i] = ChunkJet(x[i]);
      if (i >= start && i < start + kJetChunk) xj[i].v[i - start] = 1.0;
    }
    const VecX<ChunkJet> yj = f(xj);
    if (start == 0) {
      y.resize(yj.size());
      J.resize(yj.size(), n);
      for (int r = 0; r < yj.size(); ++r) y[r] = yj[r].a;
    }
    for (int r = 0; r < yj.size(); ++r) {
      for (int c = start; c < std::min(n, start + kJetChunk); ++c) J(r, c) = yj[r].v[c - start];
    }
  }
}

/// Exact second derivatives along two chunks of directions (hessian_jet.hpp).
using HessianJet = SecondOrderJet<kJetChunk>;

/// Which inputs a Hessian differentiates: `nonlinear` (indices into x) may have any second derivatives; `linear`
/// ones enter f at most bilinearly with the nonlinear ones (their own block is zero and is not evaluated). Inputs in
/// neither list are held constant: their rows and columns of H must be zero.
struct HessianInputs {
  std::vector<int> nonlinear;
  std::vector<int> linear;
};

/// H = Σ_r w_r ∇²f_r(x) (dim n × n, symmetric) for f: R^n → R^m and weights w (dim m), by forward-over-forward
/// autodiff: one pass per pair of direction chunks (a, b) with a ≤ b over the listed inputs (nonlinear first), the
/// other triangle by symmetry; pairs of two chunks of linear inputs are skipped.
template <class F>
MatXd jet_weighted_hessian(const F& f, const VecXd& x, const VecXd& w, const HessianInputs& inputs) {
  const int n = static_cast<int>(x.size());
  std::vector<int> order = inputs.nonlinear;
  order.insert(order.end(), inputs.linear.begin(), inputs.linear.end());
  const int m = static_cast<int>(order.size()), first_linear = static_cast<int>(inputs.nonlinear.size());
  MatXd H = MatXd::Zero(n, n);
  VecX<HessianJet> xj(n);
  for (int a = 0; a < m; a += kJetChunk) {
    for (int b = a; b < m; b += kJetChunk) {
      if (a >= first_linear) continue;  // both chunks linear: a zero block
      for (int i = 0; i < n; ++i) xj[i] = HessianJet(x[i]);
      for (int l = a; l < std::min(m, a + kJetChunk); ++l) xj[order[l]].ga[l - a] = 1.0;
      for (int l = b; l < std::min(m, b + kJetChunk); ++l) xj[order[l]].gb[l - b] = 1.0;
      const VecX<HessianJet> yj = f(xj);
      HessianJet sum(0.0);
      for (int r = 0; r < yj.size(); ++r) sum += w[r] * yj[r];
      for (int la = a; la < std::min(m, a + kJetChunk); ++la) {
        for (int lb = b; lb < std::min(m, b + kJetChunk); ++lb) {
          const int i = order[la], j = order[lb];
          H(i, j) = sum.hab(la - a, lb - b);
          H(j, i) = H(i, j);
        }
      }
    }
  }
  return H;
}

/// All inputs nonlinear.
template <class F>
MatXd jet_weighted_hessian(const F& f, const VecXd& x, const VecXd& w) {
  HessianInputs all;
  for (int i = 0; i < x.size(); ++i) all.nonlinear.push_back(i);
  return jet_weighted_hessian(f, x, w, all);
}

/// Scalar value of a plain double or a Jet (for tests on branches).
inline double scalar_value(double x) { return x; }
template <class T, int N>
double scalar_value(const ceres::Jet<T, N>& x) { return x.a; }

}  // namespace aakd

