#include "drivers/emulators/ptu_emulator.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "core/common/error.hpp"
#include "drivers/protocol/ptu_protocol.hpp"

namespace omni::drivers {
namespace {

constexpr double kRadPerArcsec = M_PI / (180.0 * 3600.0);
int index(Axis a) { return a == Axis::kPan ? 0 : 1; }
const char* Name(Axis a) { return a == Axis::kPan ? "Pan" : "Tilt"; }

/// Parses an optional signed integer; false when `text` is not one.
bool parse_argument(const std::string& text, std::optional<long>& out) {
  out.reset();
  if (text.empty()) return true;
  std::size_t i = (text[0] == '-' || text[0] == '+') ? 1 : 0;
  if (i == text.size() || text.size() > 12) return false;
  for (std::size_t k = i; k < text.size(); ++k) {
    if (!std::isdigit(static_cast<unsigned char>(text[k]))) return false;
  }
  out = std::stol(text);
  return true;
}

}  // namespace

void PtuEmulatorOptions::check() const {
  if (!(pan_arcsec_per_step > 0) || !(tilt_arcsec_per_step > 0)) {
    throw InvalidArgument("PTU emulator: resolution must be positive");
  }
  if (pan_min >= pan_max || tilt_min >= tilt_max) {
    throw InvalidArgument("PTU emulator: minimum position must be below the maximum");
  }
  if (upper_speed <= 0 || speed <= 0 || speed > upper_speed || lower_speed < 0 ||
      lower_speed >= upper_speed || accel <= 0 || accel > max_accel) {
    throw InvalidArgument(
        "PTU emulator: speeds/accelerations must satisfy 0 <= lower < speed <= "
        "upper and 0 < accel <= max_accel");
  }
}

PtuEmulator::PtuEmulator(PtuEmulatorOptions options, SimStageOptions base,
                         std::shared_ptr<StageClock> clock)
    : options_((options.check(), options)) {
  const double pan_step = options_.pan_arcsec_per_step * kRadPerArcsec;
  const double tilt_step = options_.tilt_arcsec_per_step * kRadPerArcsec;
  base.pan.travel = {options_.pan_min * pan_step, options_.pan_max * pan_step};
  base.tilt.travel = {options_.tilt_min * tilt_step, options_.tilt_max * tilt_step};
  base.pan.max_speed_rad_s = options_.upper_speed * pan_step;
  base.tilt.max_speed_rad_s = options_.upper_speed * tilt_step;
  base.pan.speed_rad_s = options_.speed * pan_step;
  base.tilt.speed_rad_s = options_.speed * tilt_step;
  base.pan.max_accel_rad_s2 = options_.max_accel * pan_step;
  base.tilt.max_accel_rad_s2 = options_.max_accel * tilt_step;
  base.pan.accel_rad_s2 = options_.accel * pan_step;
  base.tilt.accel_rad_s2 = options_.accel * tilt_step;
  stage_ = std::make_unique<SimStage>(base, std::move(clock));
  speed_[0] = speed_[1] = options_.speed;
  accel_[0] = accel_[1] = options_.accel;
}

double PtuEmulator::step_rad(Axis a) const {
  return (a == Axis::kPan ? options_.pan_arcsec_per_step : options_.tilt_arcsec_per_step) *
         kRadPerArcsec;
}

long PtuEmulator::steps_now(Axis a) {
  const AngleReading r = stage_->angles(stage_->clock().now());
  return std::lround((a == Axis::kPan ? r.pan_rad : r.tilt_rad) / step_rad(a));
}

std::string PtuEmulator::on_connect() {
  return "Directed Perception compatible PAN-TILT CONTROLLER (omnimeter emulator)\r\n"
         "Initializing...\r\n";
}

std::string PtuEmulator::reply(const std::string& terse, const std::string& verbose) const {
  return verbose_ ? verbose : terse;
}

bool PtuEmulator::motion_done() {
  return !stage_->moving(Axis::kPan) && !stage_->moving(Axis::kTilt);
}

std::string PtuEmulator::feed(std::string_view bytes) {
  input_.append(bytes);
  std::string out;
  while (wait_ == Wait::kNone) {
    const std::size_t pos = input_.find_first_of(" \r\n");
    if (pos == std::string::npos) break;
    const std::string token = input_.substr(0, pos);
    const char delimiter = input_[pos];
    input_.erase(0, pos + 1);
    if (token.empty()) continue;  // the LF of a CR LF pair, repeated spaces
    const bool echo = echo_;      // ED is echoed, EE is not: the state when the command came in
    std::string piece = echo ? token + delimiter : std::string();
    if (delimiter != ' ') piece += '\n';
    const std::string answer = execute(token);
    out += piece;
    if (wait_ != Wait::kNone) break;  // A or R: the answer follows when the motion has ended
    out += answer + "\r\n";
  }
  return out;
}

std::string PtuEmulator::poll() {
  std::string out;
  for (Axis a : {Axis::kPan, Axis::kTilt}) {
    const bool hit = stage_->at_limit(a);
    if (hit && !limit_seen_[index(a)]) out += limit_report(a);
    limit_seen_[index(a)] = hit;
  }
  if (wait_ != Wait::kNone && motion_done()) {
    out += wait_ == Wait::kReset ? "!T!T!P!P*\r\n" : "*\r\n";
    wait_ = Wait::kNone;
    out += feed("");
  }
  return out;
}

std::string PtuEmulator::execute(const std::string& token) {
  std::string upper;
  for (char c : token) upper += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  std::size_t letters = 0;
  while (letters < upper.size() && std::isalpha(static_cast<unsigned char>(upper[letters]))) {
    ++letters;
  }
  const auto op = ptu::op_from_text(upper.substr(0, letters));
  if (!op) return "! Illegal Command";
  std::optional<long> arg;
  if (!parse_argument(upper.substr(letters), arg)) return "! Illegal Command Argument";
  using ptu::Op;
  const bool takes_argument = *op == Op::kPP || *op == Op::kTP || *op == Op::kPO ||
                              *op == Op::kTO || *op == Op::kPS || *op == Op::kTS ||
                              *op == Op::kPA || *op == Op::kTA;
  if (arg && !takes_argument) return "! Illegal Command Argument";
  const auto number = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6f", v);
    return std::string(buf);
  };
  switch (*op) {
    case Op::kPP:
      return position_command(Axis::kPan, arg, false);
    case Op::kTP:
      return position_command(Axis::kTilt, arg, false);
    case Op::kPO:
      return position_command(Axis::kPan, arg, true);
    case Op::kTO:
      return position_command(Axis::kTilt, arg, true);
    case Op::kPS:
      return speed_command(Axis::kPan, arg);
    case Op::kTS:
      return speed_command(Axis::kTilt, arg);
    case Op::kPA:
    case Op::kTA: {
      const Axis a = *op == Op::kPA ? Axis::kPan : Axis::kTilt;
      const std::string n = Name(a);
      if (!arg) {
        const std::string v = std::to_string(accel_[index(a)]);
        return reply("* " + v, "* " + n + " acceleration is " + v + " positions/sec^2");
      }
      if (*arg > options_.max_accel) {
        return "! Maximum allowable " + n + " acceleration is " +
               std::to_string(options_.max_accel);
      }
      if (*arg < 1) return "! Minimum allowable " + n + " acceleration is 1";
      stage_->set_acceleration(a, *arg * step_rad(a), stage_->clock().now());
      accel_[index(a)] = *arg;
      return "*";
    }
    case Op::kPU:
    case Op::kTU: {
      const std::string n = *op == Op::kPU ? "Pan" : "Tilt";
      const std::string v = std::to_string(options_.upper_speed);
      return reply("* " + v, "* " + n + " upper speed limit is " + v + " positions/sec");
    }
    case Op::kPL:
    case Op::kTL: {
      const std::string n = *op == Op::kPL ? "Pan" : "Tilt";
      const std::string v = std::to_string(options_.lower_speed);
      return reply("* " + v, "* " + n + " lower speed limit is " + v + " positions/sec");
    }
    case Op::kPD:
    case Op::kTD: {
      const Axis a = *op == Op::kPD ? Axis::kPan : Axis::kTilt;
      const std::string v = std::to_string(std::lround(stage_->velocity(a) / step_rad(a)));
      return reply("* " + v,
                   "* Current " + std::string(Name(a)) + " speed is " + v + " positions/sec");
    }
    case Op::kPN: {
      const std::string v = std::to_string(options_.pan_min);
      return reply("* " + v, "* Minimum Pan position is " + v);
    }
    case Op::kPX: {
      const std::string v = std::to_string(options_.pan_max);
      return reply("* " + v, "* Maximum Pan position is " + v);
    }
    case Op::kTN: {
      const std::string v = std::to_string(options_.tilt_min);
      return reply("* " + v, "* Minimum Tilt position is " + v);
    }
    case Op::kTX: {
      const std::string v = std::to_string(options_.tilt_max);
      return reply("* " + v, "* Maximum Tilt position is " + v);
    }
    case Op::kPR:
    case Op::kTR: {
      const std::string v =
          number(*op == Op::kPR ? options_.pan_arcsec_per_step : options_.tilt_arcsec_per_step);
      return reply("* " + v, "* " + v + " seconds arc per position");
    }
    case Op::kCI:
      if (velocity_mode_) stage_->stop(stage_->clock().now());
      velocity_mode_ = false;
      return "*";
    case Op::kCV:
      velocity_mode_ = true;
      return "*";
    case Op::kC:
      return velocity_mode_ ? reply("* CV", "* Pure Velocity Control Mode")
                            : reply("* CI", "* Independent Position Control Mode");
    case Op::kI:
      slaved_ = false;
      return "*";
    case Op::kS:
      slaved_ = true;
      return "*";
    case Op::kA:
      for (Axis a : {Axis::kPan, Axis::kTilt}) {
        if (pending_[index(a)]) stage_->move_axis(a, *pending_[index(a)] * step_rad(a));
        pending_[index(a)].reset();
      }
      wait_ = Wait::kAwait;
      return "";
    case Op::kH:
      stage_->halt(stage_->clock().now());
      pending_[0].reset();
      pending_[1].reset();
      return "*";
    case Op::kHP:
    case Op::kHT: {
      const Axis a = *op == Op::kHP ? Axis::kPan : Axis::kTilt;
      stage_->halt_axis(a);
      pending_[index(a)].reset();
      return "*";
    }
    case Op::kR:
      pending_[0].reset();
      pending_[1].reset();
      velocity_mode_ = false;
      stage_->move_axis(Axis::kPan, 0.0);
      stage_->move_axis(Axis::kTilt, 0.0);
      wait_ = Wait::kReset;
      return "";
    case Op::kLE:
      limits_enabled_ = true;
      return "*";
    case Op::kLD:
      limits_enabled_ = false;
      return "*";
    case Op::kL:
      return limits_enabled_ ? reply("* LE", "* Limit bounds are ENABLED (soft limits enabled)")
                             : reply("* LD", "* Limit bounds are DISABLED (soft limits disabled)");
    case Op::kFT:
      verbose_ = false;
      return "*";
    case Op::kFV:
      verbose_ = true;
      return "*";
    case Op::kED:
      echo_ = false;
      return "*";
    case Op::kEE:
      echo_ = true;
      return "*";
    case Op::kE:
      return echo_ ? "* Echoing ON" : "* Echoing OFF";
    case Op::kV:
      return std::string("* ") + kVersion;
  }
  return "! Illegal Command";
}

