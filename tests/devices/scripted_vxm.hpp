#pragma once
// A small scripted VXM pair for driver unit tests. Each host write() is taken as one unit
// (a single-letter command or one whole "C,…,R" program), which is how VxmDriver writes.
// Motion takes 90 % of the trapezoidal estimate (the real VXM starts at its base speed);
// '^' is scheduled at the end of the run on the FakeLine's virtual clock. A test double
// written from the protocol notes, not the simulator's emulator.
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cathnav/devices/vxm_protocol.hpp"
#include "devices/fake_line.hpp"

namespace cathnav::devices::testing {

class ScriptedVxm {
 public:
  struct Motor {
    std::int64_t phys = 0;      ///< true position, steps
    std::int64_t offset = 0;    ///< register = phys − offset
    int speed = 2000;
    int accel = 2;
    std::int64_t minus_switch = -10'000'000;  ///< physical positions of the switches
    std::int64_t plus_switch = 10'000'000;
    bool switch_wired = true;   ///< false: seeking never finds it and '?' never shows it
    bool switch_in_query = true;  ///< false: the motor stops on the switch but '?' reads released
    /// A rotary stage's home switch (limit mode −2): one switch at home_switch, active within
    /// ±100 steps of it, ignored by normal moves, found by a seek from either side.
    bool rotary_home = false;
    std::int64_t home_switch = 0;
    std::int64_t reg() const { return phys - offset; }
  };
  std::array<Motor, 5> motors{};  ///< [1..4]
  bool online = false;
  bool slave_present = true;
  bool busy_at_start = false;     ///< a program from an earlier session is running
  bool frozen = false;            ///< runs never end by themselves
  bool answer_kill = true;
  bool report_limits = true;      ///< 'O' when a normal index runs into a switch
  /// The Stop input goes active while the next program is still on the wire: 0xCB 'S' reaches
  /// the host at once, and the program, whose R arrives after the stop, runs anyway.
  bool stop_input_before_next_run = false;
  bool silent = false;            ///< answers nothing at all
  std::vector<std::string> programs;
  std::vector<std::string> singles;
  double running_until_s = -1.0;

  void attach(FakeLine& line, VirtualClock& clock) {
    line_ = &line;
    clock_ = &clock;
    if (busy_at_start) running_until_s = 1e18;
  }

  void onWrite(std::string_view bytes) {
    const std::string w(bytes);
    if (silent) return;
    if (w.size() > 2 && w.rfind("C,", 0) == 0) {
      programs.push_back(w);
      if (stop_input_before_next_run) {
        stop_input_before_next_run = false;
        line_->deliver("\xCB" "S", 0.0005);
      }
      run(w.substr(2, w.size() - 4));  // strip "C," and ",R"
      return;
    }
    singles.push_back(w);
    const bool running = clock_->now_s() < running_until_s;
    if (w == "F") {
      online = true;
    } else if (w == "V") {
      line_->deliver(running ? "B" : (online ? "R" : "J"), 0.001);
    } else if (w == "X" || w == "Y" || w == "Z" || w == "T") {
      const int m = w == "X" ? 1 : w == "Y" ? 2 : w == "Z" ? 3 : 4;
      if (m >= 3 && !slave_present) {
        line_->deliver("\xCB" "B", 0.001);
        return;
      }
      char buf[32];
      const long v = static_cast<long>(motors[static_cast<std::size_t>(m)].reg());
      std::snprintf(buf, sizeof buf, "%c%07ld\r", v < 0 ? '-' : '+', v < 0 ? -v : v);
      line_->deliver(buf, 0.002);
    } else if (w == "?") {
      std::uint8_t bits = 0xFF;
      for (int m = 1; m <= 4; ++m) {
        const Motor& mo = motors[static_cast<std::size_t>(m)];
        if (!mo.switch_wired || !mo.switch_in_query) continue;
        if (mo.rotary_home) {
          if (std::llabs(mo.phys - mo.home_switch) <= 100) bits = static_cast<std::uint8_t>(bits & ~(3u << ((m - 1) * 2)));
          continue;
        }
        if (mo.phys <= mo.minus_switch) bits = static_cast<std::uint8_t>(bits & ~(1u << ((m - 1) * 2)));
        if (mo.phys >= mo.plus_switch) bits = static_cast<std::uint8_t>(bits & ~(1u << ((m - 1) * 2 + 1)));
      }
      line_->deliver(std::string(1, static_cast<char>(bits)), 0.001);
    } else if (w == "K") {
      if (!answer_kill) return;
      if (running) {
        line_->cancelPending();
        for (auto& [m, from, to] : moving_) {
          const double f = (clock_->now_s() - run_started_s_) / (running_until_s - run_started_s_);
          motors[static_cast<std::size_t>(m)].phys = from + static_cast<std::int64_t>((to - from) * std::min(1.0, std::max(0.0, f)));
        }
      }
      running_until_s = -1.0;
      line_->deliver("^", 0.001);
    }
  }

