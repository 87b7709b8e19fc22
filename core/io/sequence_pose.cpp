#include "core/io/sequence_pose.hpp"

#include <Eigen/Geometry>

namespace omni::io {

Eigen::Vector3d rotvec_from_matrix(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.axis() * aa.angle();
}

Eigen::Matrix3d matrix_from_rotvec(const Eigen::Vector3d& rotvec) {
  const double angle = rotvec.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rotvec / angle).toRotationMatrix();
}

nlohmann::json pose_to_json(const Rigid3d& pose) {
  const Eigen::Vector3d r = rotvec_from_matrix(pose.linear());
  const Eigen::Vector3d t = pose.translation();
  return nlohmann::json{{"rotvec_rad", {r.x(), r.y(), r.z()}},
                        {"translation_m", {t.x(), t.y(), t.z()}}};
}

Rigid3d pose_from_json(const JsonFile& file, const nlohmann::json& node, const std::string& key,
                       const std::string& where) {
  const std::string here = where.empty() ? key : where + "." + key;
  const nlohmann::json& p = file.at(node, key, where);
  if (!p.is_object()) file.fail(here, "expected a pose {rotvec_rad, translation_m}");
  const Eigen::Vector3d r = file.vec3(p, "rotvec_rad", here);
  const Eigen::Vector3d t = file.vec3(p, "translation_m", here);
  return make_rigid<double>(matrix_from_rotvec(r), t);
}

}  // namespace omni::io
