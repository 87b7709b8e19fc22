// A serial port (or pseudo-terminal slave) in raw 8N1 mode at a given baud rate.
#pragma once

#include <string>

#include "drivers/transport/fd_transport.hpp"

namespace omni::drivers {

class SerialTransport : public FdTransport {
 public:
  /// Opens `path` (e.g. /dev/ttyUSB0) at `baud` (one of the standard rates 1200 ... 230400, else
  /// InvalidArgument); DeviceError if it cannot be opened or configured.
  SerialTransport(std::string path, int baud);
  ~SerialTransport() override = default;
  std::string describe() const override;

 protected:
  int open_fd(Deadline deadline) override;

 private:
  std::string path_;
  int baud_;
};

}  // namespace omni::drivers
