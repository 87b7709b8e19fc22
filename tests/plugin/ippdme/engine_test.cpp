// The I++ DME engine, driven line by line against the scripted fake instrument
// (tests/plugin/data/fake-session.json: target at (100, -50, 2000) mm, σ = 0.03 mm).
#include <unistd.h>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include "plugin/ippdme/engine.hpp"
#include "plugin/session/rig_instrument.hpp"
#include "tests/support/test_files.hpp"

using namespace omni::ippdme;
using Lines = std::vector<std::string>;

namespace {

std::string data_dir() { return omni::test::source_path("tests/plugin/data"); }

struct Harness {
  explicit Harness(const std::string& config = "fake-session.json")
      : session(omni::open_session(data_dir() + "/" + config)),
        engine(*session, [this](const Lines& ls) { out.insert(out.end(), ls.begin(), ls.end()); }) {
  }
  Lines run(const std::string& line) {
    out.clear();
    engine.feed(line);
    return out;
  }
  // Runs a line that must succeed with no data: "& %".
  void ok(const std::string& line) {
    const std::string tag = line.substr(0, 5);
    REQUIRE(run(line) == Lines{tag + " &", tag + " %"});
  }
  std::unique_ptr<omni::Session> session;
  Lines out;
  Engine engine;
};

// The numbers inside NAME(...) of a data line.
std::vector<double> values_of(const std::string& line, const std::string& name) {
  const std::size_t at = line.find(name + "(");
  REQUIRE(at != std::string::npos);
  const std::size_t end = line.find(')', at);
  std::string inner = line.substr(at + name.size() + 1, end - at - name.size() - 1);
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos < inner.size()) {
    std::size_t comma = inner.find(',', pos);
    if (comma == std::string::npos) comma = inner.size();
    v.push_back(std::stod(inner.substr(pos, comma - pos)));
    pos = comma + 1;
  }
  return v;
}

const Eigen::Vector3d kTruthMm(100.0, -50.0, 2000.0);

}  // namespace

TEST_CASE("engine: session rules") {
  Harness h;
  CHECK(h.run("00001 Home()") ==
        Lines{"00001 &", R"(00001 ! Error(3, 0008, "Home", "Protocol error"))", "00001 %"});
  h.ok("00002 EndSession()");  // no session: does nothing, no error
  h.ok("00003 StartSession()");
  CHECK(h.run("00004 StartSession()")[1] ==
        R"(00004 ! Error(3, 0008, "StartSession", "Protocol error"))");
  // Severity 3: only the error-status calls until ClearAllErrors.
  CHECK(h.run("00005 IsHomed()")[1] ==
        R"(00005 ! Error(2, 0514, "IsHomed", "Use ClearAllErrors to continue"))");
  CHECK(h.run("E0006 GetErrStatusE()") == Lines{"E0006 &", "E0006 # ErrStatus(1)", "E0006 %"});
  CHECK(h.run("00007 GetXtdErrStatus()") ==
        Lines{"00007 &", "00007 # IsHomed(0)", "00007 # IsUserEnabled(0)", "00007 %"});
  h.ok("00008 ClearAllErrors()");
  CHECK(h.run("E0009 GetErrStatusE()")[1] == "E0009 # ErrStatus(0)");
  // Several sessions over one connection.
  h.ok("00010 EndSession()");
  h.ok("00011 StartSession()");
  CHECK(h.run("00012 IsHomed()") == Lines{"00012 &", "00012 # IsHomed(0)", "00012 %"});
  h.ok("00013 EndSession()");
}

TEST_CASE("engine: an error before StartSession does not block it (it implies ClearAllErrors)") {
  // §6.3.1.1: StartSession() implicitly executes ClearAllErrors().
  for (const char* bad : {"garbage", "E0001 Home()", "00001 GoTo(X(1) Y(2))", "00001 Frobnicate()",
                          "00001 Home()\x01\x02", "00001 IsHomed()"}) {
    Harness h;
    INFO(bad);
    const Lines first = h.run(bad);
    REQUIRE_FALSE(first.empty());
    CHECK(first[first.size() > 1 ? 1 : 0].find("! Error(") != std::string::npos);
    h.ok("00002 StartSession()");
    CHECK(h.run("E0003 GetErrStatusE()") == Lines{"E0003 &", "E0003 # ErrStatus(0)", "E0003 %"});
    CHECK(h.run("00004 IsHomed()") == Lines{"00004 &", "00004 # IsHomed(0)", "00004 %"});
  }
  // Within a session the rule stands: an error blocks StartSession like any other command.
  Harness h;
  h.ok("00001 StartSession()");
  h.run("garbage");
  CHECK(h.run("00002 IsHomed()")[1] ==
        R"(00002 ! Error(2, 0514, "IsHomed", "Use ClearAllErrors to continue"))");
}

