// Serves a DeviceEmulator on a pseudo-terminal or a TCP port, on its own thread, with faults
// injected on demand (fault_spec.hpp). Used in process by tests and by `omnimeter emulate`.
//
// Over TCP one client is served at a time; a new connection replaces the old one and gets the
// device's banner. The loop wakes at least every 2 ms (to finish awaited motions, release delayed
// replies) and never blocks longer.
#pragma once

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>

#include "drivers/emulators/device_emulator.hpp"
#include "drivers/emulators/fault_spec.hpp"
#include "drivers/transport/pty.hpp"

namespace omni::drivers {

class EmulatorServer {
 public:
  /// Serves `device` on a new pseudo-terminal; endpoint() is the slave path to open.
  static std::unique_ptr<EmulatorServer> on_pty(std::unique_ptr<DeviceEmulator> device,
                                                FaultSpec faults = {});
  /// Serves `device` on TCP `host`:`port` (a numeric IPv4 address; port 0 picks a free one);
  /// endpoint() is "HOST:PORT". DeviceError if the address cannot be bound.
  static std::unique_ptr<EmulatorServer> on_tcp(std::unique_ptr<DeviceEmulator> device,
                                                const std::string& host, int port,
                                                FaultSpec faults = {});
  ~EmulatorServer();
  EmulatorServer(const EmulatorServer&) = delete;
  EmulatorServer& operator=(const EmulatorServer&) = delete;

  /// The pty slave path or "HOST:PORT".
  const std::string& endpoint() const { return endpoint_; }
  /// The bound TCP port (0 for a pty).
  int port() const { return port_; }
  /// Replaces the active faults (an empty spec clears them; a stuck axis is released).
  void set_faults(const FaultSpec& faults);
  /// The emulated stage (thread-safe itself), e.g. to read the ground truth.
  SimStage& stage() { return device_->stage(); }
  /// TCP connections accepted so far.
  int connections() const { return connections_.load(); }
  /// Stops the thread and closes everything (also done by the destructor).
  void stop();

 private:
  EmulatorServer(std::unique_ptr<DeviceEmulator> device, FaultSpec faults);
  void start();
  void run();
  void submit(std::string bytes, TimePoint now);
  void flush_due(TimePoint now);
  void drop_link(TimePoint now);
  void write_all(const std::string& bytes);
  int data_fd() const;
  void apply_faults_locked(const FaultSpec& faults);

  std::unique_ptr<DeviceEmulator> device_;
  std::unique_ptr<PseudoTerminal> pty_;
  int listen_fd_ = -1;
  int client_fd_ = -1;
  std::string endpoint_;
  int port_ = 0;

  std::mutex mutex_;  ///< guards faults_, rng_, the queue and the device
  FaultSpec faults_;
  std::mt19937_64 rng_;
  TimePoint faults_since_{};
  bool limit_sent_ = false;
  int chunks_ = 0;
  TimePoint outage_until_{};
  struct Pending {
    TimePoint due;
    std::string bytes;
  };
  std::deque<Pending> queue_;

  std::atomic<bool> stop_{false};
  std::atomic<int> connections_{0};
  std::thread thread_;
};

}  // namespace omni::drivers
