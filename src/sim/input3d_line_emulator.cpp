#include "cathnav/sim/input3d_line_emulator.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "cathnav/sim/line_protocol.hpp"

namespace cathnav::sim {
Input3dLineEmulator::Input3dLineEmulator(Input3dSource& source, double power_on_s)
    : SerialDeviceBase(0), source_(source), power_on_s_(power_on_s) {}

void Input3dLineEmulator::setFaults(const FaultPlan& plan) { setLineFaults(plan.input3d, plan.seed ^ 0x3344'0000ull); }

void Input3dLineEmulator::onByte(char c, double t_s) {
  if (c == '\r' || c == '\n') {
    if (!line_.empty()) execute(line_, t_s);
    line_.clear();
    return;
  }
  if (line_.size() < lineproto::kMaxLine) line_.push_back(c);
}

void Input3dLineEmulator::send(const std::string& body, double t_s) {
  transmitReply(lineproto::frame(body, injector().corruptCheckField()), t_s);
}

std::string Input3dLineEmulator::sampleBody(double t_s) {
  const Input3dSample s = source_.sample(t_s);
  char buf[160];
  std::snprintf(buf, sizeof buf, "D %lld %+.3f %+.3f %+.3f %X", static_cast<long long>(std::llround((t_s - power_on_s_) * 1e6)),
                s.position_mm.x(), s.position_mm.y(), s.position_mm.z(), s.buttons);
  return buf;
}

void Input3dLineEmulator::execute(const std::string& line, double t_s) {
  const auto w = lineproto::words(line);
  if (w.empty()) return;
  if (w[0] == "START" && w.size() <= 2) {
    double hz = std::min(1000.0, source_.maxRateHz());
    if (w.size() == 2) {
      char* end = nullptr;
      errno = 0;
      const long v = std::strtol(w[1].c_str(), &end, 10);
      if (end != w[1].c_str() + w[1].size() || errno != 0 || v < 1 || v > 1000) return send("ERR rate must be 1-1000 Hz", t_s);
      hz = static_cast<double>(v);
    }
    send("OK", t_s);
    stream_hz_ = hz;
    stream_start_s_ = t_s;
    sample_index_ = 1;
    next_sample_s_ = t_s + 1.0 / hz;
    return;
  }
  if (w[0] == "STOP" && w.size() == 1) {
    stream_hz_ = 0.0;
    next_sample_s_ = kNever;
    return send("OK", t_s);
  }
  if (w[0] == "Q" && w.size() == 1) return send(sampleBody(t_s), t_s);
  if (w[0] == "I" && w.size() == 1) {
    std::ostringstream out;
    out << "I rate_max=" << source_.maxRateHz() << " streaming=" << (stream_hz_ > 0 ? 1 : 0);
    return send(out.str(), t_s);
  }
  send("ERR unknown command", t_s);
}

double Input3dLineEmulator::nextInternalEvent_s() const { return next_sample_s_; }

void Input3dLineEmulator::onInternalEvent(double t_s) {
  if (t_s < next_sample_s_) return;
  send(sampleBody(next_sample_s_), t_s);
  // Sample instants stay on the start + k/hz grid; a late caller skips samples, never bursts.
  do {
    ++sample_index_;
    next_sample_s_ = stream_start_s_ + static_cast<double>(sample_index_) / stream_hz_;
  } while (next_sample_s_ <= t_s);
}

}  // namespace cathnav::sim