TEST_CASE("engine: each response reaches the sink as one batch") {
  auto session = omni::open_session(data_dir() + "/fake-session.json");
  std::vector<Lines> batches;
  Engine engine(*session, [&](const Lines& ls) { batches.push_back(ls); });
  engine.feed("00001 StartSession()");
  engine.feed("00002 Home()");
  batches.clear();
  engine.feed("00003 GetXtdErrStatus()");
  // The Ack at once, alone; then the data lines and "%" together (one send on the socket).
  CHECK(batches == std::vector<Lines>{
                       {"00003 &"}, {"00003 # IsHomed(1)", "00003 # IsUserEnabled(0)", "00003 %"}});
  batches.clear();
  engine.feed("E0004 GetErrStatusE()");
  CHECK(batches == std::vector<Lines>{{"E0004 &", "E0004 # ErrStatus(0)", "E0004 %"}});
}

TEST_CASE("engine: information calls") {
  Harness h;
  h.ok("00001 StartSession()");
  CHECK(h.run("00002 GetDMEVersion()")[1] == R"(00002 # DMEVersion("1.4.3"))");
  CHECK(h.run("00003 GetMachineClass()")[1] == "00003 # GetMachineClass(CartCMM)");
  CHECK(h.run("00004 GetErrorInfo(1006)")[1] == R"(00004 # "Surface not found")");
  CHECK(h.run("00005 EnumTools()") == Lines{"00005 &", R"(00005 # "Camera")",
                                            R"(00005 # "RefTool")", R"(00005 # "NoTool")",
                                            "00005 %"});
  h.ok("00006 EnableUser()");
  CHECK(h.run("00007 IsUserEnabled()")[1] == "00007 # IsUserEnabled(1)");
  h.ok("00008 DisableUser()");
  CHECK(h.run("00009 IsUserEnabled()")[1] == "00009 # IsUserEnabled(0)");
  CHECK(h.run("00010 ScanOnCircle(1,2,3,4,5,6,7,8,9,10,1,2)")[1] ==
        R"(00010 ! Error(3, 0501, "ScanOnCircle", "Unsupported command"))");
  h.ok("00011 ClearAllErrors()");
  CHECK(h.run("00012 Home(1)")[1] == R"(00012 ! Error(3, 0502, "Home", "Incorrect arguments"))");
}

TEST_CASE("engine: bad lines are answered with the spec's errors") {
  Harness h;
  h.ok("00001 StartSession()");
  CHECK(h.run("0001 Home()") == Lines{R"(E0000 ! Error(2, 0001, "ReadTag", "Illegal tag"))"});
  h.ok("00002 ClearAllErrors()");
  CHECK(h.run("E0003 Home()") == Lines{R"(E0000 ! Error(2, 0001, "Home", "Illegal tag"))"});
  h.ok("00004 ClearAllErrors()");
  CHECK(
      h.run("00005Home()") ==
      Lines{"00005 &", R"(00005 ! Error(2, 0002, "ParseLine", "No space at pos. 6"))", "00005 %"});
  h.ok("00006 ClearAllErrors()");
  CHECK(h.run("00007 GoTo(X(1) Y(2))")[1] ==
        R"(00007 ! Error(3, 0008, "ParseLine", "Protocol error"))");
  h.ok("00008 ClearAllErrors()");
  CHECK(h.run("00009 GoTo(X(0.34.33))")[1] ==
        R"(00009 ! Error(3, 0509, "ParseLine", "Bad argument"))");
  h.ok("00010 ClearAllErrors()");
  CHECK(h.run("00011 Home()\x01")[1] ==
        R"(00011 ! Error(3, 0007, "ParseLine", "Illegal character"))");
  h.ok("00012 ClearAllErrors()");
  h.ok("00013 Home()");  // the server keeps serving
}

