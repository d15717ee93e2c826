#pragma once
// Real-time adapter: one SerialDevice on the master side of a pseudo-terminal, driven by one
// thread and a real clock. A driver opens slavePath() exactly as it would open /dev/ttyUSB0.
//
// The adapter keeps its own descriptor on the slave, so the master never sees a hang-up when a
// client closes and reopens the port, and so it can read the termios speed the client set
// (with check_host_baud, bytes pass garbled while the client's speed differs from the device's,
// as on a real line after a missed COMM).
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "cathnav/common/clock.hpp"
#include "cathnav/sim/serial_device.hpp"
#include "cathnav/sim/stage_motion_source.hpp"

namespace cathnav::sim {

/// posix_openpt/grantpt/unlockpt, slave in raw 8N1 at 9600 Bd. Throws std::system_error.
class PseudoTerminal {
 public:
  PseudoTerminal();
  ~PseudoTerminal();
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;

  const std::string& slavePath() const { return slave_path_; }
  int masterFd() const { return master_fd_; }
  /// Speed the slave's termios is set to, in bit/s (0 if not a standard rate).
  int hostBaud() const;
  /// Hangs up: closes both of our descriptors; a client then reads EOF/EIO.
  void close();
  bool isOpen() const { return master_fd_ >= 0; }

 private:
  int master_fd_ = -1;
  int slave_fd_ = -1;
  std::string slave_path_;
};

struct PtyRunnerOptions {
  bool check_host_baud = false;  ///< garble traffic while the client's termios speed differs
  double max_sleep_s = 0.05;     ///< upper bound of one wait (the loop also wakes on events)
  /// Lower bound of a wait for the device's next output byte: the bytes that fall due meanwhile
  /// go out in one write, as a UART's FIFO and the tty layer deliver them in chunks. Without it
  /// the runner woke for every byte (11 520 times a second at 115 200 baud) at real-time
  /// priority. A byte is late by at most this; input still wakes the runner at once.
  double min_output_wait_s = 0.001;
  std::size_t max_pending_out = 1 << 16;  ///< bytes kept when the client does not read
  int realtime_priority = 30;  ///< SCHED_FIFO for the emulated device (hardware is not slowed by host load); 0: off
};

class PtyDeviceRunner {
 public:
  /// `device` and `clock` must outlive the runner. The device's times are clock times.
  PtyDeviceRunner(SerialDevice& device, const Clock& clock, PtyRunnerOptions options = {});
  ~PtyDeviceRunner();
  PtyDeviceRunner(const PtyDeviceRunner&) = delete;
  PtyDeviceRunner& operator=(const PtyDeviceRunner&) = delete;

  void start();
  void stop();  ///< joins the thread; idempotent
  const std::string& slavePath() const { return pty_.slavePath(); }

  /// Runs fn(device) under the device lock (from any thread) and wakes the loop so that new
  /// output or events are picked up at once. Used for reset hooks and cross-device queries.
  template <class F>
  auto withDevice(F&& fn) {
    struct Waker {
      PtyDeviceRunner* r;
      ~Waker() { r->wake(); }
    } waker{this};
    std::lock_guard<std::mutex> lock(mutex_);
    return fn(device_);
  }

  /// Runs fn(device) under the device lock without waking the loop (read-only queries).
  template <class F>
  auto peekDevice(F&& fn) {
    std::lock_guard<std::mutex> lock(mutex_);
    return fn(device_);
  }

  std::uint64_t bytesReceived() const { return bytes_in_.load(); }
  std::uint64_t bytesSent() const { return bytes_out_.load(); }
  std::uint64_t bytesDiscarded() const { return bytes_dropped_.load(); }
  bool hungUp() const { return hung_up_.load(); }

 private:
  void loop();
  void wake();

  SerialDevice& device_;
  const Clock& clock_;
  PtyRunnerOptions options_;
  PseudoTerminal pty_;
  std::mutex mutex_;  // guards device_
  int wake_fds_[2] = {-1, -1};
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> hung_up_{false};
  std::atomic<std::uint64_t> bytes_in_{0}, bytes_out_{0}, bytes_dropped_{0};
};

/// The robot's actual motion read from a VxmPair that a PtyDeviceRunner drives on another thread.
class LockedStageMotionSource final : public StageMotionSource {
 public:
  /// `runner` must drive `motion` (the VxmPair) and outlive this object.
  LockedStageMotionSource(PtyDeviceRunner& runner, const StageMotionSource& motion) : runner_(runner), motion_(motion) {}
  model::HandlePosition actualHandlePosition(double t_s) const override {
    return runner_.peekDevice([&](SerialDevice&) { return motion_.actualHandlePosition(t_s); });
  }
  double actualMotorSteps(model::Axis axis, double t_s) const override {
    return runner_.peekDevice([&](SerialDevice&) { return motion_.actualMotorSteps(axis, t_s); });
  }

 private:
  PtyDeviceRunner& runner_;
  const StageMotionSource& motion_;
};

}  // namespace cathnav::sim
