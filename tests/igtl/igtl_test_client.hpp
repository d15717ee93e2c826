#pragma once
// A client built on the OpenIGTLink library itself (its ClientSocket and message classes, the
// way Slicer-side tools read a stream), plus bounded condition polling for the tests.
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>
#include <igtlClientSocket.h>
#include <igtlMessageHeader.h>
#include <igtlStatusMessage.h>
#include <igtlTransformMessage.h>

#include "cathnav/model/calibration.hpp"

namespace cathnav::igtl::testing {

/// The calibration vectors the OpenIGTLink tests stream with (coils 1.65 mm off the shaft axis).
inline model::CalibrationVectors shaftCalibration() {
  model::CalibrationVectors v;
  v.v1_sensor = {0.0, -1.65, 4.0};
  v.v4_sensor = {0.0, -1.65, -4.0};
  v.v6_sensor = {0.0, -1.65, 9.0};
  return v;
}

/// Polls `done` every 2 ms until it holds or `timeout_s` passes; returns whether it held.
inline bool waitUntil(const std::function<bool()>& done, double timeout_s = 5.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

struct ReceivedMessage {
  std::string type;
  std::string device;
  double time_s = 0.0;
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Zero();  ///< TRANSFORM
  int status_code = 0;                               ///< STATUS
  std::int64_t status_subcode = 0;
  std::string status_error_name;
  std::string status_text;
  bool crc_ok = false;
};

class LibraryClient {
 public:
  bool connect(int port) {
    socket_ = ::igtl::ClientSocket::New();
    if (socket_->ConnectToServer("127.0.0.1", port) != 0) return false;
    socket_->SetReceiveTimeout(1000);
    return true;
  }
  void close() {
    if (socket_) socket_->CloseSocket();
  }
  bool sendBytes(const std::vector<std::uint8_t>& bytes) {
    return socket_->Send(bytes.data(), static_cast<int>(bytes.size())) != 0;
  }

  /// The next whole message, or nullopt if none arrives within `timeout_s` (or the server closed).
  std::optional<ReceivedMessage> receive(double timeout_s = 5.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    auto header = ::igtl::MessageHeader::New();
    header->InitPack();
    // The library's Receive: −1 on the socket's time-out (try again), 0 when the peer closed.
    int got = -1;
    while (got < 0) {
      got = socket_->Receive(header->GetPackPointer(), header->GetPackSize());
      if (got < 0 && std::chrono::steady_clock::now() > end) return std::nullopt;
    }
    if (got != header->GetPackSize()) return std::nullopt;
    header->Unpack();
    ReceivedMessage m;
    m.type = header->GetDeviceType();
    m.device = header->GetDeviceName();
    unsigned int sec = 0, frac = 0;
    header->GetTimeStamp(&sec, &frac);
    auto ts = ::igtl::TimeStamp::New();
    header->GetTimeStamp(ts);
    m.time_s = static_cast<double>(ts->GetSecond()) + static_cast<double>(ts->GetNanosecond()) * 1e-9;
    ::igtl::MessageBase::Pointer body;
    if (m.type == "TRANSFORM") {
      body = ::igtl::TransformMessage::New();
    } else if (m.type == "STATUS") {
      body = ::igtl::StatusMessage::New();
    } else {
      socket_->Skip(header->GetBodySizeToRead(), 1);
      return m;
    }
    body->SetMessageHeader(header);
    body->AllocatePack();
    if (body->GetPackBodySize() > 0 &&
        socket_->Receive(body->GetPackBodyPointer(), body->GetPackBodySize()) != body->GetPackBodySize()) {
      return std::nullopt;
    }
    m.crc_ok = (body->Unpack(1) & ::igtl::MessageHeader::UNPACK_BODY) != 0;
    if (m.type == "TRANSFORM") {
      ::igtl::Matrix4x4 M;
      static_cast<::igtl::TransformMessage*>(body.GetPointer())->GetMatrix(M);
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) m.matrix(r, c) = M[r][c];
      }
    } else {
      auto* s = static_cast<::igtl::StatusMessage*>(body.GetPointer());
      m.status_code = s->GetCode();
      m.status_subcode = s->GetSubCode();
      m.status_error_name = s->GetErrorName();
      m.status_text = s->GetStatusString();
    }
    return m;
  }

  /// Reads until a message of `type` named `device` arrives (others are skipped).
  std::optional<ReceivedMessage> receiveNamed(const std::string& type, const std::string& device, double timeout_s = 5.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      auto m = receive(timeout_s);
      if (!m) return std::nullopt;
      if (m->type == type && m->device == device) return m;
    }
    return std::nullopt;
  }

  /// True once the server has closed the connection (a read returns end of stream).
  bool serverClosed(double timeout_s = 5.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    std::uint8_t byte = 0;
    while (std::chrono::steady_clock::now() < end) {
      // 0: end of stream; −1: the time-out (EAGAIN) or a reset (the server closed with our
      // bytes unread); 1: a byte of the stream.
      const int n = socket_->Receive(&byte, 1);
      if (n == 0) return true;
      if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return true;
    }
    return false;
  }

 private:
  ::igtl::ClientSocket::Pointer socket_;
};

}  // namespace cathnav::igtl::testing