TEST_CASE("engine: GoTo aims, Get reports the aim point, PtMeas measures the target") {
  Harness h;
  h.ok("00001 StartSession()");
  CHECK(h.run("00002 GoTo(X(100), Y(-50), Z(2000))")[1] ==
        R"(00002 ! Error(3, 0507, "GoTo", "Illegal command"))");
  h.ok("00003 ClearAllErrors()");
  h.ok("00004 Home()");
  CHECK(h.run("00005 IsHomed()")[1] == "00005 # IsHomed(1)");
  CHECK(h.run("00006 Get(X(), Y(), Z())")[1] == "00006 # X(0), Y(0), Z(2000)");
  h.ok("00007 GoTo(X(100), Y(-50), Z(2000))");
  CHECK(h.run("00008 Get(Z(), X())")[1] == "00008 # Z(2000), X(100)");
  const Lines a = h.run("00009 Get(Tool.A(), Tool.B())");
  CHECK(values_of(a[1], "Tool.A")[0] == Approx(std::atan2(100.0, 2000.0) * 180 / M_PI));
  CHECK(values_of(a[1], "Tool.B")[0] ==
        Approx(std::atan2(50.0, std::hypot(100.0, 2000.0)) * 180 / M_PI));
  h.ok("00010 GoTo(X(50))");  // the other axes keep their values
  CHECK(h.run("00011 Get(X(), Y(), Z())")[1] == "00011 # X(50), Y(-50), Z(2000)");

  // Default report X(), Y(), Z(); measured against the truth within 5 σ per axis.
  const Lines m = h.run("00012 PtMeas(X(100), Y(-50), Z(2000))");
  REQUIRE(m.size() == 3);
  REQUIRE(std::regex_match(m[1], std::regex(R"(00012 # X\([^)]+\), Y\([^)]+\), Z\([^)]+\))")));
  for (const char* axis : {"X", "Y", "Z"}) {
    const int i = axis[0] - 'X';
    CHECK(std::abs(values_of(m[1], axis)[0] - kTruthMm[i]) < 5 * 0.03);
  }
  // Every report field, in the order asked; the uncertainty as the OM. vendor extension.
  h.ok("00013 OnPtMeasReport(OM.Cov(), Z(), IJK(), X(), Y(), ER(), Q(), Tool.A(), OM.Sigma())");
  const Lines r = h.run("00014 PtMeas(X(100), Y(-50), Z(2000), IJK(0, 0, -2))");
  REQUIRE(r.size() == 3);
  CHECK(std::regex_match(
      r[1], std::regex(R"(00014 # OM\.Cov\(([^,)]+, ){8}[^,)]+\), Z\([^)]+\), IJK\(0, 0, -1\), )"
                       R"(X\([^)]+\), Y\([^)]+\), ER\(0\), Q\(0\), Tool\.A\([^)]+\), )"
                       R"(OM\.Sigma\([^)]+\))")));
  const std::vector<double> cov = values_of(r[1], "OM.Cov");
  CHECK(cov[0] == Approx(0.03 * 0.03));
  CHECK(cov[1] == 0.0);
  CHECK(values_of(r[1], "OM.Sigma") == std::vector<double>{0.03, 0.03, 0.03});
  const Eigen::Vector3d x(values_of(r[1], "X")[0], values_of(r[1], "Y")[0],
                          values_of(r[1], "Z")[0]);
  const Eigen::Vector3d e = x - kTruthMm;
  CHECK(e.squaredNorm() / cov[0] < 16.27);  // χ²(3) 99.9 %
  // Without IJK: the direction from the point towards the instrument.
  h.ok("00015 OnPtMeasReport(IJK())");
  const std::vector<double> ijk =
      values_of(h.run("00016 PtMeas(X(100), Y(-50), Z(2000))")[1], "IJK");
  CHECK(Eigen::Vector3d(ijk[0], ijk[1], ijk[2]).dot(-kTruthMm.normalized()) > 0.9999);
}

