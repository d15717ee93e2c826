// The OpenIGTLink server on real loopback sockets (an ephemeral port), read by a client built
// on the OpenIGTLink library. The frame and status buffers are the application's own buffer
// type, published by the test; the request sink records what would reach the navigator.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <mutex>

#include "cathnav/igtl/igtl_server.hpp"
#include "cathnav/igtl/message_handler.hpp"
#include "cathnav/igtl/stream_messages.hpp"
#include "igtl/igtl_test_client.hpp"

using namespace cathnav;
namespace cig = cathnav::igtl;
using cig::testing::LibraryClient;
using cig::testing::waitUntil;
using ::testing::HasSubstr;

namespace {

constexpr double kUnixMinusClock = 1765500000.0;

class RecordingSink {
 public:
  void operator()(const app::NavRequest& r) {
    std::lock_guard<std::mutex> lock(mutex_);
    requests_.push_back(r);
  }
  std::vector<app::NavRequest> requests() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return requests_;
  }
  std::size_t count() const { return requests().size(); }

 private:
  mutable std::mutex mutex_;
  std::vector<app::NavRequest> requests_;
};


app::PoseFrame frameWithTipAt(const Eigen::Vector3d& p, double t_s, std::uint32_t number) {
  app::PoseFrame f;
  f.received_s = t_s;
  f.frame_number = number;
  for (auto role : app::kAllSensorRoles) {
    auto& s = f.sensor(role);
    s.status = app::SensorStatus::Ok;
    s.pose.position_mm = p + Eigen::Vector3d(0, 0, -30.0 * static_cast<int>(role));
    s.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.25 * (1 + static_cast<int>(role)), Eigen::Vector3d(1, 2, 2).normalized()));
  }
  return f;
}

bool logHas(const app::FaultLog& log, app::EventCode code, const std::string& text) {
  for (const auto& e : log.since(0)) {
    if (e.code == code && e.message.find(text) != std::string::npos) return true;
  }
  return false;
}

struct ServerFixture : ::testing::Test {
  app::LatestValueBuffer<app::PoseFrame> frames;
  app::LatestValueBuffer<app::ControlStatus> status;
  app::FaultLog log{4096};
  SteadyClock clock;
  RecordingSink sink;
  std::unique_ptr<cig::IgtlServer> server;

  void SetUp() override {
    cig::IgtlServerOptions o;
    o.port = 0;
    o.unix_minus_clock_s = kUnixMinusClock;
    o.min_target_interval_s = 0.0;
    server = std::make_unique<cig::IgtlServer>(frames, status, cig::testing::shaftCalibration(),
                                                [this](const app::NavRequest& r) { sink(r); }, log, clock, o);
    server->start();
    ASSERT_GT(server->port(), 0);
  }
  void TearDown() override { server->stop(); }

  /// What the control thread would publish while automatic navigation may take a target.
  void publishControl(app::SafetyState safety = app::SafetyState::Normal, control::NavMode mode = control::NavMode::Automatic) {
    app::ControlStatus s;
    s.safety = safety;
    s.nav.mode = mode;
    status.publish(s);
  }

  void connect(LibraryClient& c, std::uint64_t expect_open) {
    ASSERT_TRUE(c.connect(server->port()));
    ASSERT_TRUE(waitUntil([&] { return server->counters().clients_open == expect_open; }));
  }
};

}  // namespace

TEST_F(ServerFixture, AClientReceivesTipToTrackerMatchingThePublishedFrameWithItsTimestamp) {
  LibraryClient client;
  connect(client, 1);
  const app::PoseFrame f = frameWithTipAt({12.0, -40.0, -110.0}, 321.125, 1);
  frames.publish(f);
  const auto m = client.receiveNamed("TRANSFORM", "TipToTracker");
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(m->crc_ok);
  const auto& tip = f.sensor(app::SensorRole::Tip).pose;
  const Eigen::Vector3d o6 = tip.position_mm + tip.orientation.toRotationMatrix() * cig::testing::shaftCalibration().v6_sensor;
  EXPECT_NEAR((m->matrix.block<3, 1>(0, 3) - o6).norm(), 0.0, 1e-3);  // float32 on the wire
  EXPECT_NEAR((m->matrix.block<3, 3>(0, 0) - tip.orientation.toRotationMatrix()).norm(), 0.0, 1e-6);
  EXPECT_NEAR(m->time_s, kUnixMinusClock + 321.125, 1e-6);
  // The other three frames of the same tracker frame follow.
  EXPECT_TRUE(client.receiveNamed("TRANSFORM", "BendToTracker").has_value());
  EXPECT_TRUE(client.receiveNamed("TRANSFORM", "BaseToTracker").has_value());
  EXPECT_TRUE(client.receiveNamed("TRANSFORM", "ReferenceToTracker").has_value());
}

