#include "plugin/ippdme/tcp_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>

namespace omni::ippdme {
namespace {

int poll_ms(std::chrono::milliseconds d) { return static_cast<int>(d.count()); }

}  // namespace

void ServerOptions::check() const {
  in_addr addr{};
  if (inet_pton(AF_INET, host.c_str(), &addr) != 1) {
    throw InvalidArgument("listen address \"" + host + "\" is not a numeric IPv4 address");
  }
  if (port < 0 || port > 65535) {
    throw InvalidArgument("port " + std::to_string(port) + " is outside 0..65535");
  }
  if (poll_interval.count() <= 0 || write_timeout.count() <= 0) {
    throw InvalidArgument("poll_interval and write_timeout must be positive");
  }
}

void parse_listen_address(const std::string& text, ServerOptions& options) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    throw InvalidArgument("listen address \"" + text + "\": expected HOST:PORT");
  }
  const std::string port = text.substr(colon + 1);
  for (char c : port) {
    if (c < '0' || c > '9') throw InvalidArgument("listen port \"" + port + "\" is not a number");
  }
  if (port.size() > 5) throw InvalidArgument("listen port \"" + port + "\" is too large");
  options.host = text.substr(0, colon);
  options.port = std::stoi(port);
  options.check();
}

TcpServer::TcpServer(Session& session, ServerOptions options)
    : session_(session), options_(std::move(options)) {
  options_.check();
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw DeviceError(std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(options_.port));
  inet_pton(AF_INET, options_.host.c_str(), &addr.sin_addr);
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(listen_fd_, 4) != 0) {
    const std::string why = std::strerror(errno);
    ::close(listen_fd_);
    throw DeviceError("cannot listen on " + options_.host + ":" + std::to_string(options_.port) +
                      ": " + why);
  }
  socklen_t len = sizeof addr;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  engine_ = std::make_unique<Engine>(session_, [this](const std::string& l) { write_line(l); });
}

TcpServer::~TcpServer() {
  stop();
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

void TcpServer::log(const std::string& line) const {
  if (options_.log) options_.log(line);
}

void TcpServer::start() {
  background_ = std::thread([this] { run(); });
}

void TcpServer::stop() {
  stop_ = true;
  if (background_.joinable()) background_.join();
  if (client_thread_.joinable()) client_thread_.join();
}

void TcpServer::run() {
  while (!stop_) {
    pollfd p{listen_fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, poll_ms(options_.poll_interval));
    if (r <= 0) continue;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    if (client_active_) {
      const std::string refusal =
          event_tag0().text() + " " + format_error(make_error(kErrServerBusy, "Connect")) + "\r\n";
      (void)::send(fd, refusal.data(), refusal.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(fd);
      log("refused a second client: one client at a time");
      continue;
    }
    if (client_thread_.joinable()) client_thread_.join();
    client_active_ = true;
    client_thread_ = std::thread([this, fd] { serve_client(fd); });
  }
  if (client_thread_.joinable()) client_thread_.join();
}

void TcpServer::write_line(const std::string& line) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  if (client_fd_ < 0) return;
  const std::string bytes = line + "\r\n";
  std::size_t sent = 0;
  const auto deadline = std::chrono::steady_clock::now() + options_.write_timeout;
  while (sent < bytes.size()) {
    const ssize_t n =
        ::send(client_fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) break;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd p{client_fd_, POLLOUT, 0};
    if (left.count() <= 0 || ::poll(&p, 1, poll_ms(left)) <= 0) break;
  }
  if (sent < bytes.size()) {
    log("client not reading or gone: dropping the connection");
    ::shutdown(client_fd_, SHUT_RDWR);
    client_fd_ = -1;
  }
}

void TcpServer::serve_client(int fd) {
  {
    std::lock_guard<std::mutex> lock(write_mutex_);
    client_fd_ = fd;
  }
  log("client connected");
  std::mutex queue_mutex;
  std::condition_variable queue_cv;
  std::deque<Engine::Job> queue;
  bool reader_done = false;
  std::string running;  // the command the worker is executing, for the log

  std::thread worker([&] {
    std::unique_lock<std::mutex> lock(queue_mutex);
    while (true) {
      queue_cv.wait(lock, [&] { return reader_done || !queue.empty(); });
      if (queue.empty()) return;
      Engine::Job job = std::move(queue.front());
      queue.pop_front();
      running = job.command ? job.command->line : job.tag.text();
      lock.unlock();
      engine_->execute(job);
      lock.lock();
      running.clear();
    }
  });

  std::string buffer;
  bool discarding = false;  // inside an overlong line, until its CR LF
  char chunk[4096];
  while (!stop_) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, poll_ms(options_.poll_interval));
    if (r < 0 && errno != EINTR) break;
    if (r <= 0) continue;
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
    if (n <= 0) break;
    buffer.append(chunk, static_cast<std::size_t>(n));
    std::size_t start = 0;
    while (true) {
      const std::size_t end = buffer.find("\r\n", start);
      if (end == std::string::npos) break;
      std::string line = buffer.substr(start, end - start);
      start = end + 2;
      if (discarding) {
        discarding = false;
        continue;
      }
      if (line.size() > kMaxLineLength) {
        log("discarded a line of " + std::to_string(line.size()) + " characters");
        engine_->send_event_error(8, "ReadLine");
        continue;
      }
      if (auto job = engine_->accept(line)) {
        std::lock_guard<std::mutex> lock(queue_mutex);
        queue.push_back(std::move(*job));
        queue_cv.notify_one();
      }
    }
    buffer.erase(0, start);
    if (buffer.size() > kMaxLineLength + 1) {
      if (!discarding) {
        log("discarding a line longer than 65536 characters");
        engine_->send_event_error(8, "ReadLine");
      }
      discarding = true;
      // Keep a trailing CR: it may be the first half of the terminator.
      buffer.erase(0, buffer.size() - (buffer.back() == '\r' ? 1 : 0));
    }
  }
  {
    std::lock_guard<std::mutex> lock(queue_mutex);
    if (!buffer.empty() && !discarding) {
      log("client disconnected mid-line; discarded " + std::to_string(buffer.size()) +
          " bytes without CR LF");
    }
    if (!queue.empty()) {
      log("client disconnected with " + std::to_string(queue.size()) +
          " acknowledged command(s) pending; they are dropped");
    }
    if (!running.empty()) log("client disconnected while running \"" + running + "\"");
    queue.clear();
    reader_done = true;
    queue_cv.notify_one();
  }
  {
    // Nothing more reaches the old client, even from the running command.
    std::lock_guard<std::mutex> lock(write_mutex_);
    client_fd_ = -1;
  }
  worker.join();
  engine_->reset_connection();
  ::close(fd);
  log("client disconnected");
  client_active_ = false;
}

}  // namespace omni::ippdme
