#pragma once
// Host-side driver of the NDI Aurora System Control Unit over RS-232 (or a pseudo-terminal).
//
//   configure()  Unconfigured → Inactive: open at 9600 8N1, break and wait for RESET (fall back
//                to plain INIT when none arrives: a pty cannot carry a break), INIT (TSTOP
//                first if the unit is still tracking from an earlier session), VER 0,
//                COMM to the fast baud and switch the host, free stale handles (PHSR 01 + PHF),
//                initialize until none is left (PHSR 02 + PINIT, repeated), enable (PHSR 03 +
//                PHINF + PENA D), then read the tool list (PHSR 04 + PHINF).
//   activate()   Inactive → Active: TSTART.
//   poll()       Active: one TX:0801 or BX:0801 transaction; never retried inside the call
//                (the next 40 Hz poll is the retry). Bad replies are counted; too many → Error.
//   deactivate() Active → Inactive: TSTOP.    cleanup()  Inactive → Unconfigured: COMM 00000.
//   shutdown()   best effort from any state to Unconfigured (TSTOP, COMM 00000, close).
//
// Every reply's CRC is checked; every set-up command is retried a bounded number of times on a
// timeout or a corrupt reply (never on an ERRORxx answer). Figures: docs/devices.md.
// One thread owns the driver (the Aurora polling thread); state() may be read from any thread.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cathnav/devices/aurora_codec.hpp"
#include "cathnav/devices/byte_channel.hpp"
#include "cathnav/devices/lifecycle.hpp"

namespace cathnav::devices {

enum class AuroraReplyFormat { Text /* TX:0801 */, Binary /* BX:0801 */ };

struct AuroraDriverConfig {
  unsigned fast_baud = 115200;          ///< COMM target: 9600…921600 except 14400
  bool reopen_on_baud_change = true;    ///< close and reopen the device (else tcsetattr in place)
  AuroraReplyFormat reply_format = AuroraReplyFormat::Binary;
  double poll_rate_hz = 40.0;           ///< the Aurora's maximum refresh

  bool attempt_reset = true;            ///< break + wait for RESET before INIT
  double reset_timeout_s = 7.0;         ///< ndicapi's figure; NDI quotes up to 12 s
  double init_timeout_s = 5.0;
  double pinit_timeout_s = 6.0;         ///< PINIT can take up to 5 s
  double command_timeout_s = 1.0;       ///< other set-up commands
  double comm_settle_s = 0.1;           ///< wait after COMM's OKAY before switching the host
  double tracking_timeout_s = 0.05;     ///< per TX/BX reply (2 frame periods), plus line time
  int command_retries = 2;              ///< extra attempts for set-up commands
  int max_pinit_rounds = 8;             ///< PHSR 02 loop bound (4 ports × 2 channels)
  bool query_port_location = true;      ///< PHINF hh0020 per tool (an ERROR reply is tolerated)

  // R6: a bad frame drops that frame; this many in a row, or too many in the window → Error.
  int max_consecutive_bad_frames = 3;
  int bad_frame_window = 80;            ///< frames (2 s at 40 Hz)
  int max_bad_frames_in_window = 8;     ///< more than 10 % of the window (docs/devices.md)

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// An enabled tool found during start-up.
struct AuroraTool {
  std::uint8_t handle = 0;
  aurora::ToolInfo info;
  std::optional<aurora::PortLocation> location;
};

/// One polled frame. host_time_s is taken when the reply's last byte was read.
struct AuroraFrame {
  double host_time_s = 0.0;
  aurora::TrackingReply reply;
  std::optional<std::uint32_t> frame_number;  ///< highest handle frame number in the reply
  bool fresh = false;  ///< frame_number advanced since the previous good frame
  /// The reply owed to the previous poll, which had timed out: read without sending a new
  /// command, so it says nothing about when this poll's request went out.
  bool late = false;
};

enum class PollStatus {
  Frame,        ///< `frame` holds a CRC-checked, parsed reply
  BadReply,     ///< corrupt, unparseable or ERRORxx reply: frame dropped and counted
  Timeout,      ///< no complete reply before the deadline: frame dropped and counted
  DeviceError,  ///< the driver has gone to Error (line failure or too many bad frames)
};
const char* pollStatusName(PollStatus s);

struct PollResult {
  PollStatus status = PollStatus::Timeout;
  AuroraFrame frame;
  std::string problem;
};

struct AuroraLinkStats {
  std::uint64_t commands_sent = 0;
  std::uint64_t retries = 0;
  std::uint64_t frames_ok = 0;
  std::uint64_t frames_bad = 0;       ///< CRC, format and ERROR replies to polls
  std::uint64_t frames_timed_out = 0;
  std::uint64_t garbage_bytes = 0;    ///< bytes skipped while resynchronizing
  std::uint64_t stale_tails_skipped = 0;  ///< rejected frames followed by a valid reply (a late reply's tail)
  std::uint64_t stale_replies_skipped = 0;  ///< data replies where only OKAY/ERROR fits (a late tracking reply)
  std::uint64_t late_replies_used = 0;  ///< replies owed to a timed-out poll, read by the next poll instead of a new command
  int consecutive_bad = 0;
};

/// A command was answered with ERRORxx, or never answered properly after the retries.
class AuroraError : public std::runtime_error {
 public:
  AuroraError(const std::string& what, int ndi_code) : std::runtime_error(what), ndi_code_(ndi_code) {}
  int ndiCode() const { return ndi_code_; }  ///< −1 when the failure was not an ERRORxx reply
 private:
  int ndi_code_;
};

class AuroraDriver {
 public:
  /// `open_line` is called by configure() at 9600 baud (serialDeviceOpener for a real port).
  AuroraDriver(AuroraDriverConfig config, ChannelOpener open_line, const Clock& clock);
  ~AuroraDriver();
  AuroraDriver(const AuroraDriver&) = delete;
  AuroraDriver& operator=(const AuroraDriver&) = delete;

