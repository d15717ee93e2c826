// Specifications of the hand-over structures between the application threads: the latest-value
// buffer, the motion queue and the fault log. The concurrent tests are bounded by iteration
// counts and by generous timeouts that only matter if something deadlocks; they assert on
// values and orderings, never on how long a sleep took.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <set>
#include <thread>
#include <vector>

#include "cathnav/app/fault_log.hpp"
#include "cathnav/app/latest_value_buffer.hpp"
#include "cathnav/app/motion_queue.hpp"

using namespace cathnav::app;
using namespace std::chrono_literals;

namespace {
// A value whose halves must always agree: a torn read (half old, half new) would break it.
struct Pair {
  long a = 0;
  long b = 0;
  std::vector<long> payload;  // heap data, so a race on the value would be visible to TSan
};
Pair makePair(long i) { return {i, -i, std::vector<long>(8, i)}; }
bool consistent(const Pair& p) {
  if (p.b != -p.a || p.payload.size() != 8) return false;
  for (long x : p.payload) {
    if (x != p.a) return false;
  }
  return true;
}
}  // namespace

TEST(LatestValueBuffer, BeforeTheFirstPublishReadersGetNothing) {
  LatestValueBuffer<int> buf;
  EXPECT_FALSE(buf.latest().has_value());
  EXPECT_FALSE(buf.tryLatest().has_value());
  EXPECT_EQ(buf.sequence(), 0u);
  EXPECT_FALSE(buf.waitNewerThan(0, 1ms).has_value());
}

TEST(LatestValueBuffer, ReadersGetTheNewestValueWithItsSequenceNumber) {
  LatestValueBuffer<int> buf;
  EXPECT_EQ(buf.publish(10), 1u);
  EXPECT_EQ(buf.publish(20), 2u);
  const auto v = buf.latest();
  ASSERT_TRUE(v);
  EXPECT_EQ(v->value, 20);
  EXPECT_EQ(v->sequence, 2u);
  const auto t = buf.tryLatest();
  ASSERT_TRUE(t);
  EXPECT_EQ(t->value, 20);
}

TEST(LatestValueBuffer, WaitReturnsAtOnceWhenANewerValueIsAlreadyThere) {
  LatestValueBuffer<int> buf;
  buf.publish(1);
  buf.publish(2);
  const auto v = buf.waitNewerThan(1, 0ms);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->sequence, 2u);
  // Nothing newer than 2: a zero timeout returns nothing.
  EXPECT_FALSE(buf.waitNewerThan(2, 0ms).has_value());
}

TEST(LatestValueBuffer, WaitingReaderWakesOnPublish) {
  LatestValueBuffer<int> buf;
  std::optional<Stamped<int>> got;
  std::thread reader([&] { got = buf.waitNewerThan(0, 10s); });
  buf.publish(42);
  reader.join();
  ASSERT_TRUE(got);
  EXPECT_EQ(got->value, 42);
  EXPECT_EQ(got->sequence, 1u);
}

TEST(LatestValueBuffer, CloseWakesWaitersAndLaterWaitsReturnAtOnce) {
  LatestValueBuffer<int> buf;
  std::atomic<bool> returned{false};
  std::optional<Stamped<int>> got;
  std::thread reader([&] {
    got = buf.waitNewerThan(0, 30s);
    returned = true;
  });
  buf.close();
  reader.join();
  EXPECT_TRUE(returned);
  EXPECT_FALSE(got.has_value());
  EXPECT_TRUE(buf.closed());
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(buf.waitNewerThan(0, 30s).has_value());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);  // returned without waiting out 30 s
}

