#pragma once
// Random kinematic trees with rotors, built in code (Pinocchio's humanoidRandom idea): tests need no files and
// exercise arbitrary axes, offsets, inertias and gear ratios.
#include <random>

#include "models/configuration.hpp"
#include "models/model.hpp"

namespace aakd::testing {

inline Mat3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  return q.normalized().toRotationMatrix();
}

inline Inertia<double> random_inertia(std::mt19937& rng, double mass) {
  std::uniform_real_distribution<double> u(0.01, 0.1);
  std::uniform_real_distribution<double> c(-0.1, 0.1);
  const Mat3d R = random_rotation(rng);
  const double a = u(rng), b = u(rng), d = u(rng);
  const Vec3d principal(a + b, b + d, a + d);  // satisfies the triangle inequality
  const Mat3d I = R * principal.asDiagonal() * R.transpose() * mass;
  return Inertia<double>::from_com(mass, Vec3d(c(rng), c(rng), c(rng)), I);
}

/// A floating-base tree of n revolute joints; `chain` gives a serial chain, otherwise a random tree.
inline Model random_model(int n, unsigned seed, bool with_rotors = true, bool chain = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> off(-0.3, 0.3);
  std::uniform_real_distribution<double> mass(0.2, 3.0);
  std::uniform_real_distribution<double> ratio(1.0, 12.0);
  std::uniform_real_distribution<double> rotor(1e-5, 6e-4);
  std::normal_distribution<double> g(0, 1);
  Model m;
  m.name = "random" + std::to_string(seed);
  m.n_joints = n;
  m.n_bodies = n + 1;
  m.nq = 7 + n;
  m.nv = 6 + n;
  m.parent = {-1};
  m.X_tree = {Transform<double>()};
  m.axis = {Vec3d::Zero()};
  m.inertia = {random_inertia(rng, 8.0)};
  m.rotor_inertia = {Inertia<double>()};
  m.body_names = {"base"};
  for (int i = 1; i <= n; ++i) {
    std::uniform_int_distribution<int> parent(0, i - 1);
    m.parent.push_back(chain ? i - 1 : parent(rng));
    Transform<double> X;
    X.E = random_rotation(rng);
    X.r = Vec3d(off(rng), off(rng), off(rng));
    m.X_tree.push_back(X);
    const Vec3d axis = Vec3d(g(rng), g(rng), g(rng)).normalized();
    m.axis.push_back(axis);
    m.inertia.push_back(random_inertia(rng, mass(rng)));
    JointDrive d;
    d.module = "test";
    d.gear_ratio = with_rotors ? ratio(rng) : 1.0;
    d.rotor_inertia_spin = with_rotors ? rotor(rng) : 0.0;
    d.rotor_inertia_transverse = 0.6 * d.rotor_inertia_spin;
    m.drive.push_back(d);
    const Mat3d Ir = d.rotor_inertia_spin * axis * axis.transpose() +
                     d.rotor_inertia_transverse * (Mat3d::Identity() - axis * axis.transpose());
    m.rotor_inertia.push_back(Inertia<double>::from_com(0.0, Vec3d::Zero(), Ir));
    m.body_names.push_back("body" + std::to_string(i));
    m.joint_names.push_back("joint" + std::to_string(i));
    m.limits.push_back({-2.5, 2.5, 30.0, 50.0});
  }
  m.hash = "random";
  return m;
}

inline VecXd random_vector(int n, std::mt19937& rng, double scale = 1.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  VecXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

}  // namespace aakd::testing