TEST_CASE("engine: instrument failures map to the spec's errors") {
  Harness h;
  h.ok("00001 StartSession()");
  h.ok("00002 Home()");
  // Nominal point 90° away from the target: it is not in view there.
  CHECK(h.run("00003 PtMeas(X(2000), Y(0), Z(0))")[1] ==
        R"(00003 ! Error(2, 1006, "PtMeas", "Surface not found"))");
  h.ok("00004 ClearAllErrors()");
  CHECK(h.run("00005 GoTo(X(0), Y(-2000), Z(50))")[1] ==
        R"(00005 ! Error(3, 1008, "GoTo", "Target position out of machine volume"))");
  h.ok("00006 ClearAllErrors()");
  CHECK(h.run("00006 GoTo(X(100), Y(-50), Z(20000))")[1].find("1008") != std::string::npos);
  h.ok("00006 ClearAllErrors()");
  CHECK(h.run("00007 PtMeas(X(1), IJK(0, 0, 0))")[1] ==
        R"(00007 ! Error(2, 1010, "PtMeas", "Vector has no norm"))");
  h.ok("00008 ClearAllErrors()");
  CHECK(h.run("00009 GoTo(Tool.A(45))")[1] ==
        R"(00009 ! Error(3, 0506, "GoTo", "Argument not supported"))");
  h.ok("00010 ClearAllErrors()");
  CHECK(h.run("00011 Get(R())")[1] == R"(00011 ! Error(3, 0509, "Get", "Bad argument"))");
  h.ok("00012 ClearAllErrors()");
  CHECK(h.run("00013 OnPtMeasReport(X(), X())")[1] ==
        R"(00013 ! Error(3, 0502, "OnPtMeasReport", "Incorrect arguments"))");
  h.ok("00014 ClearAllErrors()");
  CHECK(h.run("00015 OnPtMeasReport(Foo())")[1] ==
        R"(00015 ! Error(3, 0510, "OnPtMeasReport", "Bad property"))");
}

TEST_CASE("engine: tools and their properties") {
  Harness h;
  h.ok("00001 StartSession()");
  h.ok("00002 Home()");
  CHECK(h.run("00003 GetProp(Tool.Name())")[1] == R"(00003 # Tool.Name("Camera"))");
  CHECK(h.run("00004 ChangeTool(\"Probe1\")")[1] ==
        R"(00004 ! Error(3, 1502, "ChangeTool", "Tool not found"))");
  h.ok("00005 ClearAllErrors()");
  CHECK(h.run("00006 ChangeTool(\"BaseTool\")")[1].find("1502") != std::string::npos);
  h.ok("00007 ClearAllErrors()");
  h.ok("00008 ChangeTool(\"NoTool\")");
  h.ok("00009 GoTo(X(100), Y(-50), Z(2000))");  // NoTool moves...
  CHECK(h.run("00010 PtMeas(X(100), Y(-50), Z(2000))")[1].find("2002") !=
        std::string::npos);  // ...but does not measure
  h.ok("00011 ClearAllErrors()");
  h.ok("00012 SetTool(\"RefTool\")");
  h.ok("00013 SetProp(Tool.PtMeasPar.Approach(2.77))");
  CHECK(h.run("00014 GetProp(Tool.PtMeasPar.Approach(), Tool.PtMeasPar.Approach.Def())")[1] ==
        "00014 # Tool.PtMeasPar.Approach(2.77), Tool.PtMeasPar.Approach.Def(10)");
  // Out of range: clamped to Max with warning 0504 (severity 1: does not block).
  CHECK(
      h.run("00015 SetProp(Tool.GoToPar.Speed(1E6))") ==
      Lines{"00015 &", R"(00015 ! Error(1, 0504, "SetProp", "Argument out of range"))", "00015 %"});
  CHECK(h.run("00016 GetProp(Tool.GoToPar.Speed.Act(), Tool.GoToPar.Speed.Max())")[1] ==
        "00016 # Tool.GoToPar.Speed.Act(500), Tool.GoToPar.Speed.Max(500)");
  CHECK(h.run("E0017 GetPropE(Tool.GoToPar.Speed())")[1] == "E0017 # Tool.GoToPar.Speed(500)");
  CHECK(h.run("00018 SetProp(Tool.GoToPar.Speed.Max(1))")[1].find("0509") != std::string::npos);
  h.ok("00019 ClearAllErrors()");
  CHECK(h.run("00020 GetProp(FoundTool.Name())")[1].find("1503") != std::string::npos);
  h.ok("00021 ClearAllErrors()");
  h.ok("00022 FindTool(\"NoTool\")");
  CHECK(h.run("00023 GetProp(FoundTool.Name())")[1] == R"(00023 # FoundTool.Name("NoTool"))");
  CHECK(h.run("00024 EnumProp(Tool.GoToPar())") ==
        Lines{"00024 &", R"(00024 # "Speed", "Number")", R"(00024 # "Speed", "Property")",
              R"(00024 # "Accel", "Number")", R"(00024 # "Accel", "Property")", "00024 %"});
  // Changing tool resets the actual values to the defaults (§6.3.6).
  h.ok("00025 ChangeTool(\"RefTool\")");
  CHECK(h.run("00026 GetProp(Tool.GoToPar.Speed())")[1] == "00026 # Tool.GoToPar.Speed(100)");
}

