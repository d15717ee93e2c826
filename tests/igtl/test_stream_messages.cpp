// What is streamed per tracker frame: the key frames of Alg 3.3 in the Aurora frame, named the
// SlicerIGT way, and the navigator's state as STATUS text.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include <igtlMessageHeader.h>
#include <igtlTransformMessage.h>

#include "cathnav/igtl/stream_messages.hpp"
#include "igtl/igtl_test_client.hpp"

using namespace cathnav;
namespace cig = cathnav::igtl;
using ::testing::HasSubstr;

namespace {

app::SensorReading reading(const Eigen::Vector3d& p, const Eigen::Quaterniond& q, app::SensorStatus status = app::SensorStatus::Ok) {
  app::SensorReading r;
  r.status = status;
  r.pose.position_mm = p;
  r.pose.orientation = q;
  return r;
}

app::PoseFrame frame() {
  app::PoseFrame f;
  f.received_s = 100.25;
  f.frame_number = 7;
  f.sensor(app::SensorRole::Base) = reading({10, 20, -150}, Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX())));
  f.sensor(app::SensorRole::Tip) = reading({15, 30, -120}, Eigen::Quaterniond(Eigen::AngleAxisd(-0.7, Eigen::Vector3d(0, 1, 1).normalized())));
  f.sensor(app::SensorRole::Reference) = reading({40, 0, -100}, Eigen::Quaterniond::Identity());
  return f;
}

const cig::StreamedTransform* find(const std::vector<cig::StreamedTransform>& v, const std::string& name) {
  for (const auto& t : v) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

}  // namespace

TEST(StreamedTransforms, KeyPointsAreTheCoilPosesPlusTheirCalibrationVectors) {
  const auto f = frame();
  const auto v = cig::testing::shaftCalibration();
  const auto out = cig::streamedTransforms(f, v);
  ASSERT_EQ(out.size(), 4u);
  const auto& tip = f.sensor(app::SensorRole::Tip).pose;
  const auto& base = f.sensor(app::SensorRole::Base).pose;
  const Eigen::Matrix3d R_tip = tip.orientation.toRotationMatrix();
  const Eigen::Matrix3d R_base = base.orientation.toRotationMatrix();

  const auto* o6 = find(out, "TipToTracker");
  ASSERT_NE(o6, nullptr);
  EXPECT_NEAR((o6->T_tracker_frame.translation() - (tip.position_mm + R_tip * v.v6_sensor)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((o6->T_tracker_frame.linear() - R_tip).norm(), 0.0, 1e-12);
  const auto* o4 = find(out, "BendToTracker");
  ASSERT_NE(o4, nullptr);
  EXPECT_NEAR((o4->T_tracker_frame.translation() - (tip.position_mm + R_tip * v.v4_sensor)).norm(), 0.0, 1e-12);
  // O4 and O6 are 13 mm apart on the rigid tip (|v6 − v4|): a check independent of the formula.
  EXPECT_NEAR((o6->T_tracker_frame.translation() - o4->T_tracker_frame.translation()).norm(), 13.0, 1e-12);
  const auto* o1 = find(out, "BaseToTracker");
  ASSERT_NE(o1, nullptr);
  EXPECT_NEAR((o1->T_tracker_frame.translation() - (base.position_mm + R_base * v.v1_sensor)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((o1->T_tracker_frame.linear() - R_base).norm(), 0.0, 1e-12);
  const auto* ref = find(out, "ReferenceToTracker");
  ASSERT_NE(ref, nullptr);
  EXPECT_NEAR((ref->T_tracker_frame.translation() - Eigen::Vector3d(40, 0, -100)).norm(), 0.0, 1e-12);
}

TEST(StreamedTransforms, ACoilWithoutAPoseContributesNothing) {
  auto f = frame();
  f.sensor(app::SensorRole::Tip).status = app::SensorStatus::Missing;
  f.sensor(app::SensorRole::Reference).status = app::SensorStatus::OutOfVolume;
  const auto out = cig::streamedTransforms(f, cig::testing::shaftCalibration());
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].name, "BaseToTracker");
}

TEST(StreamMessages, APackedTransformUnpacksInTheLibraryToTheSameMatrixAndTime) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-12.345, 67.891, -150.5);
  const double t = 1765500000.123456;
  const cig::Bytes b = cig::packTransform("TipToTracker", T, t);
  ASSERT_EQ(b.size(), 58u + 48u);

  auto header = ::igtl::MessageHeader::New();
  header->InitPack();
  std::memcpy(header->GetPackPointer(), b.data(), 58);
  header->Unpack();
  EXPECT_STREQ(header->GetDeviceType(), "TRANSFORM");
  EXPECT_STREQ(header->GetDeviceName(), "TipToTracker");
  auto m = ::igtl::TransformMessage::New();
  m->SetMessageHeader(header);
  m->AllocatePack();
  std::memcpy(m->GetPackBodyPointer(), b.data() + 58, 48);
  ASSERT_NE(m->Unpack(1) & ::igtl::MessageHeader::UNPACK_BODY, 0) << "CRC";
  ::igtl::Matrix4x4 M;
  m->GetMatrix(M);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(M[r][c], T.matrix()(r, c), 2e-5 * (c == 3 ? 200.0 : 1.0)) << r << "," << c;
  }
  unsigned int sec = 0, frac = 0;
  m->GetTimeStamp(&sec, &frac);
  EXPECT_NEAR(cig::fromWireTime(sec, frac), t, 1e-6);
}

TEST(StreamMessages, WireTimeRoundTripsToTheNanosecond) {
  for (double t : {1.0, 1765500000.5, 1765500000.999999999, 123.000000001}) {
    const auto w = cig::wireTime(t);
    // The fraction resolves 2^-32 s; a double near 1.8e9 s only 2.4e-7 s.
    EXPECT_NEAR(cig::fromWireTime(w.seconds, w.fraction), t, 1e-9 + 4.0 * t * 2.3e-16) << t;
  }
}

TEST(StreamMessages, StatusTextNamesNavigatorAndSafetyStateAndFaultIsAnError) {
  app::ControlStatus s;
  s.nav.state = control::NavState::Navigating;
  s.nav.mode = control::NavMode::Automatic;
  s.safety = app::SafetyState::Normal;
  auto t = cig::navigatorStatusText(s);
  EXPECT_EQ(t.code, 1);
  EXPECT_EQ(t.subcode, static_cast<std::int64_t>(control::NavState::Navigating));
  EXPECT_EQ(t.error_name, control::navStateName(control::NavState::Navigating));
  EXPECT_THAT(t.status, HasSubstr("mode automatic"));
  s.safety = app::SafetyState::Fault;
  s.safety_reason = "tracker down";
  t = cig::navigatorStatusText(s);
  EXPECT_EQ(t.code, 2);
  EXPECT_THAT(t.status, HasSubstr("tracker down"));
}
