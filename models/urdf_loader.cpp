#include "models/urdf_loader.hpp"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "models/configuration.hpp"
#include "models/error.hpp"
#include "models/io.hpp"

namespace aakd {

namespace {

/// Smallest eigenvalue accepted for a link's rotational inertia (kg·m²); below it the inertia is degenerate.
constexpr double kMinPrincipalInertia = 1e-12;
/// Relative slack on the triangle inequality of principal moments (rounding in published files).
constexpr double kTriangleSlack = 1e-6;

std::string fmt_num(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

Transform<double> parent_to_child(const urdf::Pose& pose) {
  double qx, qy, qz, qw;
  pose.rotation.getQuaternion(qx, qy, qz, qw);
  const Mat3d R = quaternion_to_rotation<double>(qw, qx, qy, qz);  // R_parent_child
  Transform<double> X;
  X.E = R.transpose();
  X.r = Vec3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

/// Link inertia in the link frame; validated.
Inertia<double> link_inertia(const urdf::Link& link, const std::string& file) {
  if (!link.inertial) return Inertia<double>();
  const urdf::Inertial& in = *link.inertial;
  const std::string at = where(file) + "link '" + link.name + "': <inertial>: ";
  if (!(in.mass >= 0)) throw InputError(at + "mass must be >= 0, got " + fmt_num(in.mass));
  Mat3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!I.allFinite()) throw InputError(at + "inertia has a non-finite entry");
  if (in.mass > 0) {
    const Eigen::SelfAdjointEigenSolver<Mat3d> eig(I);
    const Vec3d m = eig.eigenvalues();
    if (m.minCoeff() < kMinPrincipalInertia) {
      throw InputError(at + "inertia is not positive definite (principal moments " + fmt_num(m[0]) + ", " +
                       fmt_num(m[1]) + ", " + fmt_num(m[2]) +
                       "); note: urdfdom zeroes an inertia whose numbers carry spaces, e.g. ixx=\"0.1 \"");
    }
    const double slack = kTriangleSlack * m.sum();
    if (m[0] + m[1] < m[2] - slack || m[0] + m[2] < m[1] - slack || m[1] + m[2] < m[0] - slack) {
      throw InputError(at + "principal moments " + fmt_num(m[0]) + ", " + fmt_num(m[1]) + ", " + fmt_num(m[2]) +
                       " violate the triangle inequality (not a physical rigid body)");
    }
  }
  const Transform<double> X = parent_to_child(in.origin);  // inertial frame in the link frame
  const Mat3d R_link_inertial = X.E.transpose();
  const Mat3d I_link = R_link_inertial * I * R_link_inertial.transpose();
  return Inertia<double>::from_com(in.mass, X.r, I_link);
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// Joint names in the order they appear in the file (urdfdom stores them in a sorted map).
std::map<std::string, int> joint_file_order(const std::string& text) {
  std::map<std::string, int> order;
  const std::regex joint_tag(R"(<joint\s[^>]*name\s*=\s*["']([^"']+)["'])");
  int index = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), joint_tag); it != std::sregex_iterator(); ++it) {
    order.emplace((*it)[1].str(), index++);
  }
  return order;
}

std::string hex_digest(const std::string& a, const std::string& b) {
  // FNV-1a, 64 bit, over both files with a separator: identifies the robot, not a security measure.
  std::uint64_t h = 1469598103934665603ull;
  auto feed = [&h](const std::string& s) {
    for (unsigned char ch : s) {
      h ^= ch;
      h *= 1099511628211ull;
    }
    h ^= 0xff;
    h *= 1099511628211ull;
  };
  feed(a);
  feed(b);
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
  return buffer;
}

struct Builder {
  const urdf::ModelInterface& urdf;
  const std::string& file;
  const std::map<std::string, int>& order;
  Model& model;

  /// Adds `link` (reached through `X_body_link` from body `body`) and its subtree.
  void add_link(const urdf::Link& link, int body, const Transform<double>& link_X_body,
                const std::string& attached_to) {
    model.frames.push_back({link.name, body, link_X_body});
    // Merge this link's inertia into the body.
    const Inertia<double> I_link = link_inertia(link, file);
    model.inertia[body] += I_link.transformed_to_parent(link_X_body);
    if (ends_with(link.name, "_toe") || ends_with(link.name, "_heel") || ends_with(link.name, "_contact")) {
      ContactPoint c;
      c.name = link.name;
      c.body = body;
      c.p_B = link_X_body.r;  // link origin in body coordinates
      c.role = ends_with(link.name, "_contact") ? ContactRole::Collision : ContactRole::Foot;
      if (c.role == ContactRole::Foot) c.foot = attached_to;
      model.contacts.push_back(c);
    }
    std::vector<urdf::JointSharedPtr> children = link.child_joints;
    std::sort(children.begin(), children.end(), [this](const auto& a, const auto& b) {
      return order.at(a->name) < order.at(b->name);
    });
    for (const auto& joint : children) {
      const urdf::Link& child = *urdf.getLink(joint->child_link_name);
      const Transform<double> joint_X_link = parent_to_child(joint->parent_to_joint_origin_transform);
      const std::string at = where(file) + "joint '" + joint->name + "': ";
      switch (joint->type) {
        case urdf::Joint::FIXED:
          add_link(child, body, joint_X_link * link_X_body, link.name);
          break;
        case urdf::Joint::REVOLUTE: {
          if (!joint->limits) throw InputError(at + "revolute joint without <limit>");
          const urdf::JointLimits& lim = *joint->limits;
          if (!(lim.lower < lim.upper)) {
            throw InputError(at + "<limit>: expected lower < upper, got lower=" + fmt_num(lim.lower) +
                             " upper=" + fmt_num(lim.upper));
          }
          if (!(lim.effort > 0)) throw InputError(at + "<limit>: expected effort > 0, got " + fmt_num(lim.effort));
          if (!(lim.velocity > 0)) {
            throw InputError(at + "<limit>: expected velocity > 0, got " + fmt_num(lim.velocity));
          }
          const Vec3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
          if (!(axis.norm() > 1e-9)) throw InputError(at + "<axis>: zero axis");
          const int new_body = model.n_bodies++;
          model.parent.push_back(body);
          model.X_tree.push_back(joint_X_link * link_X_body);
          model.axis.push_back(axis.normalized());
          model.inertia.push_back(Inertia<double>());
          model.body_names.push_back(child.name);
          model.joint_names.push_back(joint->name);
          model.limits.push_back({lim.lower, lim.upper, lim.velocity, lim.effort});
          add_link(child, new_body, Transform<double>(), link.name);
          break;
        }
        case urdf::Joint::CONTINUOUS:
          throw InputError(at + "continuous joints are not supported: make it revolute with a <limit> (the "
                                "planner needs position limits)");
        default:
          throw InputError(at + "unsupported joint type (aakd models revolute and fixed joints; the floating "
                                "base is added by the loader, so the URDF root must be the base link)");
      }
    }
  }
};