TEST_F(ServerFixture, EveryNewFrameIsStreamedToSeveralClientsAtOnce) {
  LibraryClient a, b;
  connect(a, 1);
  connect(b, 2);
  for (std::uint32_t n = 1; n <= 5; ++n) {
    frames.publish(frameWithTipAt({1.0 * n, 0, -100}, 10.0 + n, n));
    for (LibraryClient* c : {&a, &b}) {
      const auto m = c->receiveNamed("TRANSFORM", "ReferenceToTracker");
      ASSERT_TRUE(m.has_value()) << "frame " << n;
      EXPECT_NEAR(m->matrix(0, 3), 1.0 * n, 1e-4);
      EXPECT_NEAR(m->time_s, kUnixMinusClock + 10.0 + n, 1e-6);
    }
  }
  EXPECT_EQ(server->counters().frames_streamed, 5u);
}

TEST_F(ServerFixture, TheNavigatorStateIsSentWhenItChangesAndToANewClientAtOnce) {
  LibraryClient client;
  connect(client, 1);
  app::ControlStatus s;
  s.nav.state = control::NavState::Navigating;
  s.nav.mode = control::NavMode::Automatic;
  status.publish(s);
  status.publish(s);  // unchanged: no second message
  s.nav.state = control::NavState::Holding;
  status.publish(s);
  auto m = client.receiveNamed("STATUS", "Navigator");
  ASSERT_TRUE(m.has_value());
  // Publications may coalesce between two polls; the last state always arrives.
  if (m->status_subcode != static_cast<std::int64_t>(control::NavState::Holding)) {
    EXPECT_EQ(m->status_subcode, static_cast<std::int64_t>(control::NavState::Navigating));
    m = client.receiveNamed("STATUS", "Navigator");
    ASSERT_TRUE(m.has_value());
  }
  EXPECT_EQ(m->status_subcode, static_cast<std::int64_t>(control::NavState::Holding));
  EXPECT_EQ(m->status_code, 1);
  EXPECT_THAT(m->status_text, HasSubstr("navigator Holding"));

  LibraryClient late;
  connect(late, 2);
  const auto first = late.receiveNamed("STATUS", "Navigator");
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->status_subcode, static_cast<std::int64_t>(control::NavState::Holding));
}

TEST_F(ServerFixture, APointTargetIsIgnoredWhileDisabledAndSubmittedAsATypedGoalWhenEnabled) {
  publishControl();
  LibraryClient client;
  connect(client, 1);
  ASSERT_FALSE(server->acceptTargets());
  ASSERT_TRUE(client.sendBytes(cig::packPoint("Target", {5.0, -25.0, -95.0}, 1.0)));
  ASSERT_TRUE(waitUntil([&] { return server->counters().messages_ignored == 1; }));
  EXPECT_TRUE(logHas(log, app::EventCode::NetworkMessageIgnored, "targets from network are disabled"));
  EXPECT_EQ(sink.count(), 0u);

  server->setAcceptTargets(true);
  ASSERT_TRUE(client.sendBytes(cig::packPoint("Target", {5.0, -25.0, -95.0}, 2.0)));
  ASSERT_TRUE(waitUntil([&] { return sink.count() == 1; }));
  const auto r = sink.requests().front();
  EXPECT_EQ(r.kind, app::NavRequest::Kind::AutomaticGoal);
  EXPECT_EQ(r.automatic.source, control::TargetSource::TypedPoint);
  EXPECT_FALSE(r.automatic.on_tissue);
  EXPECT_NEAR((r.automatic.target_tracker_mm - Eigen::Vector3d(5.0, -25.0, -95.0)).norm(), 0.0, 1e-5);
  EXPECT_TRUE(logHas(log, app::EventCode::NetworkTargetAccepted, "(5.00, -25.00, -95.00) mm"));

  // The same target again is not re-submitted; a moved one is.
  ASSERT_TRUE(client.sendBytes(cig::packPoint("Target", {5.0, -25.0, -95.0}, 3.0)));
  ASSERT_TRUE(client.sendBytes(cig::packPoint("TissueTarget", {6.0, -25.0, -95.0}, 4.0)));
  ASSERT_TRUE(waitUntil([&] { return sink.count() == 2; }));
  EXPECT_TRUE(sink.requests().back().automatic.on_tissue);
  EXPECT_EQ(server->counters().targets_submitted, 2u);
}

