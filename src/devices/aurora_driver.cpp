#include "cathnav/devices/aurora_driver.hpp"

#include <algorithm>
#include <array>
#include <cmath>


namespace cathnav::devices {

namespace {

using aurora::FrameStatus;
using aurora::ReplyKind;

/// A framed reply failed its CRC or size check (the frame is dropped, the command retried).
class CorruptReply : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BaudCode {
  unsigned baud;
  char code;
};
// COMM's first field. 14400 and 1 228 739 are left out: Linux termios has no such rate.
constexpr std::array<BaudCode, 7> kBaudCodes{{{921600, '6'},
                                               {230400, 'A'},
                                               {115200, '5'},
                                               {57600, '4'},
                                               {38400, '3'},
                                               {19200, '2'},
                                               {9600, '0'}}};

std::optional<char> commCode(unsigned baud) {
  for (const auto& b : kBaudCodes) {
    if (b.baud == baud) return b.code;
  }
  return std::nullopt;
}

std::string handleHex(std::uint8_t h) { return aurora::hex4(h).substr(2); }

bool newer(std::uint32_t candidate, std::uint32_t reference) {
  // Serial-number arithmetic, so that the 32-bit frame counter may wrap.
  return static_cast<std::int32_t>(candidate - reference) > 0;
}

void requirePositive(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0.0)) throw std::invalid_argument(std::string("Aurora config: ") + name + " must be > 0");
}

}  // namespace

const char* pollStatusName(PollStatus s) {
  switch (s) {
    case PollStatus::Frame: return "frame";
    case PollStatus::BadReply: return "bad reply";
    case PollStatus::Timeout: return "timeout";
    case PollStatus::DeviceError: return "device error";
  }
  return "?";
}

void AuroraDriverConfig::validate() const {
  if (!commCode(fast_baud)) {
    throw std::invalid_argument("Aurora config: fast_baud " + std::to_string(fast_baud) +
                                " is not one of 9600, 19200, 38400, 57600, 115200, 230400, 921600");
  }
  if (!(poll_rate_hz > 0.0 && poll_rate_hz <= 100.0)) throw std::invalid_argument("Aurora config: poll_rate_hz must be in (0, 100]");
  requirePositive(reset_timeout_s, "reset_timeout_s");
  requirePositive(init_timeout_s, "init_timeout_s");
  requirePositive(pinit_timeout_s, "pinit_timeout_s");
  requirePositive(command_timeout_s, "command_timeout_s");
  requirePositive(comm_settle_s, "comm_settle_s");
  requirePositive(tracking_timeout_s, "tracking_timeout_s");
  if (command_retries < 0 || command_retries > 10) throw std::invalid_argument("Aurora config: command_retries must be 0..10");
  if (max_pinit_rounds < 1 || max_pinit_rounds > 64) throw std::invalid_argument("Aurora config: max_pinit_rounds must be 1..64");
  if (max_consecutive_bad_frames < 1) throw std::invalid_argument("Aurora config: max_consecutive_bad_frames must be >= 1");
  if (bad_frame_window < 1 || bad_frame_window > 100000) throw std::invalid_argument("Aurora config: bad_frame_window must be 1..100000");
  if (max_bad_frames_in_window < 0 || max_bad_frames_in_window >= bad_frame_window) {
    throw std::invalid_argument("Aurora config: max_bad_frames_in_window must be in [0, bad_frame_window)");
  }
}

AuroraDriver::AuroraDriver(AuroraDriverConfig config, ChannelOpener open_line, const Clock& clock)
    : config_(std::move(config)), open_line_(std::move(open_line)), clock_(clock) {
  config_.validate();
  if (!open_line_) throw std::invalid_argument("AuroraDriver needs a line opener");
  poll_command_ = aurora::composeCommand(config_.reply_format == AuroraReplyFormat::Binary ? "BX" : "TX", "0801");
}

AuroraDriver::~AuroraDriver() { shutdown(); }

double AuroraDriver::trackingReplyTimeout_s() const {
  const double handles = static_cast<double>(std::max<std::size_t>(tools_.size(), 1));
  const double reply_bytes = config_.reply_format == AuroraReplyFormat::Binary ? 11.0 + 42.0 * handles : 11.0 + 70.0 * handles;
  const double wire_bytes = reply_bytes + static_cast<double>(poll_command_.size());
  return config_.tracking_timeout_s + wire_bytes * 10.0 / static_cast<double>(baud_);
}

