// The I++ DME TCP server on raw loopback sockets: scripted sessions, one client at a time, bad
// and overlong lines, clients that vanish mid-line or mid-command. Every read has a deadline.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <optional>
#include <thread>

#include "plugin/ippdme/tcp_server.hpp"

using namespace omni::ippdme;
using namespace std::chrono_literals;
using Lines = std::vector<std::string>;

namespace {

class Client {
 public:
  explicit Client(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    REQUIRE(fd_ >= 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    REQUIRE(::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  }
  ~Client() { close(); }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  void send_raw(const std::string& bytes) {
    REQUIRE(::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL) ==
            static_cast<ssize_t>(bytes.size()));
  }
  void send(const std::string& line) { send_raw(line + "\r\n"); }
  /// One CR LF line, or nullopt at the deadline or on EOF.
  std::optional<std::string> read_line(std::chrono::milliseconds timeout = 2000ms) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      const std::size_t end = buffer_.find("\r\n");
      if (end != std::string::npos) {
        std::string line = buffer_.substr(0, end);
        buffer_.erase(0, end + 2);
        return line;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return std::nullopt;
      char chunk[4096];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n <= 0) return std::nullopt;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  /// Sends a command and reads its responses up to its "%" (or only E0000 lines for a line
  /// the server could not tag).
  Lines transact(const std::string& line) {
    send(line);
    Lines got;
    const std::string done = line.substr(0, 5) + " %";
    while (auto l = read_line()) {
      got.push_back(*l);
      if (*l == done) break;
    }
    return got;
  }
  bool closed_by_peer(std::chrono::milliseconds timeout = 2000ms) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
    char c;
    return ::recv(fd_, &c, 1, 0) == 0;
  }

 private:
  int fd_ = -1;
  std::string buffer_;
};

struct Fixture {
  Fixture() {
    const char* src = std::getenv("OMNI_SOURCE_DIR");
    REQUIRE(src != nullptr);
    session = omni::open_session(std::string(src) + "/tests/plugin/data/fake-session.json");
    ServerOptions o;
    o.port = 0;
    o.poll_interval = 10ms;
    o.log = [this](const std::string& l) {
      std::lock_guard<std::mutex> lock(log_mutex);
      log.push_back(l);
    };
    server = std::make_unique<TcpServer>(*session, o);
    server->start();
  }
  ~Fixture() { server->stop(); }
  void wait_idle() {
    const auto deadline = std::chrono::steady_clock::now() + 3s;
    while (server->client_connected() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(5ms);
    }
    REQUIRE_FALSE(server->client_connected());
  }
  bool logged(const std::string& what) {
    std::lock_guard<std::mutex> lock(log_mutex);
    for (const auto& l : log) {
      if (l.find(what) != std::string::npos) return true;
    }
    return false;
  }
  std::unique_ptr<omni::Session> session;
  std::unique_ptr<TcpServer> server;
  std::mutex log_mutex;
  Lines log;
};

}  // namespace

TEST_CASE("server: options and listen addresses") {
  ServerOptions o;
  CHECK(o.host == "127.0.0.1");  // loopback unless asked
  CHECK(o.port == 1294);
  parse_listen_address("0.0.0.0:4000", o);
  CHECK(o.host == "0.0.0.0");
  CHECK(o.port == 4000);
  CHECK_THROWS_AS(parse_listen_address("localhost", o), omni::InvalidArgument);
  CHECK_THROWS_AS(parse_listen_address("host.example:1294", o), omni::InvalidArgument);
  CHECK_THROWS_AS(parse_listen_address("127.0.0.1:99999", o), omni::InvalidArgument);
  CHECK_THROWS_AS(parse_listen_address("127.0.0.1:12a", o), omni::InvalidArgument);
}

TEST_CASE("server: a scripted session over a socket") {
  Fixture f;
  Client c(f.server->port());
  CHECK(c.transact("00001 StartSession()") == Lines{"00001 &", "00001 %"});
  CHECK(c.transact("00002 Home()") == Lines{"00002 &", "00002 %"});
  CHECK(c.transact("00003 Get(X(), Y(), Z())") ==
        Lines{"00003 &", "00003 # X(0), Y(0), Z(2000)", "00003 %"});
  const Lines m = c.transact("00004 PtMeas(X(100), Y(-50), Z(2000))");
  REQUIRE(m.size() == 3);
  CHECK(m[1].rfind("00004 # X(", 0) == 0);
  // A fast-queue query between normal transactions.
  CHECK(c.transact("E0005 GetErrStatusE()") == Lines{"E0005 &", "E0005 # ErrStatus(0)", "E0005 %"});
  // Lines split across packets are reassembled.
  c.send_raw("00006 IsHo");
  std::this_thread::sleep_for(20ms);
  c.send_raw("med()\r\n");
  CHECK(c.read_line() == "00006 &");
  CHECK(c.read_line() == "00006 # IsHomed(1)");
  CHECK(c.read_line() == "00006 %");
  CHECK(c.transact("09999 EndSession()") == Lines{"09999 &", "09999 %"});
}

