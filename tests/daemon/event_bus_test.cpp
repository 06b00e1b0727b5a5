// The event stream: numbered events, readers that wait, catch up and learn
// what they missed, and the server-sent-events framing.

#include "horizon/daemon/event_bus.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace horizon::daemon {
namespace {

using namespace std::chrono_literals;

TEST(EventBus, NumbersEventsInOrder) {
  EventBus bus;
  EXPECT_EQ(bus.publish("state", {{"state", "idle"}}), 1U);
  EXPECT_EQ(bus.publish("progress", {{"lamp", "N"}}), 2U);
  const EventBus::Batch batch = bus.wait_after(0, 0ms);
  ASSERT_EQ(batch.events.size(), 2U);
  EXPECT_EQ(batch.events[1].type, "progress");
  EXPECT_EQ(batch.events[1].data.at("lamp"), "N");
  EXPECT_EQ(batch.missed, 0U);
  EXPECT_EQ(bus.wait_after(1, 0ms).events.size(), 1U);
}

TEST(EventBus, AReaderWaitsForTheNextEvent) {
  EventBus bus;
  bus.publish("state", {});
  std::jthread publisher([&] {
    std::this_thread::sleep_for(20ms);
    bus.publish("prompt", {{"kind", "place_target"}});
  });
  const EventBus::Batch batch = bus.wait_after(1, 5s);
  ASSERT_EQ(batch.events.size(), 1U);
  EXPECT_EQ(batch.events[0].sequence, 2U);
}

TEST(EventBus, AnIdleWaitEndsAtItsTimeoutForAKeepAlive) {
  EventBus bus;
  const auto start = std::chrono::steady_clock::now();
  const EventBus::Batch batch = bus.wait_after(0, 30ms);
  EXPECT_TRUE(batch.events.empty());
  EXPECT_GE(std::chrono::steady_clock::now() - start, 30ms);
}

TEST(EventBus, ASlowReaderLearnsHowManyEventsItMissed) {
  EventBus bus(3);
  for (int i = 0; i < 10; ++i) {
    bus.publish("progress", {{"i", i}});
  }
  const EventBus::Batch batch = bus.wait_after(2, 0ms);
  ASSERT_EQ(batch.events.size(), 3U);
  EXPECT_EQ(batch.events[0].sequence, 8U);
  EXPECT_EQ(batch.missed, 5U);  // 3 to 7
}

TEST(EventBus, CloseWakesEveryReader) {
  EventBus bus;
  std::jthread closer([&] {
    std::this_thread::sleep_for(20ms);
    bus.close();
  });
  EXPECT_TRUE(bus.wait_after(0, 10s).closed);
}

TEST(EventBus, StopTokenEndsAWait) {
  EventBus bus;
  std::stop_source stop;
  std::jthread stopper([&] {
    std::this_thread::sleep_for(20ms);
    stop.request_stop();
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_TRUE(bus.wait_after(0, 10s, stop.get_token()).events.empty());
  EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
}

TEST(EventBus, FramesAnEventForServerSentEvents) {
  Event event;
  event.sequence = 7;
  event.type = "prompt";
  event.data = {{"message", "place the\ntarget"}};
  EXPECT_EQ(to_sse(event), "id: 7\nevent: prompt\ndata: {\"message\":\"place the\\ntarget\"}\n\n");
}

}  // namespace
}  // namespace horizon::daemon
