#pragma once
// Numbers into text for log lines, session metadata and reports: one printf-style helper.
#include <cstdio>
#include <string>

namespace cathnav {

/// `v` through a printf `format` for one double. The default, "%.17g", reads back as the same
/// double (session metadata and requests that are parsed again); "%.3g" reads well in a log.
inline std::string formatNumber(double v, const char* format = "%.17g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace cathnav
