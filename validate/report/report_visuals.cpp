// URDF <visual> primitives for the report's replay, read with urdfdom and placed in the model's body coordinates.
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include "models/configuration.hpp"
#include "models/error.hpp"
#include "models/io.hpp"
#include "models/model.hpp"
#include "validate/report/report_html.hpp"

namespace aakd {
namespace {

/// The visual's colour: its own material, else the robot-level material it names, else grey.
Eigen::Vector4d visual_colour(const urdf::ModelInterface& urdf, const urdf::Visual& visual) {
  urdf::MaterialConstSharedPtr material = visual.material;
  if (!material && !visual.material_name.empty()) material = urdf.getMaterial(visual.material_name);
  if (!material) return LinkVisual{}.rgba;
  const urdf::Color& c = material->color;
  return {c.r, c.g, c.b, c.a};
}

/// Shape and size of a primitive geometry; false for meshes.
bool primitive_shape(const urdf::Geometry& geometry, LinkVisual& out) {
  switch (geometry.type) {
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(geometry);
      out.shape = LinkVisual::Shape::Box;
      out.size = Vec3d(box.dim.x, box.dim.y, box.dim.z);
      return true;
    }
    case urdf::Geometry::SPHERE: {
      const double r = static_cast<const urdf::Sphere&>(geometry).radius;
      out.shape = LinkVisual::Shape::Sphere;
      out.size = Vec3d(r, r, r);
      return true;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
      out.shape = LinkVisual::Shape::Cylinder;
      out.size = Vec3d(cylinder.radius, cylinder.radius, cylinder.length);
      return true;
    }
    default:
      return false;
  }
}

}  // namespace

std::vector<LinkVisual> load_link_visuals(const std::filesystem::path& urdf_path, const Model& model) {
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(read_text_file(urdf_path));
  if (!urdf) throw InputError(urdf_path.string() + ": not a valid URDF (urdfdom rejected it)");
  std::vector<LinkVisual> visuals;
  for (const auto& [link_name, link] : urdf->links_) {
    const int frame = model.frame_index(link_name);
    if (frame < 0) continue;  // a link the model does not know (e.g. a world link) is not drawn
    const Frame& f = model.frames[frame];
    // frame_X_body: E = R_frame_body, r = frame origin in body coordinates.
    const Mat3d R_BF = f.X_body.E.transpose();
    for (const urdf::VisualSharedPtr& visual : link->visual_array) {
      if (!visual || !visual->geometry) continue;
      LinkVisual v;
      if (!primitive_shape(*visual->geometry, v)) continue;
      v.link = link_name;
      v.body = f.body;
      double qx, qy, qz, qw;
      visual->origin.rotation.getQuaternion(qx, qy, qz, qw);
      const Mat3d R_FV = quaternion_to_rotation<double>(qw, qx, qy, qz);
      const Vec3d p_FV(visual->origin.position.x, visual->origin.position.y, visual->origin.position.z);
      v.p_BV = f.X_body.r + R_BF * p_FV;
      v.R_BV = R_BF * R_FV;
      v.rgba = visual_colour(*urdf, *visual);
      visuals.push_back(v);
    }
  }
  return visuals;
}

}  // namespace aakd
