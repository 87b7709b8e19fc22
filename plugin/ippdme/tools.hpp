// Tools as sensor presets (spec 1.4.3 §6.3.2.14-23, §6.3.6-7): a camera instrument has no probe,
// so a "tool" is a named preset of the camera with the spec's parameter blocks.
//
// Tools: "Camera" (measures; the default), "RefTool" (the spec's reference tool, measures too),
// "NoTool" (can only move: aims but refuses PtMeas). "BaseTool" holds the defaults and is not
// enumerated or activated; "UnDefTool" is what FoundTool() is before a successful FindTool().
// The GoToPar (Speed, Accel) and PtMeasPar (Speed, Accel, Approach, Search, Retract) blocks are
// kept and reported as the spec requires (Act/Def/Min/Max, clamping with warning 0504), but the
// camera does not use them: aiming runs at the stage's own speed and a camera has no approach.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "plugin/ippdme/error_table.hpp"
#include "plugin/ippdme/protocol.hpp"

namespace omni::ippdme {

struct Parameter {
  double act, def, min, max;
};

struct Tool {
  std::string name;
  bool can_measure = true;
  std::vector<std::pair<std::string, Parameter>> go_to_par;    ///< Speed [mm/s], Accel [mm/s²]
  std::vector<std::pair<std::string, Parameter>> pt_meas_par;  ///< + Approach, Search, Retract [mm]
  void reset_to_defaults();
};

class ToolChanger {
 public:
  ToolChanger();

  /// Names EnumTools lists, in order.
  std::vector<std::string> visible_names() const;
  const Tool& active() const { return tools_[active_]; }
  bool active_defined() const { return active_ >= 0; }

  /// ChangeTool / SetTool: throws WireFailure 1502 for an unknown, hidden or undefined name.
  void change(const std::string& name, const std::string& method);
  /// FindTool: sets FoundTool, or makes it UnDefTool and throws WireFailure 1502.
  void find(const std::string& name, const std::string& method);

  /// GetProp argument (e.g. Tool.PtMeasPar.Speed.Max()) -> "Tool.PtMeasPar.Speed.Max(3000)".
  std::string get(const Argument& prop, const std::string& method) const;
  /// SetProp argument (e.g. Tool.GoToPar.Speed(30)); returns true if the value was clamped
  /// (the caller sends warning 0504).
  bool set(const Argument& prop, const std::string& method);
  /// EnumProp argument -> data lines ("\"Speed\", \"Property\"", ...).
  std::vector<std::string> enumerate(const Argument& prop, const std::string& method) const;

 private:
  Tool* tool_for(const std::string& head, const std::string& method);
  const Tool* tool_for(const std::string& head, const std::string& method) const;

  std::vector<Tool> tools_;  // [0] is BaseTool
  int active_ = 1;
  int found_ = -1;  // -1: UnDefTool
};

}  // namespace omni::ippdme
