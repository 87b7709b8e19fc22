// The clock a simulated stage runs on: the monotonic clock live, or a manual clock that tests step
// (so a 10 s move takes no wall time and every run is repeatable).
#pragma once

#include <mutex>

#include "drivers/stage/stage.hpp"

namespace omni::drivers {

class StageClock {
 public:
  virtual ~StageClock() = default;
  virtual TimePoint now() const = 0;
  /// Returns at `t` or later (the manual clock jumps there).
  virtual void sleep_until(TimePoint t) = 0;
};

/// std::chrono::steady_clock.
class SteadyStageClock : public StageClock {
 public:
  TimePoint now() const override;
  void sleep_until(TimePoint t) override;
};

/// A clock that moves only when told to; sleep_until() advances it. Thread-safe.
class ManualClock : public StageClock {
 public:
  /// Starts at `start` (the current monotonic time by default, so stamps look realistic).
  explicit ManualClock(TimePoint start = SteadyClock::now()) : now_(start) {}
  TimePoint now() const override;
  void sleep_until(TimePoint t) override;
  void advance(SteadyClock::duration dt);

 private:
  mutable std::mutex mutex_;
  TimePoint now_;
};

}  // namespace omni::drivers
