#include "drivers/emulators/fault_spec.hpp"

#include <cstdlib>
#include <sstream>

#include "core/common/error.hpp"

namespace omni::drivers {
namespace {

[[noreturn]] void bad(const std::string& item, const std::string& why) {
  throw InvalidArgument("fault spec item '" + item + "': " + why);
}

double parse_number(const std::string& item, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size())
    bad(item, "'" + text + "' is not a number");
  return v;
}

long parse_count(const std::string& item, const std::string& text) {
  const double v = parse_number(item, text);
  if (v < 0 || v != static_cast<double>(static_cast<long>(v))) {
    bad(item, "'" + text + "' is not a non-negative whole number");
  }
  return static_cast<long>(v);
}

Axis parse_axis(const std::string& item, const std::string& text) {
  if (text == "pan") return Axis::kPan;
  if (text == "tilt") return Axis::kTilt;
  bad(item, "axis '" + text + "' is not pan or tilt");
}

double parse_probability(const std::string& item, const std::string& text) {
  const double p = parse_number(item, text);
  if (!(p >= 0 && p <= 1)) bad(item, "probability must be within 0..1");
  return p;
}

}  // namespace

FaultSpec FaultSpec::parse(const std::string& text) {
  FaultSpec spec;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) bad(item, "expected KEY=VALUE");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "drop") {
      spec.drop_probability = parse_probability(item, value);
    } else if (key == "corrupt") {
      spec.corrupt_probability = parse_probability(item, value);
    } else if (key == "delay") {
      spec.delay = std::chrono::milliseconds(parse_count(item, value));
    } else if (key == "disconnect") {
      spec.disconnect_after = static_cast<int>(parse_count(item, value));
      if (spec.disconnect_after < 1) bad(item, "disconnect needs N >= 1");
    } else if (key == "outage") {
      spec.outage = std::chrono::milliseconds(parse_count(item, value));
    } else if (key == "stuck") {
      spec.stuck = parse_axis(item, value);
    } else if (key == "limit") {
      const auto at = value.find('@');
      spec.limit_axis = parse_axis(item, value.substr(0, at));
      spec.limit_after = std::chrono::milliseconds(
          at == std::string::npos ? 0 : parse_count(item, value.substr(at + 1)));
    } else if (key == "seed") {
      spec.seed = static_cast<unsigned long long>(parse_count(item, value));
    } else {
      bad(item, "unknown key '" + key +
                    "' (known: drop, corrupt, delay, disconnect, outage, stuck, limit, seed)");
    }
  }
  return spec;
}

bool FaultSpec::any() const {
  return drop_probability > 0 || corrupt_probability > 0 || delay.count() > 0 ||
         disconnect_after > 0 || stuck || limit_axis;
}

}  // namespace omni::drivers
