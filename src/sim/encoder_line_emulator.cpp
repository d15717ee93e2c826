#include "cathnav/sim/encoder_line_emulator.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "cathnav/sim/line_protocol.hpp"

namespace cathnav::sim {
namespace {

bool toInt(const std::string& s, long long& v) {
  char* end = nullptr;
  errno = 0;
  v = std::strtoll(s.c_str(), &end, 10);
  return !s.empty() && end == s.c_str() + s.size() && errno == 0;
}

}  // namespace

EncoderLineEmulator::EncoderLineEmulator(EncoderSource& source, double power_on_s)
    : SerialDeviceBase(0), source_(source), power_on_s_(power_on_s) {}

void EncoderLineEmulator::setFaults(const FaultPlan& plan) { setLineFaults(plan.encoder, plan.seed ^ 0x454E'4300ull); }

void EncoderLineEmulator::onByte(char c, double t_s) {
  if (c == '\r' || c == '\n') {
    if (!line_.empty()) execute(line_, t_s);
    line_.clear();
    return;
  }
  if (line_.size() < lineproto::kMaxLine) line_.push_back(c);
}

void EncoderLineEmulator::send(const std::string& body, double t_s) {
  transmitReply(lineproto::frame(body, injector().corruptCheckField()), t_s);
}

std::string EncoderLineEmulator::positionBody(double t_s) {
  const EncoderReading r = source_.read(t_s);
  std::ostringstream out;
  out << "P " << static_cast<long long>(std::llround((t_s - power_on_s_) * 1e6));
  for (int c = 0; c < r.channels; ++c) out << ' ' << r.counts[static_cast<std::size_t>(c)];
  out << ' ' << std::hex << std::uppercase << r.status;
  return out.str();
}

void EncoderLineEmulator::execute(const std::string& line, double t_s) {
  const auto w = lineproto::words(line);
  if (w.empty()) return;
  const std::string& cmd = w[0];
  long long a = 0, b = 0;
  if (cmd == "R" && w.size() == 1) return send(positionBody(t_s), t_s);
  if (cmd == "I" && w.size() == 1) {
    std::ostringstream out;
    out << "I channels=" << source_.channelCount() << " cpr=";
    for (int c = 0; c < source_.channelCount(); ++c) out << (c ? "," : "") << source_.countsPerRev(c);
    out << " mult=" << static_cast<int>(source_.multiplier());
    return send(out.str(), t_s);
  }
  if ((cmd == "Z" && w.size() == 2) || (cmd == "S" && w.size() == 3)) {
    if (!toInt(w[1], a) || a < 0 || a >= source_.channelCount()) return send("ERR bad channel", t_s);
    if (cmd == "S" && !toInt(w[2], b)) return send("ERR bad count", t_s);
    source_.preset(static_cast<int>(a), cmd == "S" ? b : 0, t_s);
    return send("OK", t_s);
  }
  if (cmd == "M" && w.size() == 2) {
    if (!toInt(w[1], a) || (a != 1 && a != 2 && a != 4)) return send("ERR multiplier must be 1, 2 or 4", t_s);
    source_.setMultiplier(static_cast<QuadratureMultiplier>(a), t_s);
    return send("OK", t_s);
  }
  if (cmd == "C" && w.size() == 2) {
    if (!toInt(w[1], a) || a < 0 || a > 1000) return send("ERR rate must be 0-1000 Hz", t_s);
    stream_hz_ = static_cast<double>(a);
    next_stream_s_ = a > 0 ? t_s + 1.0 / stream_hz_ : kNever;
    return send("OK", t_s);
  }
  send("ERR unknown command", t_s);
}

double EncoderLineEmulator::nextInternalEvent_s() const { return next_stream_s_; }

void EncoderLineEmulator::onInternalEvent(double t_s) {
  if (t_s < next_stream_s_) return;
  send(positionBody(t_s), t_s);
  next_stream_s_ += 1.0 / stream_hz_;
  if (next_stream_s_ <= t_s) next_stream_s_ = t_s + 1.0 / stream_hz_;  // fell behind: skip, never burst
}

}  // namespace cathnav::sim
