// Rigid transforms in the project's JSON files (sequence manifests, rig files).
//
// A pose is {"rotvec_rad": [rx, ry, rz], "translation_m": [tx, ty, tz]}: the rotation as an
// angle-axis vector (direction = axis, norm = angle in radians, right-hand rule) and the
// translation in metres. The transform is named by its frames where it is stored, e.g.
// "cam_from_object" maps object-frame points to the camera frame. Doubles are written with 17
// significant digits, so a write/read round trip is exact to the last bit of the rotation vector.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/geometry/rigid.hpp"
#include "core/io/json_file.hpp"

namespace omni::io {

nlohmann::json pose_to_json(const Rigid3d& pose);

/// Reads the pose at `key` below `node`; FormatError naming the file and "where.key.rotvec_rad"
/// (or translation_m) if missing or not 3 finite numbers.
Rigid3d pose_from_json(const JsonFile& file, const nlohmann::json& node, const std::string& key,
                       const std::string& where = "");

/// Angle-axis vector of a rotation matrix (robust near 0 and π).
Eigen::Vector3d rotvec_from_matrix(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d matrix_from_rotvec(const Eigen::Vector3d& rotvec);

}  // namespace omni::io