TEST(LatestValueBuffer, ConcurrentReadersNeverSeeATornValueAndSequenceNeverGoesBack) {
  constexpr long kPublishes = 20000;
  LatestValueBuffer<Pair> buf;
  std::atomic<bool> done{false};
  std::atomic<int> bad{0};
  auto reader = [&](bool use_try) {
    std::uint64_t last_seq = 0;
    while (!done.load()) {
      const auto v = use_try ? buf.tryLatest() : buf.latest();
      if (!v) continue;
      if (!consistent(v->value) || v->sequence < last_seq || v->value.a != static_cast<long>(v->sequence)) ++bad;
      last_seq = v->sequence;
    }
  };
  auto waiter = [&] {
    std::uint64_t seen = 0;
    while (seen < static_cast<std::uint64_t>(kPublishes)) {
      const auto v = buf.waitNewerThan(seen, 10s);
      if (!v) {
        ++bad;  // a 10 s silence while the writer is running means a lost wake-up
        return;
      }
      if (v->sequence <= seen || !consistent(v->value)) ++bad;
      seen = v->sequence;
    }
  };
  std::thread r1(reader, false), r2(reader, true), w1(waiter);
  for (long i = 1; i <= kPublishes; ++i) buf.publish(makePair(i));
  w1.join();
  done = true;
  r1.join();
  r2.join();
  EXPECT_EQ(bad.load(), 0);
  EXPECT_EQ(buf.sequence(), static_cast<std::uint64_t>(kPublishes));
}

// ---- MotionQueue ------------------------------------------------------------------------------

namespace {
QueuedMotion cmdWithId(std::uint64_t id) {
  QueuedMotion c;
  c.id = id;
  c.command.kind = cathnav::control::MotionCommand::Kind::Move;
  c.command.target.travel_mm = static_cast<double>(id);
  return c;
}
}  // namespace

TEST(MotionQueue, ZeroCapacityIsRejected) { EXPECT_THROW(MotionQueue(0), std::invalid_argument); }

TEST(MotionQueue, AFullQueueRefusesWithoutBlockingAndCountsTheRefusal) {
  MotionQueue q(2);
  EXPECT_TRUE(q.push(cmdWithId(1)));
  EXPECT_TRUE(q.push(cmdWithId(2)));
  EXPECT_FALSE(q.push(cmdWithId(3)));
  EXPECT_EQ(q.size(), 2u);
  EXPECT_EQ(q.refusedCount(), 1u);
  EXPECT_EQ(q.tryPop()->id, 1u);
  EXPECT_EQ(q.tryPop()->id, 2u);
  EXPECT_FALSE(q.tryPop().has_value());
}

TEST(MotionQueue, ReplacePendingKeepsOnlyTheNewestCommand) {
  MotionQueue q(4);
  q.push(cmdWithId(1));
  q.push(cmdWithId(2));
  EXPECT_EQ(q.replacePending(cmdWithId(3)), 2u);
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.tryPop()->id, 3u);
}

TEST(MotionQueue, StopFlushDropsEverythingAndWakesTheBlockedConsumer) {
  MotionQueue q(4);
  std::optional<QueuedMotion> got = cmdWithId(99);
  std::atomic<bool> returned{false};
  std::thread consumer([&] {
    got = q.pop(30s);
    returned = true;
  });
  // A flush that lands before the consumer starts waiting cannot wake it (there is nothing to
  // wake yet), so keep flushing until it has returned; a lost wake-up would hit the 10 s bound.
  const auto t0 = std::chrono::steady_clock::now();
  while (!returned.load() && std::chrono::steady_clock::now() - t0 < 10s) {
    q.flush();
    std::this_thread::yield();
  }
  consumer.join();
  EXPECT_TRUE(returned);
  EXPECT_FALSE(got.has_value());
  q.push(cmdWithId(1));
  q.push(cmdWithId(2));
  EXPECT_EQ(q.flush(), 2u);
  EXPECT_EQ(q.size(), 0u);
}

TEST(MotionQueue, ClosedQueueRefusesAndReturnsNothing) {
  MotionQueue q(2);
  q.push(cmdWithId(1));
  q.close();
  EXPECT_FALSE(q.push(cmdWithId(2)));
  EXPECT_FALSE(q.pop(1s).has_value());
}

TEST(MotionQueue, SingleProducerSingleConsumerKeepsOrderAndLosesNothing) {
  constexpr std::uint64_t kCommands = 5000;
  MotionQueue q(3);
  std::vector<std::uint64_t> received;
  received.reserve(kCommands);
  std::thread consumer([&] {
    while (received.size() < kCommands) {
      const auto c = q.pop(10s);
      if (!c) break;  // 10 s without a command while the producer runs: lost wake-up
      received.push_back(c->id);
    }
  });
  for (std::uint64_t id = 1; id <= kCommands;) {
    if (q.push(cmdWithId(id))) {
      ++id;
    } else {
      std::this_thread::yield();  // full: the producer never blocks, it tries again later
    }
  }
  consumer.join();
  ASSERT_EQ(received.size(), kCommands);
  for (std::uint64_t i = 0; i < kCommands; ++i) ASSERT_EQ(received[i], i + 1);
}