// ---------------------------------------------------------------------------------------
// One command, one reply
// ---------------------------------------------------------------------------------------

AuroraDriver::Reply AuroraDriver::exchangeOnce(const std::string& command, bool expect_binary, double timeout_s) {
  reply_owed_ = false;  // whatever is still owed is a stale reply to this command (readReply skips it)
  line_->discardInput();
  buffer_.clear();
  const double write_timeout_s = 0.2 + 20.0 * static_cast<double>(command.size()) / static_cast<double>(baud_);
  line_->write(command, write_timeout_s);
  ++stats_.commands_sent;
  return readReply(command.substr(0, command.find(':')), expect_binary, clock_.now_s() + timeout_s);
}

AuroraDriver::Reply AuroraDriver::readReply(const std::string& command_name, bool expect_binary, double deadline_s) {
  // A rejected frame may be the tail of an earlier reply that came in after its deadline (a late
  // reply is still on the wire when the next command goes out; discardInput() only drops what had
  // arrived). Our own reply then follows it at once, so a reject is not the end of the exchange:
  // keep reading for one reply's wire time more. Only if nothing valid follows is it our reply
  // that was corrupt.
  std::string rejected_problem;
  for (;;) {
    aurora::FrameResult r = aurora::extractFrame(buffer_, expect_binary);
    stats_.garbage_bytes += r.skipped;
    buffer_.erase(0, r.consumed);
    if (r.status == FrameStatus::Complete) {
      if (!rejected_problem.empty()) ++stats_.stale_tails_skipped;
      Reply reply;
      reply.status = r.frame.form == aurora::ReplyForm::Ascii ? aurora::classifyReply(r.frame.payload) : aurora::StatusReply{};
      reply.frame = std::move(r.frame);
      return reply;
    }
    if (r.status == FrameStatus::Rejected) {
      if (r.consumed == 0) throw CorruptReply(r.problem);  // nothing to skip: cannot resynchronize
      stats_.garbage_bytes += r.consumed;
      if (rejected_problem.empty()) {
        deadline_s = std::min(deadline_s, clock_.now_s() + resyncGrace_s());
      }
      rejected_problem = r.problem;
      continue;  // the buffer may already hold the next frame
    }
    const double remaining_s = deadline_s - clock_.now_s();
    if (remaining_s <= 0.0) {
      if (!rejected_problem.empty()) throw CorruptReply(rejected_problem);
      throw SerialTimeout("no complete reply to " + command_name);
    }
    try {
      buffer_ += line_->readSome(remaining_s);
    } catch (const SerialTimeout&) {
      if (!rejected_problem.empty()) throw CorruptReply(rejected_problem);
      throw;
    }
  }
}

double AuroraDriver::resyncGrace_s() const {
  // One tracking reply on the wire plus scheduling slack.
  const double handles = static_cast<double>(std::max<std::size_t>(tools_.size(), 1));
  const double reply_bytes = config_.reply_format == AuroraReplyFormat::Binary ? 11.0 + 42.0 * handles : 11.0 + 70.0 * handles;
  return 0.005 + reply_bytes * 10.0 / static_cast<double>(baud_);
}

void AuroraDriver::drainUntilQuiet(double quiet_s, double max_s) {
  const double end_s = clock_.now_s() + max_s;
  while (clock_.now_s() < end_s) {
    try {
      const std::string dropped = line_->readSome(std::min(quiet_s, end_s - clock_.now_s()));
      stats_.garbage_bytes += dropped.size();
    } catch (const SerialTimeout&) {
      return;
    }
  }
}

