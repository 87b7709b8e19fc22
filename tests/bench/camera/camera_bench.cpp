// bench_camera: the GenICam camera path over loopback (docs/drivers.md "Measured figures").
//
//   gige_receive_*          30 s (--quick: 5 s) from Aravis's GigE Vision simulator
//                           (arv-fake-gv-camera-0.8) set to 2592x1944 Mono8 at 40 frames/s,
//                           through GenicamCameraSource: frames delivered per second, frames lost,
//                           this process's CPU (user + system) over wall time, and what the
//                           simulator sent (its frame ids): the reception capacity, or the
//                           simulator's if it cannot send that fast. The same 10 s from a sender
//                           that only copies a stored frame (our GigE camera emulator in a child
//                           process), so the receiver is measured beyond the simulator's pace.
//   rig_emulator_*          the rig emulator (in process) asked for 30 frames/s of 2592x1944:
//                           what it delivers with rendering, and its time per frame, beside
//                           core/sim rendering the whole frame (rig_full_render_ms_median) and
//                           the ratio of the two (rig_full_render_over_fill).
//   exposure_to_point_ms    `omnimeter emulate rig` + the C host capi_rig_host tracking the static
//                           target: from each point's mid-exposure time to the C ABI's tracking
//                           callback delivering it (median, p95); the camera's part of it is
//                           rig_emulator_exposure_to_frame_ms_median (mid-exposure to the frame
//                           received, in 2.).
//   rail_*                  the T2 rail at 100 mm/s followed over GigE + PTU-TCP (`omnimeter
//                           emulate rig --trajectory`, the session share/sessions/gige-rig-
//                           emulator.json), every point judged against the emulator's truth of
//                           its frame, beside the in-process simulation (share/sessions/sim-
//                           paper-2024.json with the same trajectory) in the same run, and
//                           beside it again with the stage reading in the emulated PTU's steps
//                           (rail_in_process_ptu_steps_*: the rig's encoders at the PTU's
//                           23.14" resolution instead of 0.001 deg), so what the protocols cost
//                           is told from what the PTU's coarser steps cost.
// Needs the loopback lock that every GigE Vision test takes.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "core/sim/render.hpp"
#include "core/sim/rig.hpp"
#include "drivers/camera/genicam_camera_source.hpp"
#include "drivers/emulators/gige_camera_emulator.hpp"
#include "drivers/emulators/rig_emulator.hpp"
#include "plugin/session/rig_instrument.hpp"
#include "plugin/session/session.hpp"
#include "plugin/session/session_config.hpp"
#include "plugin/tracking/trajectory.hpp"
#include "tests/bench/bench_main.hpp"
#include "tests/drivers/camera/fake_gv_camera.hpp"

using namespace omni;
using namespace omni::drivers;
using namespace std::chrono_literals;
using Seconds = std::chrono::duration<double>;

