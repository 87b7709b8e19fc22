// A TCP client connection (IPv4/IPv6 via getaddrinfo), connected with a deadline.
#pragma once

#include <string>

#include "drivers/transport/fd_transport.hpp"

namespace omni::drivers {

class TcpTransport : public FdTransport {
 public:
  /// Connects to host:port before `deadline`: TimeoutError if it does not, DeviceError if refused
  /// or the name does not resolve; InvalidArgument for a port outside 1..65535.
  TcpTransport(std::string host, int port, Deadline deadline);
  ~TcpTransport() override = default;
  std::string describe() const override;

 protected:
  int open_fd(Deadline deadline) override;

 private:
  std::string host_;
  int port_;
};

}  // namespace omni::drivers
