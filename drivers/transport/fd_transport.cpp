#include "drivers/transport/fd_transport.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "core/common/error.hpp"

namespace omni::drivers {
namespace {

/// Milliseconds left until `deadline`, rounded up, at least 0.
int ms_left(Deadline deadline) {
  const auto left = deadline - SteadyClock::now();
  if (left <= SteadyClock::duration::zero()) return 0;
  return static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(left).count());
}

}  // namespace

FdTransport::~FdTransport() { close(); }

void FdTransport::open(Deadline deadline) {
  close();
  fd_ = open_fd(deadline);
}

void FdTransport::reconnect(Deadline deadline) { open(deadline); }

void FdTransport::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  buffer_.clear();
}

int FdTransport::ensure_open() const {
  if (fd_ < 0) throw DeviceError(describe() + ": not connected (reconnect first)");
  return fd_;
}

void FdTransport::lost(const std::string& why) {
  const std::string name = describe();
  close();
  throw DeviceError(name + ": link lost: " + why);
}

void FdTransport::write(std::string_view bytes, Deadline deadline) {
  const int fd = ensure_open();
  std::size_t done = 0;
  while (done < bytes.size()) {
    // send() with MSG_NOSIGNAL on sockets: a peer that has gone away is an EPIPE error here,
    // not a SIGPIPE that would kill the host process; plain write() for terminals.
    ssize_t n = ::send(fd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == ENOTSOCK) n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) lost(std::strerror(errno));
    pollfd p{fd, POLLOUT, 0};
    const int left = ms_left(deadline);
    const int r = ::poll(&p, 1, left);
    if (r == 0) throw TimeoutError(describe() + ": write did not complete before the deadline");
    if (r < 0 && errno != EINTR) lost(std::strerror(errno));
    if (r > 0 && (p.revents & (POLLERR | POLLHUP | POLLNVAL))) lost("hang-up while writing");
  }
}

bool FdTransport::fill(Deadline deadline) {
  const int fd = ensure_open();
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, ms_left(deadline));
    if (r < 0) {
      if (errno == EINTR) continue;
      lost(std::strerror(errno));
    }
    if (r == 0) return false;
    char chunk[4096];
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n > 0) {
      buffer_.append(chunk, static_cast<std::size_t>(n));
      return true;
    }
    if (n == 0) lost("peer closed the connection");
    if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) {
      if (SteadyClock::now() >= deadline) return false;
      continue;
    }
    lost(std::strerror(errno));
  }
}

std::string FdTransport::read_until(char delimiter, Deadline deadline) {
  for (;;) {
    const auto pos = buffer_.find(delimiter);
    if (pos != std::string::npos) {
      std::string out = buffer_.substr(0, pos + 1);
      buffer_.erase(0, pos + 1);
      return out;
    }
    if (!fill(deadline)) {
      throw TimeoutError(describe() + ": no complete reply before the deadline (have " +
                         std::to_string(buffer_.size()) + " bytes)");
    }
  }
}

std::string FdTransport::read_exact(std::size_t n, Deadline deadline) {
  while (buffer_.size() < n) {
    if (!fill(deadline)) {
      throw TimeoutError(describe() + ": " + std::to_string(buffer_.size()) + " of " +
                         std::to_string(n) + " bytes before the deadline");
    }
  }
  std::string out = buffer_.substr(0, n);
  buffer_.erase(0, n);
  return out;
}

std::string FdTransport::read_available() {
  ensure_open();
  while (fill(SteadyClock::now())) {
  }
  std::string out;
  out.swap(buffer_);
  return out;
}

}  // namespace omni::drivers
