#include "drivers/sim/stage_clock.hpp"

#include <thread>

namespace omni::drivers {

TimePoint SteadyStageClock::now() const { return SteadyClock::now(); }
void SteadyStageClock::sleep_until(TimePoint t) { std::this_thread::sleep_until(t); }

TimePoint ManualClock::now() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return now_;
}

void ManualClock::sleep_until(TimePoint t) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (t > now_) now_ = t;
}

void ManualClock::advance(SteadyClock::duration dt) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (dt > SteadyClock::duration::zero()) now_ += dt;
}

}  // namespace omni::drivers
