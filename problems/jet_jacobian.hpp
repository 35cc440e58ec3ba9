#pragma once
/// Forward-mode autodiff of a small vector function with ceres::Jet, in chunks of kJetChunk directions, so the input
/// dimension need not be known at compile time. f is a generic callable: `template <class T> VecX<T> f(const VecX<T>&)`.
#include <ceres/jet.h>

#include "models/spatial.hpp"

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

/// Scalar value of a plain double or a Jet (for tests on branches).
inline double scalar_value(double x) { return x; }
template <class T, int N>
double scalar_value(const ceres::Jet<T, N>& x) { return x.a; }

}  // namespace aakd