std::string PtuEmulator::position_command(Axis a, const std::optional<long>& arg, bool offset) {
  const std::string n = Name(a);
  if (!arg) {
    const long now = steps_now(a);
    if (offset) {
      const long to_go = std::lround(stage_->target(a) / step_rad(a)) - now;
      return reply("* " + std::to_string(to_go),
                   "* Current " + n + " offset is " + std::to_string(to_go));
    }
    return reply("* " + std::to_string(now),
                 "* Current " + n + " position is " + std::to_string(now));
  }
  const long target = offset ? steps_now(a) + *arg : *arg;
  const long lo = a == Axis::kPan ? options_.pan_min : options_.tilt_min;
  const long hi = a == Axis::kPan ? options_.pan_max : options_.tilt_max;
  if (target > hi || target < lo) {
    if (limits_enabled_) {
      return target > hi ? "! Maximum allowable " + n + " position is " + std::to_string(hi)
                         : "! Minimum allowable " + n + " position is " + std::to_string(lo);
    }
    // Limits disabled: the axis runs into its hard stop, which the device reports as !P / !T.
    stage_->set_axis_rate(a, (target > hi ? 1.0 : -1.0) * speed_[index(a)] * step_rad(a));
    return "*";
  }
  if (slaved_) {
    pending_[index(a)] = target;
  } else {
    stage_->move_axis(a, target * step_rad(a));
  }
  return "*";
}

std::string PtuEmulator::speed_command(Axis a, const std::optional<long>& arg) {
  const std::string n = Name(a);
  if (!arg) {
    const std::string v = std::to_string(speed_[index(a)]);
    return reply("* " + v, "* Target " + n + " speed is " + v + " positions/sec");
  }
  const long upper = options_.upper_speed;
  if (velocity_mode_) {
    if (std::labs(*arg) > upper) {
      return "! Maximum allowable " + n + " speed is " + std::to_string(upper);
    }
    stage_->set_axis_rate(a, *arg * step_rad(a));
    speed_[index(a)] = *arg;
    return "*";
  }
  if (*arg > upper) return "! Maximum allowable " + n + " speed is " + std::to_string(upper);
  const long lower = std::max(options_.lower_speed, 1L);
  if (*arg < lower) return "! Minimum allowable " + n + " speed is " + std::to_string(lower);
  stage_->set_speed(a, *arg * step_rad(a), stage_->clock().now());
  speed_[index(a)] = *arg;
  return "*";
}

}  // namespace omni::drivers