 private:
  struct Moving {
    int motor;
    std::int64_t from, to;
  };

  static std::vector<std::string> split(const std::string& text) {
    std::vector<std::string> out;
    std::string cur;
    int depth = 0;
    for (char c : text) {
      if (c == '(') ++depth;
      if (c == ')') --depth;
      if (c == ',' && depth == 0) {
        if (!cur.empty()) out.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    if (!cur.empty()) out.push_back(cur);
    return out;
  }

  /// Executes one index on the model; returns its duration.
  double index(const std::string& cmd, bool& limit) {
    const bool absolute = cmd.rfind("IA", 0) == 0;
    const std::size_t mpos = cmd.find('M');
    const int m = std::stoi(cmd.substr(absolute ? 2 : 1, mpos - (absolute ? 2 : 1)));
    const std::string value = cmd.substr(mpos + 1);
    Motor& mo = motors[static_cast<std::size_t>(m)];
    const std::int64_t from = mo.phys;
    std::int64_t to = from;
    if (absolute && value == "-0") {
      mo.offset = mo.phys;  // zero here, no motion
      return 0.0;
    }
    if (!absolute && (value == "0" || value == "-0")) {
      const bool plus = value == "0";
      if (!mo.switch_wired) {
        to = from + (plus ? 16'000'000 : -16'000'000);
      } else {
        to = mo.rotary_home ? mo.home_switch : (plus ? mo.plus_switch : mo.minus_switch);
      }
    } else {
      const std::int64_t x = std::stoll(value);
      to = absolute ? x + mo.offset : from + x;
      // A limit input stops an index that runs onto it in its direction of motion.
      if (report_limits && mo.switch_wired && !mo.rotary_home) {
        if (to > from && from < mo.plus_switch && to >= mo.plus_switch) {
          to = mo.plus_switch;
          limit = true;
        } else if (to < from && from > mo.minus_switch && to <= mo.minus_switch) {
          to = mo.minus_switch;
          limit = true;
        }
      }
    }
    moving_.push_back({m, from, to});
    mo.phys = to;
    return 0.9 * vxm::trapezoidMoveTime_s(to - from, mo.speed, mo.accel);
  }

  void run(const std::string& body) {
    moving_.clear();
    double total = 0.0;
    bool limit = false;
    for (const std::string& cmd : split(body)) {
      if (cmd.front() == 'S' || cmd.front() == 'A') {
        const std::size_t mpos = cmd.find('M');
        const int m = std::stoi(cmd.substr(1, mpos - 1));
        const int v = std::stoi(cmd.substr(mpos + 1));
        (cmd.front() == 'S' ? motors[static_cast<std::size_t>(m)].speed : motors[static_cast<std::size_t>(m)].accel) = v;
      } else if (cmd.front() == '(') {
        const auto inner = split(cmd.substr(1, cmd.size() - 2));
        double longest = 0.0;
        for (const auto& i : inner) longest = std::max(longest, index(i, limit));
        total += longest;
      } else {
        total += index(cmd, limit);
      }
    }
    run_started_s_ = clock_->now_s();
    running_until_s = run_started_s_ + total + 0.001;
    if (frozen) {
      running_until_s = 1e18;
      return;
    }
    if (limit) line_->deliver("O", total);
    line_->deliver("^", total + 0.001);
  }

  FakeLine* line_ = nullptr;
  VirtualClock* clock_ = nullptr;
  std::vector<Moving> moving_;
  double run_started_s_ = 0.0;
};

}  // namespace cathnav::devices::testing
