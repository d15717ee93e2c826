#include "cathnav/common/realtime.hpp"
#include "cathnav/sim/pty_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <system_error>

namespace cathnav::sim {
namespace {

[[noreturn]] void throwErrno(const std::string& what) { throw std::system_error(errno, std::generic_category(), what); }

int speedToBaud(speed_t s) {
  switch (s) {
    case B1200: return 1200;
    case B2400: return 2400;
    case B4800: return 4800;
    case B9600: return 9600;
    case B19200: return 19200;
    case B38400: return 38400;
    case B57600: return 57600;
    case B115200: return 115200;
    case B230400: return 230400;
    case B460800: return 460800;
    case B921600: return 921600;
    default: return 0;
  }
}

// What a receiver makes of bytes sent at the wrong rate: deterministic garbage, never the byte.
char misframed(char c) { return static_cast<char>(static_cast<unsigned char>(c) ^ 0xA5u); }

}  // namespace

PseudoTerminal::PseudoTerminal() {
  master_fd_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master_fd_ < 0) throwErrno("posix_openpt");
  if (::grantpt(master_fd_) != 0 || ::unlockpt(master_fd_) != 0) {
    const int e = errno;
    ::close(master_fd_);
    errno = e;
    throwErrno("grantpt/unlockpt");
  }
  char name[128];
  if (::ptsname_r(master_fd_, name, sizeof name) != 0) {
    const int e = errno;
    ::close(master_fd_);
    errno = e;
    throwErrno("ptsname_r");
  }
  slave_path_ = name;
  slave_fd_ = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave_fd_ < 0) {
    const int e = errno;
    ::close(master_fd_);
    errno = e;
    throwErrno("open " + slave_path_);
  }
  termios tio{};
  if (::tcgetattr(slave_fd_, &tio) != 0) throwErrno("tcgetattr " + slave_path_);
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
  ::cfsetispeed(&tio, B9600);
  ::cfsetospeed(&tio, B9600);
  if (::tcsetattr(slave_fd_, TCSANOW, &tio) != 0) throwErrno("tcsetattr " + slave_path_);
  const int flags = ::fcntl(master_fd_, F_GETFL);
  if (flags < 0 || ::fcntl(master_fd_, F_SETFL, flags | O_NONBLOCK) != 0) throwErrno("fcntl master");
  ::fcntl(master_fd_, F_SETFD, FD_CLOEXEC);
}

PseudoTerminal::~PseudoTerminal() { close(); }

void PseudoTerminal::close() {
  if (slave_fd_ >= 0) ::close(slave_fd_);
  if (master_fd_ >= 0) ::close(master_fd_);
  slave_fd_ = master_fd_ = -1;
}

int PseudoTerminal::hostBaud() const {
  if (slave_fd_ < 0) return 0;
  termios tio{};
  if (::tcgetattr(slave_fd_, &tio) != 0) return 0;
  return speedToBaud(::cfgetospeed(&tio));
}

PtyDeviceRunner::PtyDeviceRunner(SerialDevice& device, const Clock& clock, PtyRunnerOptions options)
    : device_(device), clock_(clock), options_(options) {
  if (::pipe2(wake_fds_, O_NONBLOCK | O_CLOEXEC) != 0) throwErrno("pipe2");
}

PtyDeviceRunner::~PtyDeviceRunner() {
  stop();
  for (int& fd : wake_fds_) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
}

void PtyDeviceRunner::start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] {
    (void)requestRealtimePriority(options_.realtime_priority);  // best effort: a refusal changes nothing else
    loop();
  });
}

void PtyDeviceRunner::stop() {
  if (!thread_.joinable()) return;
  stop_ = true;
  wake();
  thread_.join();
}

void PtyDeviceRunner::wake() {
  const char b = 1;
  // A full pipe already guarantees a wake-up; nothing to do on EAGAIN.
  [[maybe_unused]] const ssize_t n = ::write(wake_fds_[1], &b, 1);
}

void PtyDeviceRunner::loop() {
  std::string pending;  // device output not yet accepted by the pty
  char buf[4096];
  while (!stop_) {
    const double now = clock_.now_s();
    double next = kNever;
    bool closed = false;
    int device_baud = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending += device_.advance(now);
      next = device_.nextEventTime_s();
      closed = device_.lineClosed();
      device_baud = device_.baud();
    }
    if (closed && pty_.isOpen()) {
      // Published before the close: a client that sees the port vanish must also find it hung up.
      hung_up_ = true;
      pty_.close();  // the fault "close the line after T": the client sees the port vanish
      pending.clear();
    }
    const bool open = pty_.isOpen();
    const bool mismatch = open && options_.check_host_baud && device_baud > 0 && pty_.hostBaud() != device_baud;

    if (open && !pending.empty()) {
      if (mismatch) std::transform(pending.begin(), pending.end(), pending.begin(), misframed);
      const ssize_t n = ::write(pty_.masterFd(), pending.data(), pending.size());
      if (n > 0) {
        bytes_out_ += static_cast<std::uint64_t>(n);
        pending.erase(0, static_cast<std::size_t>(n));
      }
      if (pending.size() > options_.max_pending_out) {
        // Nobody reads: a real line loses these bytes as well.
        bytes_dropped_ += pending.size() - options_.max_pending_out;
        pending.erase(0, pending.size() - options_.max_pending_out);
      }
    }

    double wait_s = std::clamp(next - now, 0.0, options_.max_sleep_s);
    if (next > now) wait_s = std::max(wait_s, std::min(options_.min_output_wait_s, options_.max_sleep_s));
    if (!pending.empty()) wait_s = std::min(wait_s, 0.002);
    pollfd fds[2] = {{wake_fds_[0], POLLIN, 0}, {open ? pty_.masterFd() : -1, POLLIN, 0}};
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(wait_s);
    ts.tv_nsec = static_cast<long>((wait_s - std::floor(wait_s)) * 1e9);
    const int rc = ::ppoll(fds, 2, &ts, nullptr);
    if (rc < 0 && errno != EINTR) break;
    if (rc <= 0) continue;
    if (fds[0].revents & POLLIN) {
      while (::read(wake_fds_[0], buf, sizeof buf) > 0) {
      }
    }
    if (open && (fds[1].revents & POLLIN)) {
      const ssize_t n = ::read(pty_.masterFd(), buf, sizeof buf);
      if (n > 0) {
        std::string bytes(buf, static_cast<std::size_t>(n));
        bytes_in_ += static_cast<std::uint64_t>(n);
        if (options_.check_host_baud && device_baud > 0 && pty_.hostBaud() != device_baud) {
          std::transform(bytes.begin(), bytes.end(), bytes.begin(), misframed);
        }
        std::lock_guard<std::mutex> lock(mutex_);
        device_.feed(bytes, clock_.now_s());
      }
    }
  }
}

}  // namespace cathnav::sim
