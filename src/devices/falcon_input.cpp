// Novint Falcon over libftdi1. The USB identity, serial settings and the firmware-upload
// handshake are those libnifalcon uses with libftdi (FalconComm.h, FalconCommLibFTDI.cpp,
// FalconFirmware.cpp); the I/O pattern (one 16-byte command answered by one 16-byte report) is
// that of its FalconFirmwareNovintSDK. CathNav never drives the motors: every command carries
// zero torque.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cathnav/devices/falcon.hpp"

#if defined(CATHNAV_HAVE_FTDI) && __has_include(<libftdi1/ftdi.h>)
#include <libftdi1/ftdi.h>
#define CATHNAV_FTDI 1
#elif defined(CATHNAV_HAVE_FTDI) && __has_include(<ftdi.h>)
#include <ftdi.h>
#define CATHNAV_FTDI 1
#else
#define CATHNAV_FTDI 0
#endif

namespace cathnav::devices {

#if CATHNAV_FTDI

namespace {

// The firmware is read before any USB work so that a missing file is reported as such, with
// or without a Falcon attached.
std::vector<std::uint8_t> readFirmware(const std::string& path) {
  const std::string hint =
      " (Novint's Falcon firmware cannot be distributed with CathNav; pass the path of the firmware file"
      " that comes with Novint's SDK or driver, e.g. its test or nVent firmware .bin)";
  if (path.empty()) throw std::runtime_error("Novint Falcon: no firmware file given" + hint);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("Novint Falcon: cannot read firmware file '" + path + "'" + hint);
  std::vector<std::uint8_t> blob((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (blob.empty()) throw std::runtime_error("Novint Falcon: firmware file '" + path + "' is empty" + hint);
  return blob;
}

constexpr int kVendorId = 0x0403;   // FTDI
constexpr int kProductId = 0xCB48;  // Novint Falcon
constexpr int kFirmwareBlock = 128;  // upload block, echoed back by the boot loader
constexpr double kReplyTimeoutS = 0.1;  // re-send a command when no report came back in this time
constexpr int kMaxFailedReads = 3;      // consecutive failed USB reads before poll() gives up

class NovintFalconInput final : public Input3dDevice {
 public:
  NovintFalconInput(const Clock& clock, const std::string& firmware_path) : clock_(clock) {
    const std::vector<std::uint8_t> firmware = readFirmware(firmware_path);
    ctx_ = ftdi_new();
    if (ctx_ == nullptr) {
      throw std::runtime_error("Novint Falcon: no Novint Falcon found: libftdi could not initialise libusb (no USB access?)");
    }
    const int rc = ftdi_usb_open(ctx_, kVendorId, kProductId);
    if (rc < 0) {
      const std::string why = ftdi_get_error_string(ctx_);
      ftdi_free(ctx_);
      ctx_ = nullptr;
      if (rc == -3 || rc == -12) {  // libftdi: device not found / USB device list unavailable
        throw std::runtime_error("Novint Falcon: no Novint Falcon found (USB 0403:cb48: " + why + "); is it plugged in and powered?");
      }
      throw std::runtime_error("Novint Falcon: cannot open USB 0403:cb48 (" + why +
                               "); check permissions (a udev rule for the device) and that no other driver holds it");
    }
    try {
      // libnifalcon retries the upload (FalconFirmware::loadFirmware(retries)): the boot loader
      // occasionally misses the greeting right after a reset.
      constexpr int kUploadAttempts = 3;
      for (int attempt = 1;; ++attempt) {
        try {
          uploadFirmware(firmware);
          break;
        } catch (const std::runtime_error&) {
          if (attempt == kUploadAttempts) throw;
        }
      }
      enterNormalMode();
    } catch (...) {
      ftdi_usb_close(ctx_);
      ftdi_free(ctx_);
      ctx_ = nullptr;
      throw;
    }
  }

  ~NovintFalconInput() override {
    if (ctx_ == nullptr) return;
    // Leave the LEDs off and the torques at zero.
    const FalconPacket off = encodeFalconCommand(FalconCommand{});
    ftdi_write_data(ctx_, off.data(), static_cast<int>(off.size()));
    ftdi_usb_close(ctx_);
    ftdi_free(ctx_);
  }

  NovintFalconInput(const NovintFalconInput&) = delete;
  NovintFalconInput& operator=(const NovintFalconInput&) = delete;

  std::string name() const override { return "Novint Falcon (libftdi)"; }
  Input3dKind kind() const override { return Input3dKind::Position; }

  std::optional<Input3dSample> poll() override {
    // Drain what has arrived. With the latency timer at 1 ms and a short USB timeout each read
    // returns at once, empty when nothing is pending.
    std::uint8_t buf[256];
    for (int reads = 0; reads < 8; ++reads) {
      const int n = ftdi_read_data(ctx_, buf, static_cast<int>(sizeof buf));
      if (n < 0) {
        // libftdi reports a USB timeout like any other failure; one can happen under load, a
        // run of them means the device is gone.
        if (++failed_reads_ >= kMaxFailedReads) {
          throw std::runtime_error(std::string("Novint Falcon: USB reads keep failing, device gone? (") + ftdi_get_error_string(ctx_) + ")");
        }
        break;
      }
      failed_reads_ = 0;
      if (n == 0) break;
      if (const std::optional<FalconReport> r = stream_.feed(buf, static_cast<std::size_t>(n))) {
        awaiting_reply_ = false;
        accept(*r);
      }
      if (n < static_cast<int>(sizeof buf)) break;
    }
    const double now = clock_.now_s();
    if (!awaiting_reply_ || now - last_write_s_ > kReplyTimeoutS) {
      FalconCommand cmd;  // zero torque, always
      cmd.homing = true;  // the firmware reports absolute counts only once homed
      cmd.leds = homed_ ? kFalconLedGreen : kFalconLedRed;
      const FalconPacket p = encodeFalconCommand(cmd);
      const int w = ftdi_write_data(ctx_, p.data(), static_cast<int>(p.size()));
      if (w < 0) throw std::runtime_error(std::string("Novint Falcon: USB write failed, device gone? (") + ftdi_get_error_string(ctx_) + ")");
      awaiting_reply_ = true;
      last_write_s_ = now;
    }
    return latest_;
  }

 private:
  void check(int rc, const char* what) {
    if (rc < 0) throw std::runtime_error(std::string("Novint Falcon: ") + what + " failed (" + ftdi_get_error_string(ctx_) + ")");
  }

  // Blocking read of exactly `size` bytes, for the upload only; gives up after `timeout_s`.
  void readExactly(std::uint8_t* out, int size, double timeout_s, const char* what) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int got = 0;
    while (got < size) {
      const int n = ftdi_read_data(ctx_, out + got, size - got);
      check(n, what);
      got += n;
      if (got < size && std::chrono::steady_clock::now() > deadline) {
        throw std::runtime_error(std::string("Novint Falcon: ") + what + ": got " + std::to_string(got) + " of " +
                                 std::to_string(size) + " bytes before the timeout");
      }
    }
  }

  void writeAll(const std::uint8_t* data, int size, const char* what) {
    const int n = ftdi_write_data(ctx_, data, size);
    check(n, what);
    if (n != size) throw std::runtime_error(std::string("Novint Falcon: ") + what + ": short write");
  }

  // libnifalcon's boot-loader entry and upload, step by step.
  void uploadFirmware(const std::vector<std::uint8_t>& firmware) {
    check(ftdi_tcioflush(ctx_), "flushing buffers");
    check(ftdi_usb_reset(ctx_), "USB reset");
    check(ftdi_set_latency_timer(ctx_, 16), "setting the latency timer to 16 ms");  // the echo checks need it
    check(ftdi_set_baudrate(ctx_, 9600), "setting 9600 baud");
    check(ftdi_set_line_property(ctx_, BITS_8, STOP_BIT_1, NONE), "setting 8N1");
    check(ftdi_setflowctrl(ctx_, SIO_DISABLE_FLOW_CTRL), "disabling flow control");
    check(ftdi_setrts(ctx_, 0), "RTS low");
    check(ftdi_setdtr(ctx_, 0), "DTR low");
    check(ftdi_setdtr(ctx_, 1), "DTR high");
    const std::uint8_t hello[3] = {0x0a, 0x43, 0x0d};
    writeAll(hello, 3, "boot-loader greeting");
    std::uint8_t reply[kFirmwareBlock];
    readExactly(reply, 4, 1.0, "boot-loader greeting reply");
    check(ftdi_setdtr(ctx_, 0), "DTR low");
    check(ftdi_set_baudrate(ctx_, 140000), "setting the upload rate 140000 baud");
    const std::uint8_t go[1] = {0x41};
    writeAll(go, 1, "upload start");
    readExactly(reply, 2, 1.0, "upload start reply");
    for (std::size_t offset = 0; offset < firmware.size(); offset += kFirmwareBlock) {
      const int n = static_cast<int>(std::min<std::size_t>(kFirmwareBlock, firmware.size() - offset));
      writeAll(firmware.data() + offset, n, "firmware upload");
      readExactly(reply, n, 1.0, "firmware echo");
      for (int i = 0; i < n; ++i) {
        if (reply[i] != firmware[offset + static_cast<std::size_t>(i)]) {
          throw std::runtime_error("Novint Falcon: firmware echo differs at byte " + std::to_string(offset + static_cast<std::size_t>(i)) +
                                   "; is the file a Falcon firmware?");
        }
      }
    }
  }

  void enterNormalMode() {
    check(ftdi_set_latency_timer(ctx_, 1), "setting the latency timer to 1 ms");
    check(ftdi_set_baudrate(ctx_, 1456312), "setting 1456312 baud");
    check(ftdi_tcioflush(ctx_), "flushing buffers");
    // The FTDI chip answers every bulk read within its latency timer (1 ms), with status bytes
    // only when idle, so reads return at once; the timeout only bounds a stalled bus.
    ctx_->usb_read_timeout = 20;  // ms
  }

  void accept(const FalconReport& r) {
    homed_ = r.allHomed();
    if (!homed_) return;  // counts are relative to power-on until the firmware has homed them
    try {
      const FalconWorkspace ws = falconWorkspace();
      const Eigen::Vector3d start = have_position_ ? last_position_mm_ : ws.centre_mm;
      last_position_mm_ = falconForwardKinematics(falconJointAngles(r.encoder), start);
      have_position_ = true;
      Input3dSample s;
      s.value = last_position_mm_ - ws.centre_mm;
      s.buttons = r.buttons;
      s.host_time_s = clock_.now_s();
      latest_ = s;
    } catch (const FalconKinematicsError&) {
      // Counts the mechanism cannot produce (a corrupted report); the previous sample stands.
    }
  }

  const Clock& clock_;
  ftdi_context* ctx_ = nullptr;
  FalconReportStream stream_;
  std::optional<Input3dSample> latest_;
  Eigen::Vector3d last_position_mm_ = Eigen::Vector3d::Zero();
  bool have_position_ = false;
  bool homed_ = false;
  bool awaiting_reply_ = false;
  int failed_reads_ = 0;
  double last_write_s_ = 0.0;
};

}  // namespace

bool novintFalconAvailable() { return true; }

bool novintFalconAttached() {
  ftdi_context* ctx = ftdi_new();
  if (ctx == nullptr) return false;
  ftdi_device_list* list = nullptr;
  const int count = ftdi_usb_find_all(ctx, &list, kVendorId, kProductId);
  if (list != nullptr) ftdi_list_free(&list);
  ftdi_free(ctx);
  return count > 0;
}

std::unique_ptr<Input3dDevice> openNovintFalcon(const Clock& clock, const std::string& firmware_path) {
  return std::make_unique<NovintFalconInput>(clock, firmware_path);
}

#else

bool novintFalconAvailable() { return false; }
bool novintFalconAttached() { return false; }

std::unique_ptr<Input3dDevice> openNovintFalcon(const Clock&, const std::string&) {
  throw std::runtime_error("Novint Falcon: CathNav was built without libftdi1 (install libftdi1-dev, reconfigure)");
}

#endif

}  // namespace cathnav::devices
