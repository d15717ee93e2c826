#include "cathnav/devices/input3d.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "cathnav/common/clock.hpp"

#if defined(CATHNAV_HAVE_SPNAV) && __has_include(<spnav.h>)
#include <spnav.h>
#define CATHNAV_SPNAV 1
#else
#define CATHNAV_SPNAV 0
#endif

namespace cathnav::devices {

double normalizeSpaceNavigatorAxis(int raw, int full_scale, int dead_band) {
  if (full_scale <= 0 || dead_band < 0 || dead_band >= full_scale) throw std::invalid_argument("SpaceNavigator scale: need 0 <= dead_band < full_scale");
  const int magnitude = std::abs(raw);
  if (magnitude <= dead_band) return 0.0;
  const double v = static_cast<double>(magnitude - dead_band) / static_cast<double>(full_scale - dead_band);
  return std::clamp(raw < 0 ? -v : v, -1.0, 1.0);
}

#if CATHNAV_SPNAV

namespace {

class SpaceNavigatorInput final : public Input3dDevice {
 public:
  explicit SpaceNavigatorInput(const Clock& clock) : clock_(clock) {
    // libspnav 1.0 connects to spacenavd's socket at this fixed path. Looking first spares the
    // library's failing open, which leaks its connection record (found by LeakSanitizer).
    if (!std::filesystem::exists(kSpacenavdSocket)) {
      throw std::runtime_error(std::string("SpaceNavigator: spacenavd is not running (no ") + kSpacenavdSocket + ")");
    }
    if (spnav_open() == -1) throw std::runtime_error("SpaceNavigator: no spacenavd answered (is the daemon running?)");
  }
  static constexpr const char* kSpacenavdSocket = "/var/run/spnav.sock";
  ~SpaceNavigatorInput() override { spnav_close(); }
  std::string name() const override { return "SpaceNavigator (libspnav)"; }
  Input3dKind kind() const override { return Input3dKind::Rate; }

  std::optional<Input3dSample> poll() override {
    spnav_event ev;
    while (spnav_poll_event(&ev) != 0) {
      if (ev.type == SPNAV_EVENT_MOTION) {
        latest_.value = Eigen::Vector3d(normalizeSpaceNavigatorAxis(ev.motion.x), normalizeSpaceNavigatorAxis(ev.motion.y),
                                        normalizeSpaceNavigatorAxis(ev.motion.z));
        have_ = true;
      } else if (ev.type == SPNAV_EVENT_BUTTON && ev.button.bnum >= 0 && ev.button.bnum < 32) {
        const std::uint32_t bit = 1u << static_cast<unsigned>(ev.button.bnum);
        latest_.buttons = ev.button.press ? (latest_.buttons | bit) : (latest_.buttons & ~bit);
        have_ = true;
      }
      latest_.host_time_s = clock_.now_s();
    }
    if (!have_) return std::nullopt;
    return latest_;
  }

 private:
  const Clock& clock_;
  Input3dSample latest_;
  bool have_ = false;
};

}  // namespace

bool spaceNavigatorAvailable() { return true; }
std::unique_ptr<Input3dDevice> openSpaceNavigator(const Clock& clock) { return std::make_unique<SpaceNavigatorInput>(clock); }

#else

bool spaceNavigatorAvailable() { return false; }
std::unique_ptr<Input3dDevice> openSpaceNavigator(const Clock&) {
  throw std::runtime_error("SpaceNavigator: CathNav was built without libspnav (install libspnav-dev and libx11-dev, reconfigure)");
}

#endif

}  // namespace cathnav::devices