std::string AuroraDriver::transact(const std::string& name, const std::string& params, double timeout_s) {
  const std::string command = aurora::composeCommand(name, params);
  const std::string label = name + (params.empty() ? "" : " " + params);
  std::string last_problem;
  for (int attempt = 0; attempt <= config_.command_retries; ++attempt) {
    if (attempt > 0) {
      ++stats_.retries;
      drainUntilQuiet(0.01, 0.2);
    }
    try {
      Reply reply = exchangeOnce(command, false, timeout_s);
      if (reply.status.kind == ReplyKind::Error) {
        throw AuroraError("Aurora answered " + label + " with ERROR" + aurora::hex4(static_cast<std::uint16_t>(reply.status.code)).substr(2) +
                              " (" + aurora::errorMeaning(reply.status.code) + ")",
                          reply.status.code);
      }
      if (reply.status.kind == ReplyKind::Warning) {
        // A warning is a success with a caveat (PINIT/PENA); the caller sees "OKAY".
        return "OKAY";
      }
      return reply.frame.payload;
    } catch (const SerialTimeout& e) {
      last_problem = e.what();
    } catch (const CorruptReply& e) {
      last_problem = e.what();
    }
  }
  throw AuroraError("no valid reply to " + label + " after " + std::to_string(config_.command_retries + 1) +
                        " attempts (" + last_problem + ")",
                    -1);
}

void AuroraDriver::expectOkay(const std::string& name, const std::string& params, double timeout_s) {
  const std::string text = transact(name, params, timeout_s);
  if (text == "OKAY") return;
  // A data reply where only OKAY or ERROR can come is not the answer to this command: a tracking
  // reply that missed its deadline before a re-initialisation, still arriving. The unit answers
  // the command after it, so read one more reply before calling the exchange failed.
  ++stats_.stale_replies_skipped;
  try {
    const Reply next = readReply(name, false, clock_.now_s() + timeout_s);
    if (next.status.kind == ReplyKind::Okay || next.status.kind == ReplyKind::Warning) return;
    if (next.status.kind == ReplyKind::Error) {
      throw AuroraError("Aurora answered " + name + " with ERROR" + aurora::hex4(static_cast<std::uint16_t>(next.status.code)).substr(2) +
                            " (" + aurora::errorMeaning(next.status.code) + ")",
                        next.status.code);
    }
  } catch (const SerialTimeout&) {
  } catch (const CorruptReply&) {
  }
  throw AuroraError("Aurora answered " + name + " with '" + text.substr(0, 40) + "' instead of OKAY", -1);
}

// ---------------------------------------------------------------------------------------
// Start-up
// ---------------------------------------------------------------------------------------

void AuroraDriver::resetAndInit() {
  if (config_.attempt_reset) {
    line_->discardInput();
    buffer_.clear();
    line_->sendBreak();
    // The reset reply may take seconds; anything but RESET in the meantime is ignored. When
    // nothing comes (a pseudo-terminal cannot carry a break) INIT alone must do.
    const double deadline_s = clock_.now_s() + config_.reset_timeout_s;
    bool reset_seen = false;
    while (!reset_seen && clock_.now_s() < deadline_s) {
      aurora::FrameResult r = aurora::extractFrame(buffer_, false);
      buffer_.erase(0, r.consumed);
      if (r.status == FrameStatus::Complete) {
        reset_seen = aurora::classifyReply(r.frame.payload).kind == ReplyKind::Reset;
        continue;
      }
      if (r.status == FrameStatus::Rejected) continue;
      try {
        buffer_ += line_->readSome(deadline_s - clock_.now_s());
      } catch (const SerialTimeout&) {
        break;
      }
    }
  }
  try {
    expectOkay("INIT", "", config_.init_timeout_s);
  } catch (const AuroraError& e) {
    // Still tracking from an earlier session whose break was lost (a pty, a crashed host):
    // stop tracking, then initialize.
    if (e.ndiCode() != 0x0C) throw;
    expectOkay("TSTOP", "", config_.command_timeout_s);
    expectOkay("INIT", "", config_.init_timeout_s);
  }
}

void AuroraDriver::switchBaud() {
  if (config_.fast_baud == 9600) return;
  for (const auto& candidate : kBaudCodes) {
    if (candidate.baud > config_.fast_baud) continue;
    if (candidate.baud == 9600) return;  // every faster rate refused: stay at 9600
    try {
      expectOkay("COMM", std::string(1, candidate.code) + "0000", config_.command_timeout_s);
    } catch (const AuroraError& e) {
      if (e.ndiCode() == 0x06) continue;  // this rate cannot be applied: try the next lower
      throw;
    }
    // The SCU answered at the old rate and switches after it; give it time before following.
    drainUntilQuiet(config_.comm_settle_s, config_.comm_settle_s);
    if (config_.reopen_on_baud_change) {
      line_->reopen(candidate.baud);
    } else {
      line_->setBaudRate(candidate.baud);
    }
    baud_ = candidate.baud;
    return;
  }
}

