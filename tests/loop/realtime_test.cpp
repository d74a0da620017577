// The loop thread's real-time settings: applied on the calling thread when allowed, reported and
// skipped when not — never an error that stops the loop. Each case runs on a thread of its own
// so the test process keeps its scheduler.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <thread>

#include "vtolpilot/loop/realtime.hpp"

namespace vtol {
namespace {

TEST(Realtime, NothingAskedNothingDoneNothingSaid) {
  const RealtimeResult r = apply_realtime(LoopOptions{});
  EXPECT_FALSE(r.fifo || r.pinned || r.locked);
  EXPECT_TRUE(r.messages.empty());
}

TEST(Realtime, FifoAndPinningTakeOrAreSaidToBeRefused) {
  // GIVEN SCHED_FIFO 5 on CPU 0 asked for, on a thread of its own
  LoopOptions o;
  o.realtime_priority = 5;
  o.cpu = 0;
  RealtimeResult r;
  int policy = -1, cpu = -1;
  std::thread([&] {
    r = apply_realtime(o);
    sched_param p{};
    pthread_getschedparam(pthread_self(), &policy, &p);
    cpu = sched_getcpu();
  }).join();
  // THEN each setting took (the thread ran SCHED_FIFO on CPU 0) or says why not
  ASSERT_EQ(r.messages.size(), 2u);
  EXPECT_EQ(r.fifo, policy == SCHED_FIFO);
  if (r.fifo) {
    EXPECT_EQ(r.messages[0], "realtime: loop thread SCHED_FIFO 5");
  } else {
    EXPECT_NE(r.messages[0].find("SCHED_FIFO 5 not permitted"), std::string::npos);
  }
  EXPECT_EQ(r.pinned, cpu == 0);
  if (r.pinned) {
    EXPECT_EQ(r.messages[1], "realtime: loop thread on CPU 0");
  }
}

TEST(Realtime, ACpuThatIsNotThereIsSaidAndSkipped) {
  LoopOptions o;
  o.cpu = 1023;
  RealtimeResult r;
  std::thread([&] { r = apply_realtime(o); }).join();
  EXPECT_FALSE(r.pinned);
  ASSERT_EQ(r.messages.size(), 1u);
  EXPECT_NE(r.messages[0].find("pinning to CPU 1023 not permitted"), std::string::npos)
      << r.messages[0];
}

}  // namespace
}  // namespace vtol