TEST_CASE("engine: coordinate systems") {
  Harness h;
  h.ok("00001 StartSession()");
  h.ok("00002 Home()");
  h.ok("00003 GoTo(X(100), Y(-50), Z(2000))");
  CHECK(h.run("00004 GetCoordSystem()")[1] == "00004 # CoordSystem(MachineCsy)");
  h.ok("00005 SetCsyTransformation(PartCsy, 5, 6, 7, 0, 0, 0)");
  h.ok("00006 SetCoordSystem(PartCsy)");
  CHECK(h.run("00007 Get(X(), Y(), Z())")[1] == "00007 # X(105), Y(-44), Z(2007)");
  // Theta = 180 about x: (x, y, z) -> (x, -y, -z) (NIST SetCsyTransformation.res, 00045).
  h.ok("00008 SetCsyTransformation(PartCsy, 0, 0, 0, 180, 0, 0)");
  CHECK(h.run("00009 Get(X(), Y(), Z())")[1] == "00009 # X(100), Y(50), Z(-2000)");
  // A GoTo in PartCsy aims at the corresponding machine point.
  h.ok("00010 GoTo(X(100), Y(50), Z(-1000))");
  h.ok("00011 SetCoordSystem(MachineCsy)");
  CHECK(h.run("00012 Get(X(), Y(), Z())")[1] == "00012 # X(100), Y(-50), Z(1000)");
  CHECK(h.run("00013 GetCsyTransformation(PartCsy)")[1] ==
        "00013 # GetCsyTransformation(0, 0, 0, 180, 0, 0)");
  CHECK(h.run("00014 SetCsyTransformation(PartCsy, 0, 0, 0, 200, 0, 0)")[1] ==
        R"(00014 ! Error(3, 1007, "SetCsyTransformation", "Theta out of range"))");
  h.ok("00015 ClearAllErrors()");
  CHECK(h.run("00016 SetCoordSystem(NoSuchCsy)")[1].find("0509") != std::string::npos);
}

TEST_CASE("engine: move daemons") {
  Harness h;
  h.ok("00001 StartSession()");
  h.ok("00002 Home()");
  CHECK(h.run("E0005 OnMoveReportE(Time(0.5), Dis(1), X(), Y(), Z())") ==
        Lines{"E0005 &", "E0005 %", "E0005 # X(0), Y(0), Z(2000)"});
  CHECK(h.run("E0006 OnMoveReportE(X())")[1] ==
        R"(E0006 ! Error(2, 0515, "OnMoveReportE", "Daemon already exists"))");
  h.ok("00007 ClearAllErrors()");
  CHECK(h.run("00008 GoTo(X(100), Y(-50), Z(2000))") ==
        Lines{"00008 &", "E0005 # X(100), Y(-50), Z(2000)", "00008 %"});
  // Moved less than Dis(1): no report.
  h.ok("00009 GoTo(X(100.5))");
  CHECK(h.run("00010 StopDaemon(E0006)")[1] ==
        R"(00010 ! Error(2, 0513, "StopDaemon", "Daemon does not exist"))");
  h.ok("00011 ClearAllErrors()");
  h.ok("00012 StopDaemon(E0005)");
  h.ok("00013 GoTo(X(0))");  // no daemon, no report
  CHECK(h.run("00014 StopAllDaemons()") ==
        Lines{"00014 &", R"(00014 ! Error(1, 0512, "StopAllDaemons", "No daemons are active"))",
              "00014 %"});
  CHECK(h.run("E0015 OnMoveReportE(Time(0.01), X())")[1].find("0509") != std::string::npos);
}