// ---- FaultLog ---------------------------------------------------------------------------------

// Sessions store codes and sources by name; every value needs its own name and must come back.
TEST(FaultLog, EveryEventCodeAndSourceHasAUniqueNameThatParsesBack) {
  std::set<std::string> names;
  for (int i = 0; i <= static_cast<int>(kLastEventCode); ++i) {
    const auto c = static_cast<EventCode>(i);
    const std::string name = eventCodeName(c);
    EXPECT_NE(name, "?") << i;
    EXPECT_TRUE(names.insert(name).second) << name;
    EXPECT_EQ(eventCodeFromName(name), c) << name;
  }
  // kLastEventCode really is the last: the next value has no name.
  EXPECT_STREQ(eventCodeName(static_cast<EventCode>(static_cast<int>(kLastEventCode) + 1)), "?");
  for (int i = 0; i <= static_cast<int>(kLastEventSource); ++i) {
    const auto s = static_cast<EventSource>(i);
    EXPECT_EQ(eventSourceFromName(eventSourceName(s)), s);
  }
  EXPECT_STREQ(eventSourceName(static_cast<EventSource>(static_cast<int>(kLastEventSource) + 1)), "?");
  EXPECT_FALSE(eventCodeFromName("no.such.code").has_value());
  EXPECT_FALSE(eventSourceFromName("").has_value());
}

TEST(FaultLog, EventsGetConsecutiveSequenceNumbersAndCanBeReadSinceAnyOfThem) {
  FaultLog log(16);
  EXPECT_EQ(log.append(1.0, EventSeverity::Warning, EventSource::Tracker, EventCode::TrackerReplyRejected, "bad CRC"), 1u);
  EXPECT_EQ(log.append(2.0, EventSeverity::Fault, EventSource::Robot, EventCode::RobotCompletionTimeout, "silent"), 2u);
  EXPECT_EQ(log.append(3.0, EventSeverity::Info, EventSource::Operator, EventCode::FaultAcknowledged, "ack"), 3u);
  const auto after1 = log.since(1);
  ASSERT_EQ(after1.size(), 2u);
  EXPECT_EQ(after1[0].code, EventCode::RobotCompletionTimeout);
  EXPECT_EQ(after1[0].message, "silent");
  EXPECT_DOUBLE_EQ(after1[0].time_s, 2.0);
  EXPECT_EQ(after1[1].sequence, 3u);
  EXPECT_EQ(log.newest(1).at(0).sequence, 3u);
  EXPECT_EQ(log.lastSequence(), 3u);
  EXPECT_STREQ(eventCodeName(EventCode::RobotCompletionTimeout), "robot.completion_timeout");
}

TEST(FaultLog, WhenFullTheOldestEventsAreDroppedAndCounted) {
  FaultLog log(3);
  for (int i = 0; i < 5; ++i) log.append(i, EventSeverity::Info, EventSource::System, EventCode::NavigatorMessage, "m");
  const auto all = log.since(0);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all.front().sequence, 3u);  // 1 and 2 are gone: the gap is visible to a reader
  EXPECT_EQ(log.droppedCount(), 2u);
}

TEST(FaultLog, ConcurrentAppendsGetUniqueContiguousSequenceNumbers) {
  constexpr int kThreads = 4, kEach = 2000;
  FaultLog log(kThreads * kEach);
  std::vector<std::thread> ts;
  for (int t = 0; t < kThreads; ++t) {
    ts.emplace_back([&log, t] {
      for (int i = 0; i < kEach; ++i) {
        log.append(i, EventSeverity::Info, static_cast<EventSource>(t), EventCode::NavigatorMessage, "x");
      }
    });
  }
  for (auto& t : ts) t.join();
  const auto all = log.since(0);
  ASSERT_EQ(all.size(), static_cast<std::size_t>(kThreads * kEach));
  for (std::size_t i = 0; i < all.size(); ++i) ASSERT_EQ(all[i].sequence, i + 1);
}
