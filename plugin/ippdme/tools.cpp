#include "plugin/ippdme/tools.hpp"

#include <algorithm>
#include <sstream>

namespace omni::ippdme {
namespace {

std::vector<std::string> split(const std::string& dotted) {
  std::vector<std::string> parts;
  std::stringstream ss(dotted);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  return parts;
}

Tool make_tool(const std::string& name, bool can_measure) {
  Tool t;
  t.name = name;
  t.can_measure = can_measure;
  t.go_to_par = {{"Speed", {100, 100, 1, 500}}, {"Accel", {100, 100, 1, 1000}}};
  t.pt_meas_par = {{"Speed", {10, 10, 1, 100}},
                   {"Accel", {100, 100, 1, 1000}},
                   {"Approach", {10, 10, 0, 100}},
                   {"Search", {10, 10, 0, 100}},
                   {"Retract", {10, 10, -1, 100}}};
  return t;
}

using Block = std::vector<std::pair<std::string, Parameter>>;

const Block* block_of(const Tool& t, const std::string& name) {
  if (name == "GoToPar") return &t.go_to_par;
  if (name == "PtMeasPar") return &t.pt_meas_par;
  return nullptr;
}

const Parameter* param_of(const Block& b, const std::string& name) {
  for (const auto& [n, p] : b) {
    if (n == name) return &p;
  }
  return nullptr;
}

double field_of(const Parameter& p, const std::string& sub, const std::string& method) {
  if (sub == "Act") return p.act;
  if (sub == "Def") return p.def;
  if (sub == "Min") return p.min;
  if (sub == "Max") return p.max;
  throw WireFailure(510, method, "no sub-property " + sub);
}

}  // namespace

void Tool::reset_to_defaults() {
  for (auto& [n, p] : go_to_par) p.act = p.def;
  for (auto& [n, p] : pt_meas_par) p.act = p.def;
}

ToolChanger::ToolChanger() {
  tools_ = {make_tool("BaseTool", false), make_tool("Camera", true), make_tool("RefTool", true),
            make_tool("NoTool", false)};
}

std::vector<std::string> ToolChanger::visible_names() const {
  std::vector<std::string> names;
  for (std::size_t i = 1; i < tools_.size(); ++i) names.push_back(tools_[i].name);
  return names;
}

void ToolChanger::change(const std::string& name, const std::string& method) {
  for (std::size_t i = 1; i < tools_.size(); ++i) {
    if (tools_[i].name == name) {
      active_ = static_cast<int>(i);
      tools_[i].reset_to_defaults();
      return;
    }
  }
  throw WireFailure(1502, method, "no tool " + name);
}

void ToolChanger::find(const std::string& name, const std::string& method) {
  for (std::size_t i = 0; i < tools_.size(); ++i) {
    if (tools_[i].name == name) {
      found_ = static_cast<int>(i);
      return;
    }
  }
  found_ = -1;
  throw WireFailure(1502, method, "no tool " + name);
}

const Tool* ToolChanger::tool_for(const std::string& head, const std::string& method) const {
  if (head == "Tool") return &tools_[active_];
  if (head == "FoundTool") {
    if (found_ < 0) throw WireFailure(1503, method, "FoundTool is UnDefTool");
    return &tools_[found_];
  }
  throw WireFailure(510, method, "unknown object " + head);
}

Tool* ToolChanger::tool_for(const std::string& head, const std::string& method) {
  return const_cast<Tool*>(static_cast<const ToolChanger*>(this)->tool_for(head, method));
}

std::string ToolChanger::get(const Argument& prop, const std::string& method) const {
  if (prop.kind != Argument::Kind::Property || !prop.values.empty()) {
    throw WireFailure(502, method, "GetProp takes properties with empty argument lists");
  }
  const std::vector<std::string> p = split(prop.text);
  if (p.size() < 2) throw WireFailure(510, method, prop.text);
  const Tool* t = tool_for(p[0], method);
  if (p.size() == 2 && p[1] == "Name") return prop.text + "(" + quote(t->name) + ")";
  if (p.size() < 3 || p.size() > 4) throw WireFailure(510, method, prop.text);
  const Block* b = block_of(*t, p[1]);
  if (!b) throw WireFailure(510, method, prop.text);
  const Parameter* par = param_of(*b, p[2]);
  if (!par) throw WireFailure(510, method, prop.text);
  const double v = field_of(*par, p.size() == 4 ? p[3] : "Act", method);
  return prop.text + "(" + format_number(v) + ")";
}

bool ToolChanger::set(const Argument& prop, const std::string& method) {
  if (prop.kind != Argument::Kind::Property || prop.values.size() != 1) {
    throw WireFailure(502, method, "SetProp takes properties with one value");
  }
  const std::vector<std::string> p = split(prop.text);
  if (p.size() < 3 || p.size() > 4) throw WireFailure(510, method, prop.text);
  Tool* t = tool_for(p[0], method);
  auto* b = const_cast<Block*>(block_of(*t, p[1]));
  if (!b) throw WireFailure(510, method, prop.text);
  auto* par = const_cast<Parameter*>(param_of(*b, p[2]));
  if (!par) throw WireFailure(510, method, prop.text);
  if (p.size() == 4 && p[3] != "Act") {
    if (p[3] == "Def" || p[3] == "Min" || p[3] == "Max") {
      throw WireFailure(509, method, "only Act can be set");
    }
    throw WireFailure(510, method, prop.text);
  }
  const double v = prop.values[0];
  par->act = std::clamp(v, par->min, par->max);
  return par->act != v;
}

std::vector<std::string> ToolChanger::enumerate(const Argument& prop,
                                                const std::string& method) const {
  if (prop.kind != Argument::Kind::Property || !prop.values.empty()) {
    throw WireFailure(502, method, "EnumProp takes one property with an empty argument list");
  }
  const std::vector<std::string> p = split(prop.text);
  const Tool* t = tool_for(p[0], method);
  const auto item = [](const std::string& name, const char* type) {
    return quote(name) + ", " + quote(type);
  };
  std::vector<std::string> lines;
  if (p.size() == 1) {
    lines = {item("Name", "String"), item("GoToPar", "Property"), item("PtMeasPar", "Property")};
    return lines;
  }
  const Block* b = block_of(*t, p[1]);
  if (!b) throw WireFailure(510, method, prop.text);
  if (p.size() == 2) {
    for (const auto& [n, par] : *b) {
      lines.push_back(item(n, "Number"));
      lines.push_back(item(n, "Property"));
    }
    return lines;
  }
  if (p.size() == 3 && param_of(*b, p[2])) {
    for (const char* sub : {"Act", "Def", "Max", "Min"}) lines.push_back(item(sub, "Number"));
    return lines;
  }
  throw WireFailure(510, method, prop.text);
}

}  // namespace omni::ippdme