TEST_F(ServerFixture, AnEnabledTargetNeverEndsAStopNorSwitchesTheNavigatorsMode) {
  server->setAcceptTargets(true);
  LibraryClient client;
  connect(client, 1);
  publishControl(app::SafetyState::Stopped);
  ASSERT_TRUE(client.sendBytes(cig::packPoint("Target", {1.0, 2.0, -100.0}, 1.0)));
  ASSERT_TRUE(waitUntil([&] { return logHas(log, app::EventCode::NetworkMessageIgnored, "never ends a STOP"); }));
  publishControl(app::SafetyState::Normal, control::NavMode::Motorized);
  ASSERT_TRUE(client.sendBytes(cig::packPoint("Target", {1.0, 2.0, -101.0}, 2.0)));
  ASSERT_TRUE(waitUntil([&] { return logHas(log, app::EventCode::NetworkMessageIgnored, "not in automatic mode"); }));
  EXPECT_EQ(sink.count(), 0u);
  publishControl(app::SafetyState::Slowed, control::NavMode::Automatic);
  ASSERT_TRUE(client.sendBytes(cig::packPoint("Target", {1.0, 2.0, -102.0}, 3.0)));
  ASSERT_TRUE(waitUntil([&] { return sink.count() == 1; }));
}

TEST_F(ServerFixture, GarbageClosesThatConnectionCleanlyIsLoggedAndOtherClientsCarryOn) {
  LibraryClient good, bad;
  connect(good, 1);
  connect(bad, 2);
  std::vector<std::uint8_t> garbage(300);
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<std::uint8_t>(i * 131 + 7);
  ASSERT_TRUE(bad.sendBytes(garbage));
  EXPECT_TRUE(bad.serverClosed());
  ASSERT_TRUE(waitUntil([&] { return server->counters().clients_open == 1; }));
  EXPECT_EQ(server->counters().connections_closed_unsound, 1u);
  EXPECT_TRUE(logHas(log, app::EventCode::NetworkMessageIgnored, "unsound header"));

  frames.publish(frameWithTipAt({1, 2, -100}, 5.0, 1));
  EXPECT_TRUE(good.receiveNamed("TRANSFORM", "TipToTracker").has_value());
}

TEST_F(ServerFixture, AnOversizedBodyIsSkippedAndLoggedAndTheConnectionKept) {
  publishControl();
  server->setAcceptTargets(true);
  LibraryClient client;
  connect(client, 1);
  std::vector<std::uint8_t> header = cig::packPoint("Target", {1, 2, 3}, 1.0);
  header.resize(cig::kHeaderBytes);
  const std::uint64_t size = 2 * cig::kMaxBodyBytes;
  for (int i = 0; i < 8; ++i) header[42 + i] = static_cast<std::uint8_t>(size >> (8 * (7 - i)));
  ASSERT_TRUE(client.sendBytes(header));
  ASSERT_TRUE(client.sendBytes(std::vector<std::uint8_t>(static_cast<std::size_t>(size), 0xEE)));
  ASSERT_TRUE(client.sendBytes(cig::packPoint("Target", {-3.0, 4.0, -120.0}, 1.0)));
  ASSERT_TRUE(waitUntil([&] { return sink.count() == 1; }));
  EXPECT_NEAR(sink.requests().front().automatic.target_tracker_mm.z(), -120.0, 1e-5);
  EXPECT_TRUE(logHas(log, app::EventCode::NetworkMessageIgnored, "exceeds the 1 MiB limit"));
  EXPECT_EQ(server->counters().clients_open, 1u);
}

