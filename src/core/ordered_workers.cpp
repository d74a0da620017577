#include "vtolpilot/core/ordered_workers.hpp"

#include <pthread.h>
#include <algorithm>
#include <csignal>
#include <utility>

namespace vtol {

OrderedWorkers::OrderedWorkers(int threads, std::size_t max_in_flight)
    : max_in_flight_(std::max<std::size_t>(1, max_in_flight)) {
  // The workers start with every signal blocked (a thread inherits its creator's mask): a
  // SIGTERM must reach the loop's signalfd, not a worker whose default action ends the process.
  sigset_t all, caller;
  sigfillset(&all);
  pthread_sigmask(SIG_SETMASK, &all, &caller);
  for (int i = 0; i < std::max(1, threads); ++i) threads_.emplace_back([this] { run(); });
  pthread_sigmask(SIG_SETMASK, &caller, nullptr);
}

OrderedWorkers::~OrderedWorkers() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    job_done_.wait(lock, [this] { return in_flight_ == 0; });
    stop_ = true;
  }
  job_ready_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void OrderedWorkers::submit(std::function<void()> work, std::function<void()> finish) {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    job_done_.wait(lock, [this] { return in_flight_ < max_in_flight_; });
    ++in_flight_;
    queue_.push_back(Job{next_order_++, std::move(work), std::move(finish)});
  }
  job_ready_.notify_one();
}

void OrderedWorkers::wait_idle() {
  std::unique_lock<std::mutex> lock(mutex_);
  job_done_.wait(lock, [this] { return in_flight_ == 0; });
}

void OrderedWorkers::run() {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      job_ready_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and nothing is left
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    if (job.work) job.work();
    std::lock_guard<std::mutex> lock(mutex_);
    done_.emplace(job.order, std::move(job.finish));
    // This job may let several later ones, already done, finish too.
    for (auto it = done_.find(next_finish_); it != done_.end(); it = done_.find(next_finish_)) {
      if (it->second) it->second();
      done_.erase(it);
      ++next_finish_;
      --in_flight_;
    }
    job_done_.notify_all();
  }
}

}  // namespace vtol
