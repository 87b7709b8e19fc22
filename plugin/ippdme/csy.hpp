// I++ coordinate systems (spec 1.4.3 §6.3.3): MachineCsy and the transformation chain.
//
// MachineCsy is the session's output frame (R, or the user frame of the session config), in mm.
// Each transformation (X0, Y0, Z0, Theta, Psi, Phi) maps a point p of the frame below it to
//   p' = R(Phi)·R(Theta)·R(Psi)·p + (X0, Y0, Z0)
// with R(Psi), R(Phi) about z and R(Theta) about x as the spec writes them (§6.3.3, passive
// rotations: R(a) = [[cos a, sin a, 0], [-sin a, cos a, 0], [0, 0, 1]] about z), angles in degrees,
// Theta in [0, 180] (else error 1007). The chain, bottom up as the spec's picture 21 draws it:
//   MachineCsy → MultipleArmCsy → MoveableMachineCsy → PartCsy.
// JogDisplayCsy, JogMoveCsy and SensorCsy are stored and reported but act on nothing here.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <map>
#include <string>

namespace omni::ippdme {

struct CsyTransform {
  std::array<double, 6> params{0, 0, 0, 0, 0, 0};  ///< X0, Y0, Z0 [mm], Theta, Psi, Phi [deg]
  /// p_upper = to_upper * p_lower, in mm.
  Eigen::Isometry3d to_upper() const;
};

class CoordSystems {
 public:
  CoordSystems();
  /// "MachineCsy", "MoveableMachineCsy", "MultipleArmCsy", "PartCsy"; false if unknown.
  bool select(const std::string& name);
  const std::string& selected() const { return selected_; }
  /// Known transformation names (the four of SetCsyTransformation's list and PartCsy).
  bool has(const std::string& name) const { return transforms_.count(name) != 0; }
  const CsyTransform& get(const std::string& name) const { return transforms_.at(name); }
  /// Stores a transformation; Psi and Phi are normalised to [0, 360). Returns false if Theta is
  /// outside [0, 180] (the caller answers 1007).
  bool set(const std::string& name, const std::array<double, 6>& params);
  /// p_selected = selected_from_machine * p_machine [mm].
  Eigen::Isometry3d selected_from_machine() const;

 private:
  std::map<std::string, CsyTransform> transforms_;
  std::string selected_ = "MachineCsy";
};

}  // namespace omni::ippdme
