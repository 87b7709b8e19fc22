// Transports: the in-process fake, a serial port on a real pty, TCP on loopback; deadlines hold.
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <thread>

#include "core/common/error.hpp"
#include "drivers/transport/fake_transport.hpp"
#include "drivers/transport/pty.hpp"
#include "drivers/transport/serial_transport.hpp"
#include "drivers/transport/tcp_transport.hpp"

using namespace omni::drivers;
using namespace std::chrono_literals;

namespace {
constexpr double kSchedulingSlackS = 0.5;  // see device_fixture.hpp
double elapsed_s(TimePoint since) {
  return std::chrono::duration<double>(SteadyClock::now() - since).count();
}
}  // namespace

TEST_CASE("the fake transport answers through its responder and times out at once", "[transport]") {
  FakeTransport fake([](std::string_view w) { return "got " + std::string(w) + "\n"; });
  fake.write("ping", deadline_in(1s));
  CHECK(fake.read_until('\n', deadline_in(1s)) == "got ping\n");
  fake.inject("abcdef");
  CHECK(fake.read_exact(3, deadline_in(1s)) == "abc");
  CHECK(fake.read_available() == "def");
  CHECK_THROWS_AS(fake.read_until('\n', deadline_in(1s)), omni::TimeoutError);
  fake.set_connected(false);
  CHECK_THROWS_AS(fake.write("x", deadline_in(1s)), omni::DeviceError);
  fake.reconnect(deadline_in(1s));
  CHECK(fake.reconnects() == 1);
  CHECK(fake.written() == "ping");
}

TEST_CASE("a serial transport on a pty reads lines and exact counts, and keeps deadlines",
          "[transport][pty]") {
  PseudoTerminal pty;
  SerialTransport serial(pty.slave_path(), 9600);
  CHECK(serial.describe() == "serial " + pty.slave_path() + " @9600");
  serial.write("hello\r", deadline_in(1s));
  char buf[16];
  ssize_t n = 0;
  const TimePoint until = deadline_in(1s);
  while (n <= 0 && SteadyClock::now() < until) n = ::read(pty.master_fd(), buf, sizeof buf);
  REQUIRE(n == 6);
  CHECK(std::string(buf, 6) == "hello\r");  // raw: no CR→LF translation, no echo
  REQUIRE(::write(pty.master_fd(), "ab\ncd\r\n\x01\x02", 9) == 9);
  CHECK(serial.read_until('\n', deadline_in(1s)) == "ab\n");
  CHECK(serial.read_until('\n', deadline_in(1s)) == "cd\r\n");
  CHECK(serial.read_exact(2, deadline_in(1s)) == "\x01\x02");
  const TimePoint t0 = SteadyClock::now();
  CHECK_THROWS_AS(serial.read_until('\n', t0 + 150ms), omni::TimeoutError);
  CHECK(elapsed_s(t0) >= 0.149);
  CHECK(elapsed_s(t0) < 0.15 + kSchedulingSlackS);
  CHECK_THROWS_AS(SerialTransport(pty.slave_path(), 1234), omni::InvalidArgument);
  CHECK_THROWS_AS(SerialTransport("/nonexistent/tty", 9600), omni::DeviceError);
}

TEST_CASE("a TCP transport connects, reads, and reports a closed peer", "[transport][tcp]") {
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  REQUIRE(::listen(listener, 1) == 0);
  socklen_t len = sizeof addr;
  ::getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len);
  const int port = ntohs(addr.sin_port);
  TcpTransport tcp("127.0.0.1", port, deadline_in(1s));
  const int peer = ::accept(listener, nullptr, nullptr);
  REQUIRE(peer >= 0);
  REQUIRE(::write(peer, "x*\r\n", 4) == 4);
  CHECK(tcp.read_until('\n', deadline_in(1s)) == "x*\r\n");
  tcp.write("PP ", deadline_in(1s));
  char buf[8];
  CHECK(::read(peer, buf, sizeof buf) == 3);
  ::close(peer);
  CHECK_THROWS_AS(tcp.read_until('\n', deadline_in(1s)), omni::DeviceError);
  CHECK_THROWS_AS(tcp.write("PP ", deadline_in(1s)), omni::DeviceError);  // closed now
  // Writing to a peer that has closed is a DeviceError, never a SIGPIPE.
  TcpTransport again("127.0.0.1", port, deadline_in(1s));
  const int peer2 = ::accept(listener, nullptr, nullptr);
  ::close(peer2);
  std::this_thread::sleep_for(20ms);
  CHECK_THROWS_AS(
      [&] {
        for (int i = 0; i < 100; ++i) again.write("PP ", deadline_in(1s));
      }(),
      omni::DeviceError);
  ::close(listener);
  CHECK_THROWS_AS(TcpTransport("127.0.0.1", port, deadline_in(1s)), omni::DeviceError);
  CHECK_THROWS_AS(TcpTransport("127.0.0.1", 70000, deadline_in(1s)), omni::InvalidArgument);
}
