#include "drivers/emulators/emulator_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <vector>

#include <cerrno>
#include <cstring>

#include "core/common/error.hpp"

namespace omni::drivers {
namespace {

constexpr int kLoopMs = 2;

void set_nonblocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

}  // namespace

EmulatorServer::EmulatorServer(std::unique_ptr<DeviceEmulator> device, FaultSpec faults)
    : device_(std::move(device)) {
  if (!device_) throw InvalidArgument("emulator server: no device");
  apply_faults_locked(faults);
}

std::unique_ptr<EmulatorServer> EmulatorServer::on_pty(std::unique_ptr<DeviceEmulator> device,
                                                       FaultSpec faults) {
  std::unique_ptr<EmulatorServer> s(new EmulatorServer(std::move(device), faults));
  s->pty_ = std::make_unique<PseudoTerminal>();
  s->endpoint_ = s->pty_->slave_path();
  s->start();
  return s;
}

std::unique_ptr<EmulatorServer> EmulatorServer::on_tcp(std::unique_ptr<DeviceEmulator> device,
                                                       const std::string& host, int port,
                                                       FaultSpec faults) {
  if (port < 0 || port > 65535) {
    throw InvalidArgument("emulator: TCP port " + std::to_string(port) + " is outside 0..65535");
  }
  std::unique_ptr<EmulatorServer> s(new EmulatorServer(std::move(device), faults));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  const std::string numeric = host == "localhost" ? "127.0.0.1" : host;
  if (::inet_pton(AF_INET, numeric.c_str(), &addr.sin_addr) != 1) {
    throw InvalidArgument("emulator: '" + host + "' is not a numeric IPv4 address");
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw DeviceError(std::string("emulator: socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 4) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw DeviceError("emulator: cannot listen on " + host + ":" + std::to_string(port) + ": " +
                      why);
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  set_nonblocking(fd);
  s->listen_fd_ = fd;
  s->port_ = ntohs(addr.sin_port);
  s->endpoint_ = numeric + ":" + std::to_string(s->port_);
  s->start();
  return s;
}

EmulatorServer::~EmulatorServer() { stop(); }

void EmulatorServer::start() {
  thread_ = std::thread([this] { run(); });
}

void EmulatorServer::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (client_fd_ >= 0) ::close(client_fd_);
  if (listen_fd_ >= 0) ::close(listen_fd_);
  client_fd_ = listen_fd_ = -1;
  pty_.reset();
}

void EmulatorServer::apply_faults_locked(const FaultSpec& faults) {
  if (faults_.stuck) device_->stage().set_stuck(*faults_.stuck, false);
  faults_ = faults;
  rng_.seed(faults.seed);
  faults_since_ = SteadyClock::now();
  limit_sent_ = false;
  chunks_ = 0;
  outage_until_ = TimePoint{};
  if (faults_.stuck) device_->stage().set_stuck(*faults_.stuck, true);
}

void EmulatorServer::set_faults(const FaultSpec& faults) {
  std::lock_guard<std::mutex> lock(mutex_);
  apply_faults_locked(faults);
}

int EmulatorServer::data_fd() const { return pty_ ? pty_->master_fd() : client_fd_; }

void EmulatorServer::write_all(const std::string& bytes) {
  const int fd = data_fd();
  if (fd < 0) return;
  std::size_t done = 0;
  const Deadline give_up = deadline_in(std::chrono::milliseconds(200));
  while (done < bytes.size() && SteadyClock::now() < give_up) {
    const ssize_t n = ::send(fd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == ENOTSOCK) {
      const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (w > 0) done += static_cast<std::size_t>(w);
      if (w < 0 && errno != EAGAIN && errno != EINTR) return;
      if (w <= 0) ::usleep(200);
    } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      ::usleep(200);
    } else {
      return;  // the peer went away; the read side notices
    }
  }
}

void EmulatorServer::submit(std::string bytes, TimePoint now) {
  if (bytes.empty()) return;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (faults_.drop_probability > 0 && u(rng_) < faults_.drop_probability) return;
  if (faults_.corrupt_probability > 0 && u(rng_) < faults_.corrupt_probability) {
    // Flip the top bit of one byte that is not a line end (so a line-based reader still gets a
    // whole, but garbled, line).
    std::vector<std::size_t> candidates;
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      if (bytes[i] != '\r' && bytes[i] != '\n') candidates.push_back(i);
    }
    if (!candidates.empty()) {
      std::uniform_int_distribution<std::size_t> pick(0, candidates.size() - 1);
      bytes[candidates[pick(rng_)]] ^= static_cast<char>(0x80);
    }
  }
  queue_.push_back({now + faults_.delay, std::move(bytes)});
}

void EmulatorServer::flush_due(TimePoint now) {
  while (!queue_.empty() && queue_.front().due <= now) {
    write_all(queue_.front().bytes);
    queue_.pop_front();
  }
}

void EmulatorServer::drop_link(TimePoint now) {
  queue_.clear();
  device_->on_disconnect();
  if (pty_) {
    outage_until_ = now + faults_.outage;
  } else if (client_fd_ >= 0) {
    ::close(client_fd_);
    client_fd_ = -1;
  }
}

void EmulatorServer::run() {
  while (!stop_) {
    pollfd fds[2];
    int n = 0;
    if (listen_fd_ >= 0) fds[n++] = {listen_fd_, POLLIN, 0};
    const int data = data_fd();
    if (data >= 0) fds[n++] = {data, POLLIN, 0};
    ::poll(fds, static_cast<nfds_t>(n), kLoopMs);

    std::lock_guard<std::mutex> lock(mutex_);
    const TimePoint now = SteadyClock::now();
    if (listen_fd_ >= 0 && (fds[0].revents & POLLIN)) {
      const int c = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (c >= 0) {
        if (client_fd_ >= 0) ::close(client_fd_);
        client_fd_ = c;
        const int one = 1;
        ::setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        queue_.clear();
        device_->on_disconnect();
        ++connections_;
        write_all(device_->on_connect());
      }
    }
    const int fd = data_fd();
    if (fd >= 0 && fd == data) {
      const pollfd& p = fds[n - 1];
      if (p.revents & (POLLIN | POLLHUP | POLLERR)) {
        char chunk[4096];
        const ssize_t got = ::read(fd, chunk, sizeof chunk);
        if (got > 0) {
          if (now < outage_until_) {
            // the line is "unplugged": bytes are lost
          } else {
            ++chunks_;
            submit(device_->feed(std::string_view(chunk, static_cast<std::size_t>(got))), now);
            if (faults_.disconnect_after > 0 && chunks_ >= faults_.disconnect_after) {
              faults_.disconnect_after = 0;  // once
              drop_link(now);
            }
          }
        } else if (got == 0 && !pty_) {
          ::close(client_fd_);
          client_fd_ = -1;
          device_->on_disconnect();
          queue_.clear();
        }
      }
    }
    if (now >= outage_until_) {
      submit(device_->poll(), now);
      if (faults_.limit_axis && !limit_sent_ && now >= faults_since_ + faults_.limit_after) {
        limit_sent_ = true;
        submit(device_->limit_report(*faults_.limit_axis), now);
      }
      flush_due(now);
    }
  }
}

}  // namespace omni::drivers
