// An in-process Transport for unit tests: bytes written go to a responder function, whose answer
// becomes readable at once. Nothing arrives later unless the test inject()s it, so a read that
// cannot be satisfied throws TimeoutError immediately instead of sleeping to the deadline.
#pragma once

#include <functional>
#include <string>

#include "drivers/transport/transport.hpp"

namespace omni::drivers {

class FakeTransport : public Transport {
 public:
  /// Called with each write's bytes; returns the bytes the "device" answers.
  using Responder = std::function<std::string(std::string_view written)>;

  explicit FakeTransport(Responder responder = {}) : responder_(std::move(responder)) {}

  void write(std::string_view bytes, Deadline deadline) override;
  std::string read_until(char delimiter, Deadline deadline) override;
  std::string read_exact(std::size_t n, Deadline deadline) override;
  std::string read_available() override;
  void reconnect(Deadline deadline) override;
  void close() override { connected_ = false; }
  std::string describe() const override { return "fake"; }

  /// Makes `bytes` readable as if the device had sent them unasked.
  void inject(std::string_view bytes) { rx_.append(bytes); }
  /// Everything written so far.
  const std::string& written() const { return tx_; }
  void clear_written() { tx_.clear(); }
  /// While disconnected, every call throws DeviceError (a pulled cable).
  void set_connected(bool connected) { connected_ = connected; }
  int reconnects() const { return reconnects_; }

 private:
  void require_connected() const;

  Responder responder_;
  std::string rx_, tx_;
  bool connected_ = true;
  int reconnects_ = 0;
};

}  // namespace omni::drivers
