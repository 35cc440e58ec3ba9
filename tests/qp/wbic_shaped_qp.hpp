#pragma once
/// A QP shaped like Cheetah-Software's WBIC stage-3 QP (reference wbic-mpc.md §1.5) with random but plausible data:
/// z = [δ_fb (6); δ_f (12)], G = diag(0.1·1₆, 1₁₂), 6 floating-base rows [A_fb | −J_cᵀ] z = b, and
/// U (f_des + δ_f) ≥ u with the 6-row pyramid per contact (μ = 0.4, f_z ≤ 1500 N). Shared by tests and bench.
#include <random>

#include "optimizer/qp_dense.hpp"

namespace aakd::test {

/// `force_spread_N` sets how far the MPC forces f_des stray from the pyramid: large values activate friction rows.
inline DenseQp wbic_shaped_qp(unsigned seed, double force_spread_N = 10.0) {
  constexpr double kMu = 0.4;
  constexpr double kFzMax_N = 1500.0;
  constexpr double kBaseWeight = 0.1, kForceWeight = 1.0;  // Cheetah's W_fb, W_rf
  constexpr double kNormalForce_N = 40.0;
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  DenseQp qp(18, 6, 24);
  qp.H.diagonal() << Eigen::VectorXd::Constant(6, kBaseWeight), Eigen::VectorXd::Constant(12, kForceWeight);
  Eigen::MatrixXd A_fb(6, 6), Jt(6, 12);
  for (Eigen::Index i = 0; i < A_fb.size(); ++i) A_fb.data()[i] = normal(rng);
  A_fb = A_fb * A_fb.transpose() + 6.0 * Eigen::MatrixXd::Identity(6, 6);  // composite inertia: SPD
  for (Eigen::Index i = 0; i < Jt.size(); ++i) Jt.data()[i] = normal(rng);
  qp.A_eq << A_fb, -Jt;
  for (int i = 0; i < 6; ++i) qp.b_eq(i) = 50.0 * normal(rng);
  Eigen::Matrix<double, 6, 3> U;
  U << 0, 0, 1, 1, 0, kMu, -1, 0, kMu, 0, 1, kMu, 0, -1, kMu, 0, 0, -1;
  Eigen::Matrix<double, 6, 1> lower;
  lower << 0, 0, 0, 0, 0, -kFzMax_N;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d f_des(force_spread_N * normal(rng), force_spread_N * normal(rng), kNormalForce_N);
    qp.C.block<6, 3>(6 * c, 6 + 3 * c) = U;
    qp.l.segment<6>(6 * c) = lower - U * f_des;
  }
  return qp;
}

}  // namespace aakd::test