TEST_CASE("server: pipelined commands keep their order") {
  Fixture f;
  Client c(f.server->port());
  c.send_raw("00001 StartSession()\r\n00002 Home()\r\n00003 GoTo(X(100))\r\n00004 Get(X())\r\n");
  Lines got;
  while (auto l = c.read_line()) {
    got.push_back(*l);
    if (*l == "00004 %") break;
  }
  // Acks come as soon as a line is read (overlapped transactions, §6.2.3); everything else
  // keeps the order of the transactions.
  Lines rest;
  for (const std::string& l : got) {
    if (l.back() != '&') rest.push_back(l);
  }
  CHECK(rest == Lines{"00001 %", "00002 %", "00003 %", "00004 # X(100)", "00004 %"});
  for (const char* tag : {"00001", "00002", "00003", "00004"}) {
    const auto ack = std::find(got.begin(), got.end(), std::string(tag) + " &");
    const auto done = std::find(got.begin(), got.end(), std::string(tag) + " %");
    CHECK(ack < done);
  }
}

TEST_CASE("server: one client at a time; a second one is refused clearly") {
  Fixture f;
  Client a(f.server->port());
  CHECK(a.transact("00001 StartSession()") == Lines{"00001 &", "00001 %"});
  Client b(f.server->port());
  CHECK(b.read_line() ==
        R"(E0000 ! Error(3, 8001, "Connect", "Server busy: another client is connected"))");
  CHECK(b.closed_by_peer());
  // The first client is undisturbed.
  CHECK(a.transact("00002 IsHomed()") == Lines{"00002 &", "00002 # IsHomed(0)", "00002 %"});
  a.close();
  f.wait_idle();
  Client c(f.server->port());
  CHECK(c.transact("00001 StartSession()") == Lines{"00001 &", "00001 %"});
}

TEST_CASE("server: malformed, overlong and illegal lines; the server keeps serving") {
  Fixture f;
  Client c(f.server->port());
  CHECK(c.transact("00001 StartSession()") == Lines{"00001 &", "00001 %"});
  c.send("garbage");
  CHECK(c.read_line() == R"(E0000 ! Error(2, 0001, "ReadTag", "Illegal tag"))");
  CHECK(c.transact("00002 ClearAllErrors()") == Lines{"00002 &", "00002 %"});
  c.send_raw("00003 IsHomed()\n");  // LF without CR: part of the line, an illegal character
  c.send("");                       // ...whose line ends here
  CHECK(c.read_line() == "00003 &");
  CHECK(c.read_line() == R"(00003 ! Error(3, 0007, "ParseLine", "Illegal character"))");
  CHECK(c.read_line() == "00003 %");
  CHECK(c.transact("00004 ClearAllErrors()") == Lines{"00004 &", "00004 %"});
  // 70 000 characters, in pieces: discarded up to its CR LF with one protocol error.
  const std::string big(70000, 'A');
  c.send_raw("00005 " + big.substr(0, 40000));
  std::this_thread::sleep_for(20ms);
  c.send_raw(big.substr(40000) + "\r\n");
  CHECK(c.read_line() == R"(E0000 ! Error(3, 0008, "ReadLine", "Protocol error"))");
  CHECK(c.transact("00006 ClearAllErrors()") == Lines{"00006 &", "00006 %"});
  // An overlong line that arrives whole.
  c.send("00007 " + big);
  CHECK(c.read_line() == R"(E0000 ! Error(3, 0008, "ReadLine", "Protocol error"))");
  CHECK(c.transact("00008 ClearAllErrors()") == Lines{"00008 &", "00008 %"});
  CHECK(c.transact("00009 Home()") == Lines{"00009 &", "00009 %"});
}

TEST_CASE("server: a client that disconnects mid-line or mid-command") {
  Fixture f;
  {
    Client c(f.server->port());
    CHECK(c.transact("00001 StartSession()") == Lines{"00001 &", "00001 %"});
    c.send_raw("00002 GoTo(X(1");
    c.close();
  }
  f.wait_idle();
  CHECK(f.logged("mid-line"));
  {
    // Its session ended with it: the next client starts a new one without "Protocol error".
    Client c(f.server->port());
    CHECK(c.transact("00001 StartSession()") == Lines{"00001 &", "00001 %"});
    c.send_raw("00002 Home()\r\n00003 PtMeas(X(100), Y(-50), Z(2000))\r\n00004 Get(X())\r\n");
    c.close();  // without reading a byte
  }
  f.wait_idle();
  Client c(f.server->port());
  CHECK(c.transact("00001 StartSession()") == Lines{"00001 &", "00001 %"});
  CHECK(c.transact("E0002 GetErrStatusE()") == Lines{"E0002 &", "E0002 # ErrStatus(0)", "E0002 %"});
}

TEST_CASE("server: stop() returns promptly with a client connected") {
  Fixture f;
  Client c(f.server->port());
  CHECK(c.transact("00001 StartSession()") == Lines{"00001 &", "00001 %"});
  const auto t0 = std::chrono::steady_clock::now();
  f.server->stop();
  CHECK(std::chrono::steady_clock::now() - t0 < 1s);
  CHECK(c.closed_by_peer());
}