TEST_CASE("engine: AbortE aborts pending transactions and requires ClearAllErrors") {
  Harness h;
  h.ok("00001 StartSession()");
  h.ok("00002 Home()");
  h.out.clear();
  auto j1 = h.engine.accept("00051 GoTo(X(100))");
  auto j2 = h.engine.accept("00052 GoTo(Y(300))");
  auto abort_job = h.engine.accept("E0053 AbortE()");
  REQUIRE((j1 && j2 && abort_job));
  h.engine.execute(*j1);
  h.engine.execute(*j2);
  h.engine.execute(*abort_job);
  const std::string aborted = R"(! Error(2, 0006, "GoTo", )"
                              R"x("Transaction aborted (Use ClearAllErrors To Continue)"))x";
  CHECK(h.out == Lines{"00051 &", "00052 &", "E0053 &", "00051 " + aborted, "00051 %",
                       "00052 " + aborted, "00052 %", "E0053 %"});
  CHECK(h.run("00054 Get(X())")[1] ==
        R"(00054 ! Error(2, 0514, "Get", "Use ClearAllErrors to continue"))");
  h.ok("00055 ClearAllErrors()");
  CHECK(h.run("00056 Get(X())")[1] == "00056 # X(0)");
}

TEST_CASE("engine: PtMeas on the simulated paper-2024 rig measures the rendered target") {
  const char* share = std::getenv("OMNI_SHARE_DIR");
  REQUIRE(share != nullptr);
  auto session = omni::open_session(std::string(share) + "/sessions/sim-paper-2024.json");
  const Eigen::Vector3d truth_mm = omni::rig_truth_in_ref(session->instrument()) * 1e3;
  Lines out;
  Engine engine(*session, [&](const std::vector<std::string>& ls) {
    out.insert(out.end(), ls.begin(), ls.end());
  });
  for (const char* l :
       {"00001 StartSession()", "00002 Home()", "00003 OnPtMeasReport(X(), Y(), Z(), OM.Cov())"}) {
    engine.feed(l);
  }
  char cmd[160];
  std::snprintf(cmd, sizeof cmd, "00004 PtMeas(X(%.4f), Y(%.4f), Z(%.4f))", truth_mm.x(),
                truth_mm.y(), truth_mm.z());
  // Each PtMeas is a new image and new encoder readings: six independent draws. Their summed
  // NEES is χ²(18) if the reported covariance is honest; one draw alone would fail 1 run in 1000
  // at its own 99.9 % bound, and which draw a run gets depends on how often the stage was polled.
  constexpr int kDraws = 6;
  double nees_sum = 0;
  for (int k = 0; k < kDraws; ++k) {
    out.clear();
    engine.feed(cmd);
    REQUIRE(out.size() == 3);
    const Eigen::Vector3d x(values_of(out[1], "X")[0], values_of(out[1], "Y")[0],
                            values_of(out[1], "Z")[0]);
    const std::vector<double> c = values_of(out[1], "OM.Cov");
    REQUIRE(c.size() == 9);
    const Eigen::Matrix3d cov =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c.data());
    const Eigen::Vector3d e = x - truth_mm;
    INFO(out[1]);
    CHECK(e.norm() < 0.5);  // mm: far below the target's distance error if it were mis-posed
    nees_sum += e.dot(cov.inverse() * e);
  }
  INFO("summed NEES over " << kDraws << " draws: " << nees_sum);
  CHECK(nees_sum < 42.31);  // χ²(18), 99.9 %
  // A nominal point 90° away: the target is not in view there.
  out.clear();
  engine.feed("00005 PtMeas(X(2000), Y(0), Z(0))");
  CHECK(out[1] == R"(00005 ! Error(2, 1006, "PtMeas", "Surface not found"))");
}

