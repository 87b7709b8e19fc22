// A Transport over a POSIX file descriptor (serial port or socket), poll()-based: no call blocks
// past its deadline. Subclasses open the descriptor.
#pragma once

#include <string>

#include "drivers/transport/transport.hpp"

namespace omni::drivers {

class FdTransport : public Transport {
 public:
  ~FdTransport() override;
  FdTransport(const FdTransport&) = delete;
  FdTransport& operator=(const FdTransport&) = delete;

  void write(std::string_view bytes, Deadline deadline) override;
  std::string read_until(char delimiter, Deadline deadline) override;
  std::string read_exact(std::size_t n, Deadline deadline) override;
  std::string read_available() override;
  void reconnect(Deadline deadline) override;
  void close() override;

 protected:
  FdTransport() = default;
  /// Opens the descriptor (called by reconnect); throws DeviceError or TimeoutError.
  virtual int open_fd(Deadline deadline) = 0;
  /// Opens now; subclasses call this at the end of their constructor.
  void open(Deadline deadline);

 private:
  /// Waits for input until `deadline` and appends it to buffer_; false on timeout.
  bool fill(Deadline deadline);
  int ensure_open() const;
  [[noreturn]] void lost(const std::string& why);

  int fd_ = -1;
  std::string buffer_;
};

}  // namespace omni::drivers
