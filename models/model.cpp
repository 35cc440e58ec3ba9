#include "models/model.hpp"

#include <cmath>

#include "models/configuration.hpp"

namespace aakd {

namespace {
template <class T>
int index_by_name(const std::vector<T>& items, const std::string& name) {
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == name) return static_cast<int>(i);
  }
  return -1;
}
int index_in(const std::vector<std::string>& names, const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}
}  // namespace

double Model::total_mass() const {
  double m = 0;
  for (const auto& I : inertia) m += I.mass;
  for (const auto& I : rotor_inertia) m += I.mass;
  return m;
}

int Model::joint_index(const std::string& n) const { return index_in(joint_names, n); }
int Model::body_index(const std::string& n) const { return index_in(body_names, n); }
int Model::frame_index(const std::string& n) const { return index_by_name(frames, n); }
int Model::contact_index(const std::string& n) const { return index_by_name(contacts, n); }

std::vector<int> Model::foot_contacts() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    if (contacts[i].role == ContactRole::Foot) out.push_back(static_cast<int>(i));
  }
  return out;
}

Eigen::Vector4d rotation_to_quaternion(const Mat3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;
  return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
}

VecXd neutral_configuration(const Model& model) {
  VecXd q = VecXd::Zero(model.nq);
  q[3] = 1;
  return q;
}

void normalize_configuration(const Model&, VecXd& q) {
  q.segment<4>(3).normalize();
}

VecXd random_configuration(const Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  std::normal_distribution<double> gauss(0, 1);
  VecXd q(model.nq);
  for (int k = 0; k < 3; ++k) q[k] = unit(rng);
  Eigen::Vector4d quat(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
  q.segment<4>(3) = quat.normalized();
  for (int j = 0; j < model.n_joints; ++j) {
    std::uniform_real_distribution<double> range(model.limits[j].lower, model.limits[j].upper);
    q[Model::q_index(j)] = range(rng);
  }
  return q;
}

}  // namespace aakd
