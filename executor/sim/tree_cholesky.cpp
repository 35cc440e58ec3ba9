#include "executor/sim/tree_cholesky.hpp"

#include <cmath>

namespace aakd {

namespace {

constexpr int kBase = TreeCholesky::kBase;
using Base = Eigen::Map<Vec6d>;
using ConstBase = Eigen::Map<const Vec6d>;

/// y[first … end) −= a · x[first … end); y and x never overlap (two columns, or a vector and a column), which spares
/// the compiler's overlap test on these short runs.
void subtract_scaled(double* __restrict y, const double* __restrict x, double a, TreeCholesky::Run run) {
  for (int i = run.first; i < run.end; ++i) y[i] -= a * x[i];
}

/// Step k (a joint dof) of Lᵀ y = x, after every descendant of k: y_k, then its share removed from the ancestors.
void eliminate_Lt(const TreeCholesky& f, double* x, int k) {
  x[k] *= f.inverse_diagonal[k];
  const double x_k = x[k];
  const double* u_k = &f.U(0, k);
  for (const TreeCholesky::Run& run : f.joint_ancestors(k)) subtract_scaled(x, u_k, x_k, run);
  Base(x) -= x_k * ConstBase(u_k);
}

/// The same step on three columns x, x + stride, x + 2 stride at once (one walk over the ancestors for all three).
void eliminate_Lt3(const TreeCholesky& f, double* __restrict x, int stride, int k) {
  double* x1 = x + stride;
  double* x2 = x + 2 * stride;
  const double d = f.inverse_diagonal[k];
  x[k] *= d;
  x1[k] *= d;
  x2[k] *= d;
  const double a0 = x[k], a1 = x1[k], a2 = x2[k];
  const double* u_k = &f.U(0, k);
  const auto subtract = [&](int first, int end) {
    for (int i = first; i < end; ++i) {
      const double u = u_k[i];
      x[i] -= a0 * u;
      x1[i] -= a1 * u;
      x2[i] -= a2 * u;
    }
  };
  for (const TreeCholesky::Run& run : f.joint_ancestors(k)) subtract(run.first, run.end);
  subtract(0, kBase);
}

}  // namespace

TreeCholesky tree_cholesky(const Model& model) {
  TreeCholesky f;
  const int nv = model.nv;
  f.parent.resize(nv);
  for (int k = 0; k < kBase; ++k) f.parent[k] = k - 1;
  for (int j = 0; j < model.n_joints; ++j) {
    const int parent_body = model.parent[Model::body_of_joint(j)];
    f.parent[Model::v_index(j)] = parent_body == 0 ? kBase - 1 : Model::v_index(parent_body - 1);
  }
  f.runs_begin.assign(1, 0);
  for (int k = 0; k < nv; ++k) {
    // The path to the base has descending indices: cut it where it jumps, then store the runs ascending.
    std::vector<TreeCholesky::Run> path;
    for (int i = k < kBase ? -1 : f.parent[k]; i >= kBase; i = f.parent[i]) {
      if (!path.empty() && path.back().first == i + 1) {
        path.back().first = i;
      } else {
        path.push_back({i, i + 1});
      }
    }
    f.runs.insert(f.runs.end(), path.rbegin(), path.rend());
    f.runs_begin.push_back(static_cast<int>(f.runs.size()));
  }
  f.U = MatXd::Zero(nv, nv);
  f.inverse_diagonal = VecXd::Zero(nv);
  return f;
}

bool factorize(TreeCholesky& f, const MatXd& M) {
  MatXd& U = f.U;
  U.triangularView<Eigen::Upper>() = M;
  Mat6d S = M.topLeftCorner<kBase, kBase>();
  for (int k = static_cast<int>(f.parent.size()) - 1; k >= kBase; --k) {
    if (!(U(k, k) > 0)) return false;
    const double d = std::sqrt(U(k, k));
    U(k, k) = d;
    f.inverse_diagonal[k] = 1 / d;
    double* u_k = &U(0, k);
    const std::span<const TreeCholesky::Run> runs = f.joint_ancestors(k);
    for (const TreeCholesky::Run& run : runs) {
      for (int i = run.first; i < run.end; ++i) u_k[i] /= d;
    }
    Base(u_k) /= d;
    // Column i (a joint ancestor) loses L(k, i) · L(k, j) for j its joint ancestors, itself and the base.
    for (size_t r = 0; r < runs.size(); ++r) {
      for (int i = runs[r].first; i < runs[r].end; ++i) {
        double* u_i = &U(0, i);
        for (size_t below = 0; below < r; ++below) subtract_scaled(u_i, u_k, u_k[i], runs[below]);
        subtract_scaled(u_i, u_k, u_k[i], {runs[r].first, i + 1});
        Base(u_i) -= u_k[i] * ConstBase(u_k);
      }
    }
    S.noalias() -= ConstBase(u_k) * ConstBase(u_k).transpose();
  }
  f.base.compute(S);
  if (f.base.info() != Eigen::Success) return false;
  f.base_inverse = f.base.matrixL().solve(Mat6d::Identity());
  return true;
}

void solve_Lt(const TreeCholesky& f, double* x) {
  for (int k = static_cast<int>(f.parent.size()) - 1; k >= kBase; --k) eliminate_Lt(f, x, k);
  Base{x} = (f.base_inverse * ConstBase(x)).eval();
}

void solve_Lt_path(const TreeCholesky& f, double* x, int leaf) {
  if (leaf >= kBase) {
    eliminate_Lt(f, x, leaf);
    const std::span<const TreeCholesky::Run> path = f.joint_ancestors(leaf);
    for (auto run = path.rbegin(); run != path.rend(); ++run) {
      for (int k = run->end - 1; k >= run->first; --k) eliminate_Lt(f, x, k);
    }
  }
  Base{x} = (f.base_inverse * ConstBase(x)).eval();
}

void solve_Lt_path3(const TreeCholesky& f, double* x, int stride, int leaf) {
  if (leaf >= kBase) {
    eliminate_Lt3(f, x, stride, leaf);
    const std::span<const TreeCholesky::Run> path = f.joint_ancestors(leaf);
    for (auto run = path.rbegin(); run != path.rend(); ++run) {
      for (int k = run->end - 1; k >= run->first; --k) eliminate_Lt3(f, x, stride, k);
    }
  }
  Eigen::Map<Eigen::Matrix<double, kBase, 3>, 0, Eigen::OuterStride<>> base(x, kBase, 3, Eigen::OuterStride<>(stride));
  base = (f.base_inverse * base).eval();
}

void solve_L(const TreeCholesky& f, double* x) {
  Base{x} = (f.base_inverse.transpose() * ConstBase(x)).eval();
  const int n = static_cast<int>(f.parent.size());
  for (int k = kBase; k < n; ++k) {
    const double* u_k = &f.U(0, k);
    double s = x[k] - ConstBase(u_k).dot(ConstBase(x));
    for (const TreeCholesky::Run& run : f.joint_ancestors(k)) {
      const int n_run = run.end - run.first;
      s -= Eigen::Map<const VecXd>(u_k + run.first, n_run).dot(Eigen::Map<const VecXd>(x + run.first, n_run));
    }
    x[k] = s * f.inverse_diagonal[k];
  }
}

}  // namespace aakd