void AuroraDriver::setUpHandles() {
  for (const auto& e : aurora::parsePhsr(transact("PHSR", "01", config_.command_timeout_s))) {
    expectOkay("PHF", handleHex(e.handle), config_.command_timeout_s);
  }
  // A splitter's second channel appears only after the first one is initialized.
  for (int round = 0;; ++round) {
    const auto pending = aurora::parsePhsr(transact("PHSR", "02", config_.command_timeout_s));
    if (pending.empty()) break;
    if (round >= config_.max_pinit_rounds) {
      throw AuroraError("port handles still need PINIT after " + std::to_string(round) + " rounds (first: " +
                            handleHex(pending.front().handle) + ")",
                        -1);
    }
    for (const auto& e : pending) expectOkay("PINIT", handleHex(e.handle), config_.pinit_timeout_s);
  }
  for (const auto& e : aurora::parsePhsr(transact("PHSR", "03", config_.command_timeout_s))) {
    const aurora::ToolInfo info = aurora::parsePhinfBasic(transact("PHINF", handleHex(e.handle) + "0001", config_.command_timeout_s));
    if (info.unoccupied) continue;
    // Dynamic priority for every tool, as Aurora clients do in practice (the reference coil
    // is a wired sensor like the others).
    expectOkay("PENA", handleHex(e.handle) + "D", config_.command_timeout_s);
  }
}

void AuroraDriver::readToolList() {
  tools_.clear();
  for (const auto& e : aurora::parsePhsr(transact("PHSR", "04", config_.command_timeout_s))) {
    AuroraTool tool;
    tool.handle = e.handle;
    tool.info = aurora::parsePhinfBasic(transact("PHINF", handleHex(e.handle) + "0001", config_.command_timeout_s));
    if (tool.info.unoccupied) continue;
    constexpr std::uint8_t kUsable = aurora::port_status::kOccupied | aurora::port_status::kInitialized | aurora::port_status::kEnabled;
    if ((tool.info.port_status & kUsable) != kUsable) {
      throw AuroraError("port handle " + handleHex(e.handle) + " is not occupied, initialized and enabled after PENA (status 0x" +
                            handleHex(tool.info.port_status) + ")",
                        -1);
    }
    if (config_.query_port_location) {
      try {
        tool.location = aurora::parsePhinfPortLocation(transact("PHINF", handleHex(e.handle) + "0020", config_.command_timeout_s));
      } catch (const AuroraError& err) {
        if (err.ndiCode() < 0) throw;  // no answer at all is a line problem, not a missing feature
      } catch (const aurora::ReplyFormatError&) {
        // Older firmware: the location stays unknown; handles are still usable.
      }
    }
    tools_.push_back(std::move(tool));
  }
  if (tools_.empty()) throw AuroraError("no sensor could be enabled: check that the sensor coils are plugged in", -1);
  std::sort(tools_.begin(), tools_.end(), [](const AuroraTool& a, const AuroraTool& b) { return a.handle < b.handle; });
}

void AuroraDriver::configure() {
  lifecycle_.require(DeviceState::Unconfigured, "configure");
  try {
    baud_ = 9600;
    tracking_ = false;
    tools_.clear();
    stats_ = {};
    line_ = open_line_(9600);
    resetAndInit();
    firmware_ = aurora::parseVersion(transact("VER", "0", config_.command_timeout_s));
    switchBaud();
    setUpHandles();
    readToolList();
  } catch (const std::exception& e) {
    lifecycle_.fail(std::string("start-up failed: ") + e.what());
    restoreUnitBestEffort();
    closeLine();
    throw;
  }
  lifecycle_.toInactiveFromUnconfigured();
}

void AuroraDriver::activate() {
  lifecycle_.require(DeviceState::Inactive, "activate (TSTART)");
  try {
    expectOkay("TSTART", "", config_.command_timeout_s);
  } catch (const std::exception& e) {
    lifecycle_.fail(std::string("TSTART failed: ") + e.what());
    throw;
  }
  tracking_ = true;
  last_frame_.clear();
  last_frame_number_.reset();
  window_.assign(static_cast<std::size_t>(config_.bad_frame_window), false);
  window_next_ = 0;
  window_bad_ = 0;
  stats_.consecutive_bad = 0;
  lifecycle_.toActive();
}