TEST_F(ServerFixture, ADisconnectingClientIsForgottenAndTheServerKeepsServing) {
  {
    LibraryClient client;
    connect(client, 1);
    frames.publish(frameWithTipAt({1, 2, -100}, 5.0, 1));
    ASSERT_TRUE(client.receiveNamed("TRANSFORM", "TipToTracker").has_value());
    client.close();
  }
  ASSERT_TRUE(waitUntil([&] { return server->counters().clients_open == 0; }));
  EXPECT_TRUE(logHas(log, app::EventCode::NetworkConnection, "disconnected"));
  // Frames published with nobody connected go nowhere, without error.
  frames.publish(frameWithTipAt({1, 2, -100}, 6.0, 2));
  LibraryClient again;
  connect(again, 1);
  frames.publish(frameWithTipAt({3, 2, -100}, 7.0, 3));
  auto m = again.receiveNamed("TRANSFORM", "ReferenceToTracker");
  ASSERT_TRUE(m.has_value());
  if (std::abs(m->time_s - (kUnixMinusClock + 6.0)) < 1e-6) {
    // Frame 2 was still the newest when this client was accepted (the poll had not run yet).
    EXPECT_NEAR(m->matrix(0, 3), 1.0, 1e-4);
    m = again.receiveNamed("TRANSFORM", "ReferenceToTracker");
    ASSERT_TRUE(m.has_value());
  }
  EXPECT_NEAR(m->time_s, kUnixMinusClock + 7.0, 1e-6);
  EXPECT_NEAR(m->matrix(0, 3), 3.0, 1e-4);
  EXPECT_EQ(server->counters().clients_accepted, 2u);
}

TEST(IgtlServer, APortAlreadyInUseIsAClearStartError) {
  app::LatestValueBuffer<app::PoseFrame> frames;
  app::LatestValueBuffer<app::ControlStatus> status;
  app::FaultLog log;
  SteadyClock clock;
  cig::IgtlServerOptions o;
  o.port = 0;
  cig::IgtlServer first(frames, status, cig::testing::shaftCalibration(), [](const app::NavRequest&) {}, log, clock, o);
  first.start();
  o.port = first.port();
  cig::IgtlServer second(frames, status, cig::testing::shaftCalibration(), [](const app::NavRequest&) {}, log, clock, o);
  try {
    second.start();
    FAIL() << "second server on the same port started";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot listen on 127.0.0.1:" + std::to_string(first.port())));
  }
}

TEST(IgtlServer, TargetsArrivingFasterThanTheMinimumIntervalCoalesceToTheNewest) {
  app::LatestValueBuffer<app::PoseFrame> frames;
  app::LatestValueBuffer<app::ControlStatus> status;
  app::FaultLog log;
  SteadyClock clock;
  RecordingSink sink;
  cig::IgtlServerOptions o;
  o.port = 0;
  o.accept_targets = true;
  o.min_target_interval_s = 1.0;
  cig::IgtlServer server(frames, status, cig::testing::shaftCalibration(), [&](const app::NavRequest& r) { sink(r); }, log, clock, o);
  app::ControlStatus s;
  s.nav.mode = control::NavMode::Automatic;
  status.publish(s);
  server.start();
  LibraryClient client;
  ASSERT_TRUE(client.connect(server.port()));
  // Three targets in one write (a point being dragged): the first goes at once, the second is
  // replaced by the third before the interval has passed.
  std::vector<std::uint8_t> burst;
  for (double z : {-100.0, -101.0, -102.0}) {
    const auto m = cig::packPoint("Target", {0.0, 0.0, z}, 1.0);
    burst.insert(burst.end(), m.begin(), m.end());
  }
  ASSERT_TRUE(client.sendBytes(burst));
  ASSERT_TRUE(waitUntil([&] { return sink.count() == 2; }));
  const auto r = sink.requests();
  EXPECT_NEAR(r[0].automatic.target_tracker_mm.z(), -100.0, 1e-5);
  EXPECT_NEAR(r[1].automatic.target_tracker_mm.z(), -102.0, 1e-5);
  server.stop();
}
