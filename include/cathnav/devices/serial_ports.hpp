#pragma once
// The serial ports a user can pick from (the console's connection dialog): what udev made of
// the USB-serial adapters and on-board ports. The Aurora's SCU and the VXM's USB cable both
// appear as USB-serial devices; their /dev/ttyUSB numbers change with the plugging order, the
// /dev/serial/by-id names do not.
#include <string>
#include <vector>

namespace cathnav::devices {

/// Under `dev_root` (normally /dev): every entry of serial/by-id (sorted, these first: stable
/// names), then every ttyUSB*, ttyACM* and ttyS* device node (by kind, then by number). A
/// missing directory lists nothing; nothing is opened.
std::vector<std::string> listSerialPorts(const std::string& dev_root = "/dev");

}  // namespace cathnav::devices
