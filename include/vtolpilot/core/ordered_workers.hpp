// A few threads that take slow, independent work (encoding frames, writing video) off the
// loop's thread. Each job is a `work` step, run on any worker, and a `finish` step, run once
// every earlier job's finish has run: finish steps run one at a time, in submission order
// (the rows of an index after their files). submit() waits while `max_in_flight` jobs are
// queued or running, so a consumer slower than its producer paces it instead of growing a
// queue. The destructor runs every submitted job, then stops the threads.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

namespace vtol {

class OrderedWorkers {
 public:
  OrderedWorkers(int threads, std::size_t max_in_flight);
  ~OrderedWorkers();
  OrderedWorkers(const OrderedWorkers&) = delete;
  OrderedWorkers& operator=(const OrderedWorkers&) = delete;

  void submit(std::function<void()> work, std::function<void()> finish = {});
  // Until every submitted job has finished.
  void wait_idle();
  int threads() const { return static_cast<int>(threads_.size()); }

 private:
  struct Job {
    std::uint64_t order = 0;
    std::function<void()> work, finish;
  };
  void run();

  const std::size_t max_in_flight_;
  std::mutex mutex_;
  std::condition_variable job_ready_, job_done_;
  std::deque<Job> queue_;
  std::map<std::uint64_t, std::function<void()>> done_;  // finished work waiting for its turn
  std::uint64_t next_order_ = 0, next_finish_ = 0;
  std::size_t in_flight_ = 0;
  bool stop_ = false;
  std::vector<std::thread> threads_;  // last: started once everything above is built
};

}  // namespace vtol
