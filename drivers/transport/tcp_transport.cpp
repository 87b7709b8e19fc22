#include "drivers/transport/tcp_transport.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/common/error.hpp"

namespace omni::drivers {

TcpTransport::TcpTransport(std::string host, int port, Deadline deadline)
    : host_(std::move(host)), port_(port) {
  if (port_ < 1 || port_ > 65535) {
    throw InvalidArgument("TCP port " + std::to_string(port_) + " is outside 1..65535");
  }
  open(deadline);
}

std::string TcpTransport::describe() const { return "tcp " + host_ + ":" + std::to_string(port_); }

int TcpTransport::open_fd(Deadline deadline) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const int rc = ::getaddrinfo(host_.c_str(), std::to_string(port_).c_str(), &hints, &found);
  if (rc != 0) throw DeviceError(describe() + ": cannot resolve: " + ::gai_strerror(rc));
  std::string why = "no address";
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd =
        ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    int r = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (r != 0 && errno == EINPROGRESS) {
      pollfd p{fd, POLLOUT, 0};
      const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - SteadyClock::now());
      const int waited = ::poll(&p, 1, left.count() > 0 ? static_cast<int>(left.count()) : 0);
      if (waited == 0) {
        ::close(fd);
        ::freeaddrinfo(found);
        throw TimeoutError(describe() + ": connect did not complete before the deadline");
      }
      int err = 0;
      socklen_t len = sizeof err;
      ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
      r = err == 0 ? 0 : -1;
      errno = err;
    }
    if (r == 0) {
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      ::freeaddrinfo(found);
      return fd;
    }
    why = std::strerror(errno);
    ::close(fd);
  }
  ::freeaddrinfo(found);
  throw DeviceError(describe() + ": cannot connect: " + why);
}

}  // namespace omni::drivers