void attach_drives(Model& model, const ActuatorSet& actuators) {
  model.drive.resize(model.n_joints);
  model.rotor_inertia.assign(model.n_bodies, Inertia<double>());
  for (const JointActuator& ja : actuators.joints) {
    if (model.joint_index(ja.joint) < 0) {
      throw InputError(where(actuators.source.string()) + "joints." + ja.joint +
                       ": no such actuated joint in the URDF (" + model.source + ")");
    }
  }
  for (int j = 0; j < model.n_joints; ++j) {
    const JointActuator* ja = actuators.find_joint(model.joint_names[j]);
    if (!ja) {
      throw InputError(where(actuators.source.string()) + "joints: missing an entry for actuated joint '" +
                       model.joint_names[j] + "'");
    }
    const ModuleSpec& module = actuators.module_of(*ja);
    JointDrive& d = model.drive[j];
    d.module = module.name;
    d.gear_ratio = module.gear_ratio * ja->belt_ratio;
    d.rotor_inertia_spin = module.rotor_inertia();
    d.rotor_inertia_transverse = module.rotor_transverse_ratio * d.rotor_inertia_spin;
    const Vec3d& a = model.axis[Model::body_of_joint(j)];
    const Mat3d I_rotor = d.rotor_inertia_spin * a * a.transpose() +
                          d.rotor_inertia_transverse * (Mat3d::Identity() - a * a.transpose());
    model.rotor_inertia[Model::body_of_joint(j)] = Inertia<double>::from_com(0.0, Vec3d::Zero(), I_rotor);
  }
}

}  // namespace

Model build_model_from_urdf_text(const std::string& text, const std::string& name, const ActuatorSet& actuators) {
  urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(text);
  if (!urdf) {
    throw InputError(where(name) +
                     "not a valid URDF (urdfdom rejected it; its message is printed above: a revolute joint "
                     "without <limit>, a malformed number, a missing link or a link with two parents)");
  }
  const urdf::LinkConstSharedPtr root = urdf->getRoot();
  if (!root) throw InputError(where(name) + "URDF has no root link");
  if (root->name == "world") {
    throw InputError(where(name) + "root link is 'world': aakd adds the floating base itself; make the base link "
                                   "the root");
  }
  const std::map<std::string, int> order = joint_file_order(text);
  Model model;
  model.name = urdf->getName();
  model.source = name;
  model.n_bodies = 1;
  model.parent = {-1};
  model.X_tree = {Transform<double>()};
  model.axis = {Vec3d::Zero()};
  model.inertia = {Inertia<double>()};
  model.body_names = {root->name};
  Builder{*urdf, name, order, model}.add_link(*root, 0, Transform<double>(), "");
  model.n_joints = model.n_bodies - 1;
  model.nq = 7 + model.n_joints;
  model.nv = 6 + model.n_joints;
  if (!(model.total_mass() > 0)) throw InputError(where(name) + "robot has no mass");
  // Foot contacts first (file order), then collision points.
  std::stable_partition(model.contacts.begin(), model.contacts.end(),
                        [](const ContactPoint& c) { return c.role == ContactRole::Foot; });
  attach_drives(model, actuators);
  return model;
}

Model load_model(const std::filesystem::path& urdf, const std::filesystem::path& actuators) {
  const std::string urdf_text = read_text_file(urdf);
  const ActuatorSet set = load_actuator_file(actuators);
  Model model = build_model_from_urdf_text(urdf_text, urdf.string(), set);
  model.source = urdf.string() + " + " + actuators.string();
  model.hash = hex_digest(urdf_text, read_text_file(actuators));
  return model;
}

std::filesystem::path default_actuator_file(const std::filesystem::path& urdf) {
  std::filesystem::path p = urdf;
  p.replace_extension(".actuators.yaml");
  return p;
}

Model load_model(const std::filesystem::path& urdf) { return load_model(urdf, default_actuator_file(urdf)); }

}  // namespace aakd
