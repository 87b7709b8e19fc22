// The engine's transaction machinery: parsing, Acks, queues, session and error rules.
// The individual commands are in engine_commands.cpp.
#include <cmath>

#include "plugin/ippdme/engine.hpp"

namespace omni::ippdme {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Commands allowed while an error of severity >= 2 is pending (§6.2.5). EndSession is allowed
// too: it always succeeds (§6.3.1.2), so a client can leave a broken session cleanly.
bool allowed_in_error(const std::string& name) {
  return name == "ClearAllErrors" || name == "GetErrStatusE" || name == "GetXtdErrStatus" ||
         name == "EndSession";
}

}  // namespace

bool is_fast_command(const std::string& name) {
  return name == "AbortE" || name == "GetErrStatusE" || name == "GetPropE" ||
         name == "OnMoveReportE";
}

Engine::Engine(Session& session, Sink sink) : session_(session), sink_(std::move(sink)) {
  const InstrumentStatus st = session_.status();
  homed_ = st.homed;
  pan_deg_ = st.pan_rad * kRadToDeg;
  tilt_deg_ = st.tilt_rad * kRadToDeg;
  position_machine_mm_ = session_.aim_point() * 1e3;
}

void Engine::emit(const Tag& tag, const std::string& body) { sink_(tag.text() + " " + body); }

void Engine::record(const WireError& e) {
  if (e.severity >= 2) {
    error_active_ = true;
    last_error_ = e;
  }
}

void Engine::fail_line(const Tag& tag, const WireError& e) {
  record(e);
  emit(tag, format_error(e));
}

void Engine::send_event_error(int number, const std::string& method) {
  Lock lock(mutex_);
  fail_line(event_tag0(), make_error(number, method));
}

std::optional<Engine::Job> Engine::accept(const std::string& line) {
  Command c;
  try {
    c = parse_command(line);
  } catch (const LineError& e) {
    Lock lock(mutex_);
    const char* where = e.number() == 1 ? "ReadTag" : "ParseLine";
    if (!e.tag() || e.number() == 1) {
      fail_line(event_tag0(), make_error(e.number(), where));
      return std::nullopt;
    }
    const Tag tag = *e.tag();
    emit(tag, "&");
    if (tag.event) {
      fail_line(tag, make_error(e.number(), where));
      emit(tag, "%");
      return std::nullopt;
    }
    Job job;
    job.tag = tag;
    job.error = make_error(e.number(), where);
    job.generation = generation_;
    return job;
  }
  Lock lock(mutex_);
  if (c.tag.event && !is_fast_command(c.name)) {
    // Only event commands may be sent with an event tag (§6.2.1); reported with E0000.
    fail_line(event_tag0(), make_error(1, c.name));
    return std::nullopt;
  }
  emit(c.tag, "&");
  if (c.name == "AbortE") {
    if (!session_active_ || !c.args.empty()) {
      fail_line(c.tag, make_error(session_active_ ? 502 : 8, c.name));
      emit(c.tag, "%");
      return std::nullopt;
    }
    ++generation_;
    // The client must send ClearAllErrors next (§6.3.1.5); until then other commands get 0514.
    error_active_ = true;
    last_error_ = make_error(6, c.name);
    Job job;
    job.tag = c.tag;
    job.abort_done = c.tag;
    job.generation = generation_;
    return job;
  }
  if (is_fast_command(c.name)) {
    Lines data;
    std::vector<WireError> warnings;
    try {
      if (!session_active_) throw WireFailure(8, c.name, "no session");
      if (error_active_ && !allowed_in_error(c.name)) throw WireFailure(514, c.name);
      run_fast(c, data, warnings);
    } catch (const WireFailure& f) {
      data.clear();
      fail_line(c.tag, f.error());
    }
    for (const WireError& w : warnings) fail_line(c.tag, w);
    // A daemon's first report follows its "%" (as NIST's server sends it; §6.2.4 allows both).
    const bool data_after_done = c.name == "OnMoveReportE";
    if (!data_after_done) {
      for (const std::string& d : data) emit(c.tag, "# " + d);
    }
    emit(c.tag, "%");
    if (data_after_done) {
      for (const std::string& d : data) emit(c.tag, "# " + d);
    }
    return std::nullopt;
  }
  Job job;
  job.tag = c.tag;
  job.command = std::move(c);
  job.generation = generation_;
  return job;
}

void Engine::execute(const Job& job) {
  Lock lock(mutex_);
  if (job.abort_done) {
    emit(*job.abort_done, "%");
    return;
  }
  const std::string method = job.command ? job.command->name : "ParseLine";
  if (job.generation != generation_) {
    // Acknowledged before an AbortE, not started: "Transaction aborted" (§6.3.1.5).
    fail_line(job.tag, make_error(6, method));
    emit(job.tag, "%");
    return;
  }
  if (job.error) {
    fail_line(job.tag, *job.error);
    emit(job.tag, "%");
    return;
  }
  const Command& c = *job.command;
  Lines data;
  std::vector<WireError> warnings;
  try {
    if (!session_active_ && c.name != "StartSession" && c.name != "EndSession") {
      throw WireFailure(8, c.name, "no session is active: send StartSession() first");
    }
    if (error_active_ && !allowed_in_error(c.name)) throw WireFailure(514, c.name);
    run_normal(c, lock, job.generation, data, warnings);
    if (job.generation != generation_) throw WireFailure(6, c.name, "aborted while running");
    for (const std::string& d : data) emit(c.tag, "# " + d);
    for (const WireError& w : warnings) fail_line(c.tag, w);
  } catch (const WireFailure& f) {
    fail_line(c.tag, f.error());
  }
  emit(c.tag, "%");
}

void Engine::feed(const std::string& line) {
  if (auto job = accept(line)) execute(*job);
}

void Engine::reset_connection() {
  Lock lock(mutex_);
  daemon_.reset();
  session_active_ = false;
  error_active_ = false;
  last_error_.reset();
}

void Engine::run_fast(const Command& c, Lines& data, std::vector<WireError>& warnings) {
  (void)warnings;
  if (c.name == "GetErrStatusE") {
    if (!c.args.empty()) throw WireFailure(502, c.name);
    data.push_back(std::string("ErrStatus(") + (error_active_ ? "1" : "0") + ")");
    return;
  }
  if (c.name == "GetPropE" || c.name == "GetProp") {
    if (c.args.empty()) throw WireFailure(502, c.name);
    std::string line;
    for (const Argument& a : c.args) line += (line.empty() ? "" : ", ") + tools_.get(a, c.name);
    data.push_back(line);
    return;
  }
  if (c.name == "OnMoveReportE") {
    cmd_on_move_report(c, data);
    return;
  }
  throw WireFailure(501, c.name);
}

}  // namespace omni::ippdme
