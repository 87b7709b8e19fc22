// Shared by the driver tests: an emulator served on a pty or on loopback TCP, and a transport to
// it.
#pragma once

#include <memory>
#include <string>

#include "drivers/emulators/emulator_server.hpp"
#include "drivers/emulators/pelco_emulator.hpp"
#include "drivers/emulators/ptu_emulator.hpp"
#include "drivers/transport/serial_transport.hpp"
#include "drivers/transport/tcp_transport.hpp"
#include "tests/drivers/stage_options.hpp"

namespace omni::drivers::testing {

enum class Link { kPty, kTcp };

inline const char* link_name(Link l) { return l == Link::kPty ? "pty" : "tcp"; }

inline std::unique_ptr<EmulatorServer> serve(std::unique_ptr<DeviceEmulator> device, Link link) {
  if (link == Link::kPty) return EmulatorServer::on_pty(std::move(device));
  return EmulatorServer::on_tcp(std::move(device), "127.0.0.1", 0);
}

inline std::unique_ptr<Transport> connect(const EmulatorServer& server, Link link,
                                          int baud = 9600) {
  if (link == Link::kPty) return std::make_unique<SerialTransport>(server.endpoint(), baud);
  return std::make_unique<TcpTransport>("127.0.0.1", server.port(),
                                        deadline_in(std::chrono::seconds(2)));
}

/// How late past its deadline a call may return on a loaded 2-core machine [s]: the checks assert
/// "returns at its deadline, never hangs", not a real-time bound.
constexpr double kSchedulingSlackS = 0.5;

inline double elapsed_s(TimePoint since) {
  return std::chrono::duration<double>(SteadyClock::now() - since).count();
}

}  // namespace omni::drivers::testing