  /// Each throws DeviceStateError when called in the wrong state, and AuroraError or
  /// SerialError (after moving the driver to Error) when the device fails.
  void configure();
  void activate();
  PollResult poll();
  void deactivate();
  void cleanup();
  /// Best effort, never throws: leaves the unit at 9600 baud when it can and closes the line.
  void shutdown() noexcept;
  /// Error → Unconfigured: closes the line and forgets the tool list; configure() again.
  void reset();
  /// Hot-plug (system status 0x0040/0x0080): TSTOP, redo the handle sequence, TSTART.
  void rescanTools();

  DeviceState state() const { return lifecycle_.state(); }
  std::string errorReason() const { return lifecycle_.errorReason(); }
  const std::vector<AuroraTool>& tools() const { return tools_; }
  const aurora::FirmwareVersion& firmware() const { return firmware_; }
  const AuroraLinkStats& stats() const { return stats_; }
  unsigned currentBaud() const { return baud_; }
  double pollPeriod_s() const { return 1.0 / config_.poll_rate_hz; }
  /// The TX/BX reply deadline at the current baud: tracking_timeout_s + time on the wire.
  double trackingReplyTimeout_s() const;

 private:
  struct Reply {
    aurora::Frame frame;
    aurora::StatusReply status;
  };
  std::string transact(const std::string& name, const std::string& params, double timeout_s);
  void expectOkay(const std::string& name, const std::string& params, double timeout_s);
  Reply exchangeOnce(const std::string& command, bool expect_binary, double timeout_s);
  /// Reads the next complete reply (no command sent), skipping the tail of a late one.
  Reply readReply(const std::string& command_name, bool expect_binary, double deadline_s);
  void drainUntilQuiet(double quiet_s, double max_s);
  /// How long to keep reading after a rejected frame for the reply that may follow it.
  double resyncGrace_s() const;
  void resetAndInit();
  void switchBaud();
  void setUpHandles();
  void readToolList();
  void closeLine() noexcept;
  void restoreUnitBestEffort() noexcept;
  PollResult badFrame(PollStatus status, std::string problem);
  /// After a poll timed out: the reply it is owed, if it comes within one reply's wire time.
  std::optional<Reply> readOwedReply(bool binary);

  AuroraDriverConfig config_;
  ChannelOpener open_line_;
  const Clock& clock_;
  DeviceLifecycle lifecycle_{"aurora"};
  std::unique_ptr<ByteChannel> line_;
  unsigned baud_ = 9600;
  bool tracking_ = false;
  /// The last tracking poll timed out with its command unanswered. A device that was only late
  /// (a busy host, a stalled line) still answers it; a second command sent now would queue a
  /// second reply behind the first, and every later poll would read its predecessor's reply
  /// until the discard before a write caught up (docs/devices.md).
  bool reply_owed_ = false;
  std::string buffer_;
  std::vector<AuroraTool> tools_;
  aurora::FirmwareVersion firmware_;
  AuroraLinkStats stats_;
  std::vector<bool> window_;  // ring of recent poll outcomes (true = bad)
  std::size_t window_next_ = 0;
  int window_bad_ = 0;
  std::vector<std::pair<std::uint8_t, std::uint32_t>> last_frame_;  // handle → frame number
  std::optional<std::uint32_t> last_frame_number_;
  std::string poll_command_;
};

}  // namespace cathnav::devices
