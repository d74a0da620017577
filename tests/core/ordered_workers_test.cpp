#include <gtest/gtest.h>

#include <pthread.h>
#include <atomic>
#include <csignal>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include "vtolpilot/core/ordered_workers.hpp"

namespace vtol {
namespace {

TEST(OrderedWorkers, FinishStepsRunInSubmissionOrderWhateverOrderTheWorkEnds) {
  // GIVEN two workers, and a first job whose work ends only after the second job's has ended
  std::promise<void> second_worked;
  std::shared_future<void> second_done = second_worked.get_future().share();
  std::mutex m;
  std::vector<int> worked, finished;
  {
    OrderedWorkers workers(2, 4);
    // WHEN both are submitted
    workers.submit(
        [&] {
          second_done.wait();
          std::lock_guard<std::mutex> lock(m);
          worked.push_back(0);
        },
        [&] { finished.push_back(0); });
    workers.submit(
        [&] {
          {
            std::lock_guard<std::mutex> lock(m);
            worked.push_back(1);
          }
          second_worked.set_value();
        },
        [&] { finished.push_back(1); });
    workers.wait_idle();
  }
  // THEN the work ended second-first, the finish steps ran first-first
  EXPECT_EQ(worked, (std::vector<int>{1, 0}));
  EXPECT_EQ(finished, (std::vector<int>{0, 1}));
}

TEST(OrderedWorkers, SubmitWaitsWhileTheLimitIsInFlight) {
  // GIVEN one worker allowing two jobs in flight, the first held at a gate, the second queued
  std::promise<void> gate;
  std::shared_future<void> open = gate.get_future().share();
  std::atomic<bool> first_done{false}, third_submitting{false};
  OrderedWorkers workers(1, 2);
  workers.submit([&] {
    open.wait();
    first_done = true;
  });
  workers.submit([] {});
  // WHEN a third job is submitted from another thread, and the gate opens once it is trying
  bool first_done_when_accepted = false;
  std::thread producer([&] {
    third_submitting = true;
    workers.submit([] {});
    first_done_when_accepted = first_done;
  });
  while (!third_submitting) std::this_thread::yield();
  gate.set_value();
  producer.join();
  workers.wait_idle();
  // THEN the third was accepted only after the first job had ended
  EXPECT_TRUE(first_done_when_accepted);
}

TEST(OrderedWorkers, TheDestructorRunsEverySubmittedJob) {
  // GIVEN 50 jobs on three workers
  std::atomic<int> worked{0};
  int finished = 0;
  {
    OrderedWorkers workers(3, 8);
    for (int i = 0; i < 50; ++i) workers.submit([&] { ++worked; }, [&] { ++finished; });
    // WHEN the workers are destroyed without waiting
  }
  // THEN every job's work and finish ran
  EXPECT_EQ(worked.load(), 50);
  EXPECT_EQ(finished, 50);
}

TEST(OrderedWorkers, WorkersTakeNoSignals) {
  // GIVEN workers started by a thread that takes SIGTERM
  OrderedWorkers workers(2, 4);
  // WHEN a worker looks at its signal mask
  std::promise<bool> blocked;
  workers.submit([&blocked] {
    sigset_t mask;
    pthread_sigmask(SIG_SETMASK, nullptr, &mask);
    blocked.set_value(sigismember(&mask, SIGTERM) == 1 && sigismember(&mask, SIGINT) == 1);
  });
  // THEN SIGTERM and SIGINT are blocked there (the daemon's signalfd gets them), and not here
  EXPECT_TRUE(blocked.get_future().get());
  sigset_t here;
  pthread_sigmask(SIG_SETMASK, nullptr, &here);
  EXPECT_EQ(sigismember(&here, SIGTERM), 0);
}

}  // namespace
}  // namespace vtol