TEST_CASE("engine: a point measured outside the calibrated range comes with a warning") {
  // The fake is calibrated for pan within ±1°; its target is 2.9° off: measured, and flagged.
  Harness h("fake-extrapolated-session.json");
  h.ok("00001 StartSession()");
  h.ok("00002 Home()");
  const Lines m = h.run("00003 PtMeas(X(100), Y(-50), Z(2000))");
  REQUIRE(m.size() == 4);
  CHECK(std::regex_match(m[1], std::regex(R"(00003 # X\([^)]+\), Y\([^)]+\), Z\([^)]+\))")));
  CHECK(m[2] == R"(00003 ! Error(1, 8004, "PtMeas", "Measured outside the calibrated range"))");
  CHECK(m[3] == "00003 %");
  // A warning does not stop the session: the next command runs.
  CHECK(h.run("00004 IsHomed()")[1] == "00004 # IsHomed(1)");
}

TEST_CASE("engine: OM.Check() reports each check target; PtMeas warns after a failed check") {
  // A fake session with check targets whose references put c1 0.5 mm off (docs/checks.md), in a
  // temporary folder so that its check log is written there.
  const std::string dir = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") +
                          "/omni_ippdme_checks_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/session.json";
  std::ofstream(path) << R"({"format": "omnimeter.session", "version": 1, "instrument": "fake",
    "calibration": ")" << data_dir()
                      << R"(/fake-calibration.json",
    "fake": {"target_in_ref_mm": [100.0, -50.0, 2000.0], "half_fov_deg": 5.0, "sigma_mm": 0.01,
             "check_targets_mm": {"c1": [-400.0, 0.0, 1950.0], "c2": [600.0, 150.0, 1900.0]}},
    "checks": {"targets": ")"
                      << data_dir() << R"(/fake-check-targets-moved.json",
               "tolerance_mm": 0.1, "frames_per_target": 2, "log": "log.jsonl"}})";
  auto session = omni::open_session(path);
  Lines out;
  Engine engine(*session, [&out](const Lines& ls) { out.insert(out.end(), ls.begin(), ls.end()); });
  const auto run = [&](const std::string& line) {
    out.clear();
    engine.feed(line);
    return out;
  };
  REQUIRE(run("00001 StartSession()") == Lines{"00001 &", "00001 %"});
  REQUIRE(run("00002 Home()") == Lines{"00002 &", "00002 %"});
  const Lines r = run("00003 OM.Check()");
  for (const std::string& l : r) UNSCOPED_INFO(l);
  REQUIRE(r.size() == 6);
  CHECK(r[1].rfind("00003 # OM.Check(\"c1\", ", 0) == 0);
  CHECK(std::stod(r[1].substr(r[1].find(",") + 1)) == Approx(0.5).margin(0.05));
  CHECK(r[1].substr(r[1].size() - 2) == "0)");
  CHECK(r[2].rfind("00003 # OM.Check(\"c2\", ", 0) == 0);
  CHECK(r[2].substr(r[2].size() - 2) == "1)");
  CHECK(r[3] == "00003 # OM.CheckVerdict(0)");
  CHECK(
      r[4] ==
      R"(00003 ! Error(1, 8005, "OM.Check", "Check failed: points are flagged until a check passes"))");
  CHECK(r[5] == "00003 %");
  const Lines m = run("00004 PtMeas(X(100), Y(-50), Z(2000))");
  REQUIRE(m.size() == 4);
  CHECK(m[1].rfind("00004 # X(", 0) == 0);
  CHECK(m[2] == R"(00004 ! Error(1, 8006, "PtMeas", "Measured after a failed check"))");
  // A warning does not block: the session goes on.
  CHECK(run("00005 IsHomed()") == Lines{"00005 &", "00005 # IsHomed(1)", "00005 %"});

  Harness plain;  // no "checks" in the session
  plain.ok("00001 StartSession()");
  plain.ok("00002 Home()");
  const Lines n = plain.run("00003 OM.Check()");
  REQUIRE(n.size() == 3);
  CHECK(n[1].find("0501") != std::string::npos);
  std::filesystem::remove_all(dir);
}
