// Novint Falcon packet codec for the firmware that ships with Novint's SDK. Format facts from
// libnifalcon (FalconFirmwareNovintSDK.h/.cpp, FalconFirmware.h); see falcon.hpp for a summary.
//
// Where libnifalcon's prose and its code disagree, the code is followed, because it is what has
// been driving real Falcons: the prose lists the LED/homing bits of byte 13 as red 0x02,
// green 0x04, blue 0x08, homing 0x10, but the code sends homing as 0x01 and the LED enum is
// green 0x02, blue 0x04, red 0x08; and its worked decoding example is not self-consistent, while
// the code reads the four nibbles least significant first into a signed 16-bit value.
#include <string>

#include "cathnav/devices/falcon.hpp"

namespace cathnav::devices {

namespace {

constexpr std::uint8_t kStart = '<';
constexpr std::uint8_t kEnd = '>';
constexpr std::uint8_t kOffset = 0x41;  // 'A': every payload byte is value + 0x41
constexpr std::uint8_t kLedMask = kFalconLedGreen | kFalconLedBlue | kFalconLedRed;

std::string hexByte(std::uint8_t b) {
  static const char* digits = "0123456789abcdef";
  std::string s = "0x";
  s += digits[b >> 4];
  s += digits[b & 0x0f];
  return s;
}

// Bytes 1..12 and 14 carry one nibble each, so the firmware only sends 'A'..'P'.
bool isNibbleByte(std::uint8_t b) { return b >= kOffset && b <= kOffset + 0x0f; }

}  // namespace

FalconPacket encodeFalconCommand(const FalconCommand& command) {
  if ((command.leds & ~kLedMask) != 0) {
    throw std::invalid_argument("Falcon command: LED mask " + hexByte(command.leds) +
                                " has bits other than green 0x02, blue 0x04, red 0x08");
  }
  FalconPacket p{};
  p[0] = kStart;
  for (int leg = 0; leg < 3; ++leg) {
    // Two's complement bit pattern of the signed torque, one nibble per byte, low nibble first.
    const auto bits = static_cast<std::uint16_t>(command.torque[static_cast<std::size_t>(leg)]);
    for (int n = 0; n < 4; ++n) {
      p[static_cast<std::size_t>(1 + 4 * leg + n)] = static_cast<std::uint8_t>(((bits >> (4 * n)) & 0x0fu) + kOffset);
    }
  }
  const std::uint8_t control = static_cast<std::uint8_t>(command.leds | (command.homing ? kFalconHomingBit : 0));
  p[13] = static_cast<std::uint8_t>(control + kOffset);
  p[14] = kOffset;
  p[15] = kEnd;
  return p;
}

FalconReport decodeFalconReport(const std::uint8_t* bytes, std::size_t size) {
  if (bytes == nullptr && size != 0) throw FalconPacketError("Falcon report: null buffer");
  if (size != kFalconPacketSize) {
    throw FalconPacketError("Falcon report: " + std::to_string(size) + " bytes, a frame is exactly 16");
  }
  if (bytes[0] != kStart) throw FalconPacketError("Falcon report: byte 0 is " + hexByte(bytes[0]) + ", expected '<'");
  if (bytes[15] != kEnd) throw FalconPacketError("Falcon report: byte 15 is " + hexByte(bytes[15]) + ", expected '>'");
  for (std::size_t i = 1; i <= 12; ++i) {
    if (!isNibbleByte(bytes[i])) {
      throw FalconPacketError("Falcon report: encoder byte " + std::to_string(i) + " is " + hexByte(bytes[i]) +
                              ", outside 'A'..'P'");
    }
  }
  // Byte 13 holds buttons (bits 0-3) and homed flags (bits 4-6) above the offset, so it can
  // exceed 'P'; only a value below the offset cannot come from the firmware.
  if (bytes[13] < kOffset) {
    throw FalconPacketError("Falcon report: status byte 13 is " + hexByte(bytes[13]) + ", below 'A'");
  }
  FalconReport r;
  for (int leg = 0; leg < 3; ++leg) {
    std::uint16_t bits = 0;
    for (int n = 0; n < 4; ++n) {
      const std::uint8_t nibble = static_cast<std::uint8_t>(bytes[1 + 4 * leg + n] - kOffset);
      bits = static_cast<std::uint16_t>(bits | (static_cast<std::uint16_t>(nibble) << (4 * n)));
    }
    // The wire carries a signed 16-bit count; reinterpret the bit pattern without relying on
    // implementation-defined narrowing.
    const int value = bits >= 0x8000u ? static_cast<int>(bits) - 0x10000 : static_cast<int>(bits);
    r.encoder[static_cast<std::size_t>(leg)] = static_cast<std::int16_t>(value);
  }
  const std::uint8_t status = static_cast<std::uint8_t>(bytes[13] - kOffset);
  r.buttons = static_cast<std::uint8_t>(status & 0x0fu);
  r.homed = static_cast<std::uint8_t>((status >> 4) & 0x07u);
  return r;
}

FalconReport decodeFalconReport(const FalconPacket& packet) { return decodeFalconReport(packet.data(), packet.size()); }

std::optional<FalconReport> FalconReportStream::feed(const std::uint8_t* bytes, std::size_t size) {
  std::optional<FalconReport> newest;
  if (bytes == nullptr) return newest;
  for (std::size_t i = 0; i < size; ++i) {
    const std::uint8_t b = bytes[i];
    if (pending_.empty()) {
      if (b == kStart) pending_.push_back(b);  // anything between frames is skipped
      continue;
    }
    pending_.push_back(b);
    if (pending_.size() < kFalconPacketSize) continue;
    try {
      newest = decodeFalconReport(pending_.data(), pending_.size());
      ++reports_;
      pending_.clear();
    } catch (const FalconPacketError&) {
      ++malformed_;
      // Resynchronise on the next '<' inside the rejected candidate, so a frame that started in
      // the middle of a damaged one is not lost.
      std::size_t next = 1;
      while (next < pending_.size() && pending_[next] != kStart) ++next;
      pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(next));
      // The remaining bytes are fewer than 16, so the loop simply continues appending.
    }
  }
  return newest;
}

}  // namespace cathnav::devices