// ---------------------------------------------------------------------------------------
// Tracking
// ---------------------------------------------------------------------------------------

PollResult AuroraDriver::badFrame(PollStatus status, std::string problem) {
  if (status == PollStatus::Timeout) {
    ++stats_.frames_timed_out;
  } else {
    ++stats_.frames_bad;
  }
  ++stats_.consecutive_bad;
  if (!window_[window_next_]) ++window_bad_;
  window_[window_next_] = true;
  window_next_ = (window_next_ + 1) % window_.size();
  PollResult result;
  result.status = status;
  result.problem = std::move(problem);
  std::string verdict;
  if (stats_.consecutive_bad >= config_.max_consecutive_bad_frames) {
    verdict = std::to_string(stats_.consecutive_bad) + " bad tracking replies in a row";
  } else if (window_bad_ > config_.max_bad_frames_in_window) {
    verdict = std::to_string(window_bad_) + " bad tracking replies in the last " + std::to_string(window_.size()) + " polls";
  }
  if (!verdict.empty()) {
    lifecycle_.fail(verdict + " (last: " + result.problem + ")");
    result.status = PollStatus::DeviceError;
    result.problem = lifecycle_.errorReason();
  }
  return result;
}

std::optional<AuroraDriver::Reply> AuroraDriver::readOwedReply(bool binary) {
  reply_owed_ = false;
  try {
    // Bytes already received stay in buffer_: the owed reply may be half-way through.
    return readReply(binary ? "BX" : "TX", binary, clock_.now_s() + resyncGrace_s());
  } catch (const SerialTimeout&) {
    return std::nullopt;  // lost, or the device is still busy: a new command goes out
  } catch (const CorruptReply&) {
    ++stats_.stale_tails_skipped;  // the tail of the owed reply, cut by the deadline
    return std::nullopt;
  }
}

PollResult AuroraDriver::poll() {
  lifecycle_.require(DeviceState::Active, "tracking poll");
  const bool binary = config_.reply_format == AuroraReplyFormat::Binary;
  Reply reply;
  bool late = false;
  try {
    if (reply_owed_) {
      if (std::optional<Reply> owed = readOwedReply(binary)) {
        reply = std::move(*owed);
        late = true;
        ++stats_.late_replies_used;
      }
    }
    if (!late) reply = exchangeOnce(poll_command_, binary, trackingReplyTimeout_s());
  } catch (const SerialTimeout& e) {
    // The device may only be late: the next poll first reads the reply it still owes
    // (readOwedReply) before it sends another command.
    reply_owed_ = true;
    return badFrame(PollStatus::Timeout, e.what());
  } catch (const CorruptReply& e) {
    drainUntilQuiet(0.002, 0.5 * pollPeriod_s());
    return badFrame(PollStatus::BadReply, e.what());
  } catch (const SerialError& e) {
    lifecycle_.fail(std::string("Aurora line failed: ") + e.what());
    PollResult result;
    result.status = PollStatus::DeviceError;
    result.problem = lifecycle_.errorReason();
    return result;
  }
  PollResult result;
  result.frame.host_time_s = clock_.now_s();
  result.frame.late = late;
  try {
    if (reply.frame.form == aurora::ReplyForm::Ascii && reply.status.kind == ReplyKind::Error) {
      return badFrame(PollStatus::BadReply, std::string("tracking poll answered with ERROR") +
                                                aurora::hex4(static_cast<std::uint16_t>(reply.status.code)).substr(2) + " (" +
                                                aurora::errorMeaning(reply.status.code) + ")");
    }
    result.frame.reply = binary ? aurora::parseBx(reply.frame.payload) : aurora::parseTx(reply.frame.payload);
  } catch (const aurora::ReplyFormatError& e) {
    return badFrame(PollStatus::BadReply, e.what());
  }

  for (auto& record : result.frame.reply.records) {
    if (!record.frame_number) continue;
    const std::uint32_t fn = *record.frame_number;
    auto it = std::find_if(last_frame_.begin(), last_frame_.end(), [&](const auto& p) { return p.first == record.handle; });
    if (it == last_frame_.end()) {
      last_frame_.emplace_back(record.handle, fn);
    } else {
      record.stale = !newer(fn, it->second);
      if (!record.stale) it->second = fn;
    }
    if (!result.frame.frame_number || newer(fn, *result.frame.frame_number)) result.frame.frame_number = fn;
  }
  if (result.frame.frame_number) {
    result.frame.fresh = !last_frame_number_ || newer(*result.frame.frame_number, *last_frame_number_);
    if (result.frame.fresh) last_frame_number_ = result.frame.frame_number;
  }
  ++stats_.frames_ok;
  stats_.consecutive_bad = 0;
  if (window_[window_next_]) --window_bad_;
  window_[window_next_] = false;
  window_next_ = (window_next_ + 1) % window_.size();
  result.status = PollStatus::Frame;
  return result;
}

