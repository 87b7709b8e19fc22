#include "plugin/ippdme/csy.hpp"

#include <cmath>

namespace omni::ippdme {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

Eigen::Matrix3d about_z(double deg) {
  const double c = std::cos(deg * kDegToRad), s = std::sin(deg * kDegToRad);
  Eigen::Matrix3d m;
  m << c, s, 0, -s, c, 0, 0, 0, 1;
  return m;
}

Eigen::Matrix3d about_x(double deg) {
  const double c = std::cos(deg * kDegToRad), s = std::sin(deg * kDegToRad);
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, c, s, 0, -s, c;
  return m;
}

}  // namespace

Eigen::Isometry3d CsyTransform::to_upper() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = about_z(params[5]) * about_x(params[3]) * about_z(params[4]);
  t.translation() = Eigen::Vector3d(params[0], params[1], params[2]);
  return t;
}

CoordSystems::CoordSystems() {
  for (const char* n : {"PartCsy", "JogDisplayCsy", "JogMoveCsy", "SensorCsy", "MoveableMachineCsy",
                        "MultipleArmCsy"}) {
    transforms_[n] = CsyTransform{};
  }
}

bool CoordSystems::select(const std::string& name) {
  if (name != "MachineCsy" && name != "MoveableMachineCsy" && name != "MultipleArmCsy" &&
      name != "PartCsy") {
    return false;
  }
  selected_ = name;
  return true;
}

bool CoordSystems::set(const std::string& name, const std::array<double, 6>& params) {
  if (!(params[3] >= 0 && params[3] <= 180)) return false;
  CsyTransform t;
  t.params = params;
  for (int i : {4, 5}) {
    t.params[i] = std::fmod(t.params[i], 360.0);
    if (t.params[i] < 0) t.params[i] += 360.0;
  }
  transforms_[name] = t;
  return true;
}

Eigen::Isometry3d CoordSystems::selected_from_machine() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (selected_ == "MachineCsy") return t;
  t = transforms_.at("MultipleArmCsy").to_upper() * t;
  if (selected_ == "MultipleArmCsy") return t;
  t = transforms_.at("MoveableMachineCsy").to_upper() * t;
  if (selected_ == "MoveableMachineCsy") return t;
  return transforms_.at("PartCsy").to_upper() * t;
}

}  // namespace omni::ippdme