namespace {

// A file below share/ (OMNI_SHARE_DIR, else the source tree's: sim::default_share_dir).
std::string share(const std::string& rel) { return sim::default_share_dir() + "/" + rel; }

double cpu_seconds() {
  rusage r{};
  getrusage(RUSAGE_SELF, &r);
  return r.ru_utime.tv_sec + r.ru_utime.tv_usec * 1e-6 + r.ru_stime.tv_sec +
         r.ru_stime.tv_usec * 1e-6;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

// A child process with its standard output on a pipe (the first lines are read).
struct Child {
  pid_t pid = -1;
  FILE* out = nullptr;
  explicit Child(std::vector<std::string> argv) {
    int fds[2];
    if (pipe(fds) != 0) throw Error("pipe failed");
    pid = fork();
    if (pid == 0) {
      dup2(fds[1], STDOUT_FILENO);
      close(fds[0]);
      std::vector<char*> c;
      for (std::string& a : argv) c.push_back(a.data());
      c.push_back(nullptr);
      execv(c[0], c.data());
      _exit(127);
    }
    close(fds[1]);
    out = fdopen(fds[0], "r");
  }
  std::string line() {
    char buf[512];
    if (!fgets(buf, sizeof buf, out)) throw Error("the child process printed nothing");
    std::string s(buf);
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    return s;
  }
  ~Child() {
    if (pid > 0) {
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
    }
    if (out) fclose(out);
  }
};

struct Reception {
  double fps = 0, cpu_percent = 0, device_fps = 0;
  std::uint64_t delivered = 0, lost = 0;
  double to_consumer_ms_median = 0;  ///< mid-exposure to the frame in grab's caller's hands
};

// Frames from `camera` for `seconds` after a 1 s warm-up.
Reception receive(GenicamCameraSource& camera, double seconds) {
  const auto warm = SteadyClock::now() + 1s;
  while (SteadyClock::now() < warm) camera.grab(deadline_in(3s));
  const GenicamStatistics s0 = camera.statistics();
  const double c0 = cpu_seconds();
  const TimePoint t0 = SteadyClock::now();
  std::uint64_t first_id = 0, last_id = 0;
  std::vector<double> to_consumer_ms;
  while (Seconds(SteadyClock::now() - t0).count() < seconds) {
    const auto f = camera.grab(deadline_in(3s));
    to_consumer_ms.push_back(Seconds(SteadyClock::now() - f->stamp).count() * 1e3);
    if (!first_id) first_id = f->index;
    last_id = f->index;
  }
  const double wall = Seconds(SteadyClock::now() - t0).count();
  const GenicamStatistics s1 = camera.statistics();
  Reception r;
  r.delivered = s1.delivered - s0.delivered;
  r.lost = s1.lost() - s0.lost();
  r.fps = static_cast<double>(r.delivered) / wall;
  r.cpu_percent = 100.0 * (cpu_seconds() - c0) / wall;
  r.device_fps = static_cast<double>(last_id - first_id + 1) / wall;  // ids the device sent
  r.to_consumer_ms_median = percentile(to_consumer_ms, 0.5);
  return r;
}

// The reception's settings; the frame rate is added per run. 32 KB packets: loopback's MTU is
// 64 KB, and at 8 KB the simulator's per-packet sends held it to 23-29 frames/s (a real GigE
// link carries at most 9000-byte jumbo frames).
const char* kFullFrame =
    "&width=2592&height=1944&pixel_format=Mono8&trigger=free_run"
    "&packet_size=32768&timestamp=exposure_start&clock=host&timeout_ms=3000";
constexpr int kRequestedFps = 30;  // what the goals are stated at
// Aravis's simulator is asked for more than that, so the figure is the reception's capacity (or
// the simulator's pace, which its frame ids show), not the rate asked.
constexpr int kSimulatorRequestedFps = 40;

std::string at_rate(int fps) {
  return std::string(kFullFrame) + "&frame_rate_hz=" + std::to_string(fps);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The session file with absolute paths, `stage` and (optionally) a simulated trajectory.
std::string write_session(const std::string& name, const std::string& stage,
                          const std::string& trajectory) {
  const std::string dir = share("sessions/");
  nlohmann::json j = nlohmann::json::parse(read_text(dir + name));
  for (const char* key : {"rig", "calibration", "target", "camera_model"}) {
    if (j.contains(key)) j[key] = dir + j[key].get<std::string>();
  }
  if (!stage.empty()) j["stage"] = stage;
  if (!trajectory.empty()) j["sim_trajectory"] = trajectory;
  const std::string path = "/tmp/omnimeter-bench-camera-" + std::to_string(getpid()) + "-" + name;
  io::write_file_atomic(path, j.dump(2));
  return path;
}

// The reference rig with its encoders reading in the emulated PTU's steps (its other files named
// by absolute path, so the copy can live in /tmp).
std::string write_rig_in_ptu_steps() {
  const std::string dir = share("rigs/");
  nlohmann::json j = nlohmann::json::parse(read_text(dir + "paper-2024.json"));
  const double step_deg = RigEmulatorOptions{}.ptu_step_arcsec / 3600.0;
  for (const char* encoder : {"encoder1", "encoder2"}) {
    j["stage"][encoder]["resolution_deg"] = step_deg;
  }
  std::function<void(nlohmann::json&)> absolute = [&](nlohmann::json& v) {
    if (v.is_object()) {
      for (auto it = v.begin(); it != v.end(); ++it) {
        if (it.key() == "file" && it->is_string() && it->get<std::string>().front() != '/') {
          *it = dir + it->get<std::string>();
        } else {
          absolute(*it);
        }
      }
    } else if (v.is_array()) {
      for (nlohmann::json& e : v) absolute(e);
    }
  };
  absolute(j);
  const std::string path =
      "/tmp/omnimeter-bench-camera-" + std::to_string(getpid()) + "-rig-ptu-steps.json";
  io::write_file_atomic(path, j.dump(2));
  return path;
}

std::map<std::uint64_t, Eigen::Vector3d> read_truth(const std::string& path) {
  std::map<std::uint64_t, Eigen::Vector3d> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string f[5];
    for (std::string& x : f) std::getline(s, x, ',');
    if (f[2].empty()) continue;
    out[std::stoull(f[0])] =
        Eigen::Vector3d(std::stod(f[2]), std::stod(f[3]), std::stod(f[4])) * 1e-3;
  }
  return out;
}

struct RailRun {
  int frames = 0, lock_lost = 0, points = 0;
  double mean_err_mm = 0, max_err_mm = 0, fps = 0;
  double loop_ms_mean = 0;  ///< the tracker's vision + control per frame
};

// Aims at the rail's start, tracks for `seconds`, scores each point with `truth_of`.
template <class TruthOf>
RailRun track_rail(Session& session, double seconds, TruthOf truth_of) {
  const tracking::Trajectory rail =
      tracking::Trajectory::load(share("trajectories/t2-rail-100mms.json"));
  session.aim(rail.centre_at(0.0));
  std::mutex m;
  std::vector<MeasuredPoint> points;
  session.track_start([&](const FramedPoint& p) {
    std::lock_guard<std::mutex> lock(m);
    points.push_back(p.in_ref);
  });
  std::this_thread::sleep_for(Seconds(seconds));
  session.track_stop();
  const InstrumentStatus st = session.status();
  RailRun r;
  r.frames = st.track.frames;
  r.lock_lost = st.track.lock_lost_frames;
  r.fps = st.track.elapsed_s > 0 ? st.track.frames / st.track.elapsed_s : 0;
  r.loop_ms_mean = st.track.frames > 0 ? st.track.loop_s_total / st.track.frames * 1e3 : 0;
  double sum = 0;
  for (const MeasuredPoint& p : points) {
    const std::optional<Eigen::Vector3d> t = truth_of(p);
    if (!t) continue;
    const double e = (p.p_in_ref - *t).norm() * 1e3;
    sum += e;
    r.max_err_mm = std::max(r.max_err_mm, e);
    ++r.points;
  }
  r.mean_err_mm = r.points ? sum / r.points : 0;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const bench::Args args = bench::parse_args("bench_camera", argc, argv);
  const double receive_s = args.quick ? 5 : 30, rail_s = args.quick ? 6 : 12;
  test::LoopbackLock lock;
  if (!lock.acquire(std::chrono::seconds(600))) {
    std::fprintf(stderr, "bench_camera: the GigE loopback lock is held by another process\n");
    return 1;
  }
  nlohmann::json report;
  try {
    report["net_core_rmem_max"] = test::ensure_receive_buffer(8L << 20);
    {  // 1. From Aravis's simulator.
      test::FakeGvCamera fake("OMNIBENCH");
      if (!fake.start()) throw Error(fake.why());
      GenicamCameraSource camera(
          parse_genicam_uri("genicam://?serial=OMNIBENCH" + at_rate(kSimulatorRequestedFps)),
          deadline_in(10s));
      const Reception r = receive(camera, receive_s);
      report["gige_receive_fps_2592x1944_mono8"] = r.fps;
      report["lost_frames"] = r.lost;
      report["receive_cpu_percent"] = r.cpu_percent;
      report["gige_simulator_sent_fps"] = r.device_fps;
      report["gige_receive_seconds"] = receive_s;
      report["gige_requested_fps"] = kSimulatorRequestedFps;
    }
    {  // The same from a sender that only copies a stored frame (a child process).
      const pid_t child = fork();
      if (child == 0) {
        std::vector<std::uint8_t> frame(2592 * 1944);
        for (std::size_t i = 0; i < frame.size(); ++i) frame[i] = static_cast<std::uint8_t>(i * 7);
        GigeCameraEmulatorOptions o;
        o.serial = "OMNIFAST";
        GigeCameraEmulator camera(o, [&](const GigeFrameRequest&, std::uint8_t* data,
                                         std::size_t size) {
          std::memcpy(data, frame.data(), std::min(size, frame.size()));
          return static_cast<std::int64_t>(std::llround(unix_seconds(SteadyClock::now()) * 1e9));
        });
        pause();
        _exit(0);
      }
      std::this_thread::sleep_for(1500ms);
      {
        GenicamCameraSource camera(
            parse_genicam_uri("genicam://?serial=OMNIFAST" + at_rate(kRequestedFps)),
            deadline_in(10s));
        const Reception r = receive(camera, args.quick ? 5 : 10);
        report["gige_receive_fps_fast_sender"] = r.fps;
        report["lost_frames_fast_sender"] = r.lost;
        report["receive_cpu_percent_fast_sender"] = r.cpu_percent;
        report["fast_sender_sent_fps"] = r.device_fps;
        report["gige_receive_fast_sender_over_simulator"] =
            report["gige_receive_fps_2592x1944_mono8"].get<double>() > 0
                ? r.fps / report["gige_receive_fps_2592x1944_mono8"].get<double>()
                : 0.0;
      }
      kill(child, SIGTERM);
      waitpid(child, nullptr, 0);
    }
    {  // core/sim's renderer on the whole frame, what the emulator would spend without windows.
      const sim::Rig rig = sim::load_rig(share("rigs/paper-2024.json"));
      const Rigid3d cam_from_target = rig.stage.ref_from_cam(0, 0).inverse() *
                                      rig.static_target(rig.link_target).ref_from_target;
      std::vector<double> ms;
      for (int k = 0; k < 5; ++k) {
        const TimePoint t0 = SteadyClock::now();
        const vpImage<unsigned char> image =
            sim::render(rig.main.intrinsics, rig.main.width_px, rig.main.height_px,
                        {sim::PlanarObject{cam_from_target, rig.target}}, rig.formation, k);
        ms.push_back(Seconds(SteadyClock::now() - t0).count() * 1e3);
      }
      report["rig_full_render_ms_median"] = percentile(ms, 0.5);
    }
    {  // 2. The rig emulator with rendering, in process.
      RigEmulatorOptions o;
      o.rig_file = share("rigs/paper-2024.json");
      o.camera.serial = "OMNIRIGB";
      RigEmulator emulator(o);
      GenicamCameraSource camera(
          parse_genicam_uri("genicam://?serial=OMNIRIGB&exposure_us=1000" + at_rate(kRequestedFps)),
          deadline_in(10s));
      const Reception r = receive(camera, args.quick ? 5 : 10);
      const RigEmulator::Stats s = emulator.stats();
      report["rig_emulator_fps"] = r.fps;
      report["rig_emulator_requested_fps"] = kRequestedFps;
      report["rig_emulator_reused_frames"] = s.reused_frames;
      report["rig_emulator_frames"] = s.frames;
      report["rig_emulator_fill_ms_mean"] = s.fill_s_mean * 1e3;
      report["rig_emulator_fill_ms_max"] = s.fill_s_max * 1e3;
      report["rig_emulator_fps_over_requested"] = r.fps / kRequestedFps;
      // What of exposure_to_point is the camera's: from mid-exposure to the received frame
      // (half the exposure, the emulator's fill, the transfer), no vision.
      report["rig_emulator_exposure_to_frame_ms_median"] = r.to_consumer_ms_median;
      report["rig_full_render_over_fill"] =
          s.fill_s_mean > 0
              ? report["rig_full_render_ms_median"].get<double>() / (s.fill_s_mean * 1e3)
              : 0.0;
    }
    {  // 3. Exposure to point through the C ABI (two processes, as a host would have it).
      Child emulator({OMNI_CLI_PATH, "emulate", "rig", "--rig", share("rigs/paper-2024.json"),
                      "--ptu-tcp", "127.0.0.1:0", "--gige", "127.0.0.1"});
      const std::string ptu = emulator.line();
      emulator.line();
      const std::string session = write_session("gige-rig-emulator.json", ptu, "");
      Child host({OMNI_HOST_PATH, session, "--track", args.quick ? "4" : "8"});
      std::vector<double> latency_ms;
      char buf[1024];
      while (fgets(buf, sizeof buf, host.out)) {
        double delivered = 0, stamp = 0;
        long long id = 0;
        if (std::sscanf(buf, "%lld,%lf,%lf", &id, &stamp, &delivered) == 3) {
          latency_ms.push_back((delivered - stamp) * 1e3);
        }
      }
      report["exposure_to_point_ms_median"] = percentile(latency_ms, 0.5);
      report["exposure_to_point_ms_p95"] = percentile(latency_ms, 0.95);
      report["exposure_to_point_points"] = latency_ms.size();
    }
    {  // 4. The T2 rail over GigE + PTU-TCP, and in process, side by side.
      const std::string truth =
          "/tmp/omnimeter-bench-camera-" + std::to_string(getpid()) + "-truth.csv";
      Child emulator({OMNI_CLI_PATH, "emulate", "rig", "--rig", share("rigs/paper-2024.json"),
                      "--ptu-tcp", "127.0.0.1:0", "--gige", "127.0.0.1", "--trajectory",
                      share("trajectories/t2-rail-100mms.json"), "--truth", truth});
      const std::string ptu = emulator.line();
      emulator.line();
      const std::string path = write_session("gige-rig-emulator.json", ptu, "");
      SessionConfig config = load_session_config(path);
      Session gige(config, make_instrument(config));
      std::optional<std::map<std::uint64_t, Eigen::Vector3d>> truths;  // read once, after the run
      const RailRun over_gige = track_rail(gige, rail_s, [&](const MeasuredPoint& p) {
        if (!truths) truths = read_truth(truth);
        const auto it = truths->find((static_cast<std::uint64_t>(p.frame_id) - 1) % 65535 + 1);
        return it == truths->end() ? std::optional<Eigen::Vector3d>() : std::optional(it->second);
      });
      const std::string sim_path =
          write_session("sim-paper-2024.json", "", share("trajectories/t2-rail-100mms.json"));
      SessionConfig sim_config = load_session_config(sim_path);
      Session sim(sim_config, make_instrument(sim_config));
      const RailRun in_process = track_rail(sim, rail_s, [&](const MeasuredPoint& p) {
        return std::optional(rig_truth_at(sim.instrument(), p.time_s));
      });
      const std::string rig_in_steps = write_rig_in_ptu_steps();
      nlohmann::json steps_session = nlohmann::json::parse(read_text(sim_path));
      steps_session["rig"] = rig_in_steps;
      const std::string steps_path = sim_path + "-ptu-steps.json";
      io::write_file_atomic(steps_path, steps_session.dump(2));
      SessionConfig steps_config = load_session_config(steps_path);
      Session in_steps(steps_config, make_instrument(steps_config));
      const RailRun in_process_steps = track_rail(in_steps, rail_s, [&](const MeasuredPoint& p) {
        return std::optional(rig_truth_at(in_steps.instrument(), p.time_s));
      });
      report["rail_in_process_ptu_steps_lock_lost_frames"] = in_process_steps.lock_lost;
      report["rail_in_process_ptu_steps_mean_err_mm"] = in_process_steps.mean_err_mm;
      report["rail_in_process_ptu_steps_max_err_mm"] = in_process_steps.max_err_mm;
      report["rail_gige_over_in_process_ptu_steps"] =
          in_process_steps.mean_err_mm > 0 ? over_gige.mean_err_mm / in_process_steps.mean_err_mm
                                           : 0.0;
      std::remove(rig_in_steps.c_str());
      std::remove(steps_path.c_str());
      report["rail_seconds"] = rail_s;
      report["rail_gige_lock_lost_frames"] = over_gige.lock_lost;
      report["rail_gige_frames"] = over_gige.frames;
      report["rail_gige_points"] = over_gige.points;
      report["rail_gige_fps"] = over_gige.fps;
      report["rail_gige_loop_ms_mean"] = over_gige.loop_ms_mean;
      report["rail_gige_mean_err_mm"] = over_gige.mean_err_mm;
      report["rail_gige_max_err_mm"] = over_gige.max_err_mm;
      report["rail_in_process_lock_lost_frames"] = in_process.lock_lost;
      report["rail_in_process_fps"] = in_process.fps;
      report["rail_in_process_loop_ms_mean"] = in_process.loop_ms_mean;
      report["rail_in_process_mean_err_mm"] = in_process.mean_err_mm;
      report["rail_in_process_max_err_mm"] = in_process.max_err_mm;
      report["rail_gige_over_in_process"] =
          in_process.mean_err_mm > 0 ? over_gige.mean_err_mm / in_process.mean_err_mm : 0.0;
      std::remove(truth.c_str());
      std::remove(path.c_str());
      std::remove(sim_path.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_camera: %s\n", e.what());
    return 1;
  }
  return bench::emit("bench_camera", report, args.out_path);
}
