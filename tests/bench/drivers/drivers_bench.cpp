// Driver benchmark: query/response round trips over a pty (median) for PTU and Pelco-D, and PTU
// moves per second against the emulator. Prints JSON with stable keys and writes it to --out FILE.
// It measures; it asserts nothing about times. Run: bench_drivers --out build/bench/drivers.json
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "drivers/devices/pelco_stage.hpp"
#include "drivers/devices/ptu_stage.hpp"
#include "drivers/emulators/emulator_server.hpp"
#include "drivers/emulators/pelco_emulator.hpp"
#include "drivers/emulators/ptu_emulator.hpp"
#include "drivers/transport/serial_transport.hpp"
#include "drivers/transport/tcp_transport.hpp"
#include "tests/bench/bench_main.hpp"

using namespace omni::drivers;
using namespace std::chrono_literals;

namespace {

double ms_since(TimePoint t0) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

template <typename F>
std::vector<double> time_each(int n, F f) {
  std::vector<double> ms;
  for (int i = 0; i < n; ++i) {
    const TimePoint t0 = SteadyClock::now();
    f();
    ms.push_back(ms_since(t0));
  }
  return ms;
}

}  // namespace

int main(int argc, char** argv) {
  const omni::bench::Args args = omni::bench::parse_args("bench_drivers", argc, argv);
  const int queries = args.quick ? 50 : 400;
  const int moves = args.quick ? 10 : 40;
  try {
    nlohmann::json result;
    {
      auto server = EmulatorServer::on_pty(std::make_unique<PtuEmulator>());
      PtuStage ptu(std::make_unique<SerialTransport>(server->endpoint(), 9600), {},
                   deadline_in(2s));
      const auto ms =
          time_each(queries, [&] { ptu.command(ptu::Op::kPP, std::nullopt, deadline_in(1s)); });
      result["ptu_roundtrip_ms"] = median(ms);
      result["ptu_roundtrip_p95_ms"] = [&] {
        auto v = ms;
        std::sort(v.begin(), v.end());
        return v[static_cast<std::size_t>(0.95 * (v.size() - 1))];
      }();
      // Moves: alternate between two pan targets 0.01 rad apart at the unit's top speed and
      // acceleration; each move is commanded, polled until arrived (PP/TP/PD/TD) and complete.
      const double step = ptu::radians_from_steps(1, ptu.arcsec_per_step(Axis::kPan));
      ptu.set_speed(Axis::kPan, 6000 * step, deadline_in(1s));
      ptu.set_acceleration(Axis::kPan, 40000 * step, deadline_in(1s));
      const double move_rad = 0.01;
      const TimePoint t0 = SteadyClock::now();
      for (int i = 0; i < moves; ++i) {
        ptu.move_to(i % 2 ? 0.0 : move_rad, 0.0, deadline_in(5s));
      }
      result["ptu_moves_per_s"] = moves / (ms_since(t0) / 1000.0);
      result["ptu_move_size_deg"] = move_rad * 180 / M_PI;
    }
    {
      auto server = EmulatorServer::on_tcp(std::make_unique<PtuEmulator>(), "127.0.0.1", 0);
      PtuStageOptions options;
      options.expect_banner = true;
      PtuStage ptu(std::make_unique<TcpTransport>("127.0.0.1", server->port(), deadline_in(2s)),
                   options, deadline_in(2s));
      result["ptu_tcp_roundtrip_ms"] = median(
          time_each(queries, [&] { ptu.command(ptu::Op::kPP, std::nullopt, deadline_in(1s)); }));
    }
    {
      auto server = EmulatorServer::on_pty(std::make_unique<PelcoEmulator>());
      PelcoStage pelco(std::make_unique<SerialTransport>(server->endpoint(), 2400), {},
                       deadline_in(2s));
      result["pelco_roundtrip_ms"] =
          median(time_each(queries, [&] { pelco.query(Axis::kPan, deadline_in(1s)); }));
    }
    result["queries"] = queries;
    result["moves"] = moves;
    result["note"] = "pty/loopback to the in-process emulator; baud rates do not limit a pty";
    return omni::bench::emit("bench_drivers", result, args.out_path);
  } catch (const std::exception& e) {
    std::cerr << "bench_drivers: " << e.what() << "\n";
    return 1;
  }
}
