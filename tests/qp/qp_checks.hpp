#pragma once
/// KKT checks shared by the QP tests.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "optimizer/qp_dense.hpp"

namespace aakd::test {

/// Largest KKT residual of a solved QP, each part scaled by the size of the terms it sums (so that a relative
/// tolerance applies): stationarity, primal feasibility, multiplier signs, complementarity.
inline double kkt_residual(const DenseQpView& qp, const DenseQpResult& r) {
  const Eigen::VectorXd x = r.x();
  const Eigen::MatrixXd H_full = qp.H.selfadjointView<Eigen::Lower>();
  const Eigen::VectorXd Hx = H_full * x;
  const Eigen::VectorXd stationarity = Hx + qp.g - qp.A_eq.transpose() * r.y_eq() - qp.C.transpose() * r.z_in();
  const double scale = 1.0 + std::max({Hx.lpNorm<Eigen::Infinity>(), qp.g.lpNorm<Eigen::Infinity>(),
                                       (qp.A_eq.transpose() * r.y_eq()).lpNorm<Eigen::Infinity>(),
                                       (qp.C.transpose() * r.z_in()).lpNorm<Eigen::Infinity>()});
  double worst = stationarity.lpNorm<Eigen::Infinity>() / scale;
  const double x_scale = 1.0 + x.lpNorm<Eigen::Infinity>();
  for (Eigen::Index i = 0; i < qp.A_eq.rows(); ++i) {
    worst = std::max(worst, std::abs(qp.A_eq.row(i).dot(x) - qp.b_eq(i)) /
                                (1.0 + qp.A_eq.row(i).norm() * x_scale + std::abs(qp.b_eq(i))));
  }
  const Eigen::VectorXd z = r.z_in();
  for (Eigen::Index i = 0; i < qp.C.rows(); ++i) {
    const double s = qp.C.row(i).dot(x);
    const double row_scale = 1.0 + qp.C.row(i).norm() * x_scale;
    const double lower_gap = std::isfinite(qp.l(i)) ? (s - qp.l(i)) / (row_scale + std::abs(qp.l(i))) : INFINITY;
    const double upper_gap = std::isfinite(qp.u(i)) ? (qp.u(i) - s) / (row_scale + std::abs(qp.u(i))) : INFINITY;
    worst = std::max({worst, -lower_gap, -upper_gap});
    // Complementarity: a positive multiplier needs an active lower bound, a negative one an active upper bound.
    const double z_scaled = std::abs(z(i)) / scale;
    if (z(i) > 0) worst = std::max(worst, std::min(z_scaled, lower_gap));
    if (z(i) < 0) worst = std::max(worst, std::min(z_scaled, upper_gap));
  }
  return worst;
}

}  // namespace aakd::test