void AuroraDriver::rescanTools() {
  lifecycle_.require(DeviceState::Active, "rescan tools");
  try {
    expectOkay("TSTOP", "", config_.command_timeout_s);
    tracking_ = false;
    setUpHandles();
    readToolList();
    expectOkay("TSTART", "", config_.command_timeout_s);
    tracking_ = true;
    last_frame_.clear();
    last_frame_number_.reset();
  } catch (const std::exception& e) {
    lifecycle_.fail(std::string("tool rescan failed: ") + e.what());
    throw;
  }
}

// ---------------------------------------------------------------------------------------
// Shutting down
// ---------------------------------------------------------------------------------------

void AuroraDriver::deactivate() {
  lifecycle_.require(DeviceState::Active, "deactivate (TSTOP)");
  try {
    expectOkay("TSTOP", "", config_.command_timeout_s);
  } catch (const std::exception& e) {
    lifecycle_.fail(std::string("TSTOP failed: ") + e.what());
    throw;
  }
  tracking_ = false;
  lifecycle_.toInactiveFromActive();
}

void AuroraDriver::cleanup() {
  lifecycle_.require(DeviceState::Inactive, "clean up (COMM 00000)");
  try {
    if (baud_ != 9600) {
      expectOkay("COMM", "00000", config_.command_timeout_s);
      drainUntilQuiet(config_.comm_settle_s, config_.comm_settle_s);
      baud_ = 9600;
    }
  } catch (const std::exception& e) {
    lifecycle_.fail(std::string("COMM 00000 failed: ") + e.what());
    closeLine();
    throw;
  }
  closeLine();
  lifecycle_.toUnconfiguredFromInactive();
}

void AuroraDriver::closeLine() noexcept {
  if (line_) {
    try {
      line_->close();
    } catch (...) {
    }
    line_.reset();
  }
  tracking_ = false;
  buffer_.clear();
}

void AuroraDriver::restoreUnitBestEffort() noexcept {
  if (!line_ || !line_->isOpen()) return;
  const int saved_retries = config_.command_retries;
  config_.command_retries = 0;  // one try each: the unit may be gone
  try {
    if (tracking_) expectOkay("TSTOP", "", config_.command_timeout_s);
  } catch (...) {
  }
  try {
    if (baud_ != 9600) {
      expectOkay("COMM", "00000", config_.command_timeout_s);
      drainUntilQuiet(config_.comm_settle_s, config_.comm_settle_s);
    }
  } catch (...) {
  }
  config_.command_retries = saved_retries;
}

void AuroraDriver::shutdown() noexcept {
  restoreUnitBestEffort();
  closeLine();
  baud_ = 9600;
  try {
    switch (lifecycle_.state()) {
      case DeviceState::Active:
        lifecycle_.toInactiveFromActive();
        lifecycle_.toUnconfiguredFromInactive();
        break;
      case DeviceState::Inactive: lifecycle_.toUnconfiguredFromInactive(); break;
      case DeviceState::Error: lifecycle_.resetFromError(); break;
      case DeviceState::Unconfigured: break;
    }
  } catch (...) {
  }
}

void AuroraDriver::reset() {
  lifecycle_.require(DeviceState::Error, "reset");
  closeLine();
  baud_ = 9600;
  tools_.clear();
  lifecycle_.resetFromError();
}

}  // namespace cathnav::devices
