#include "optimizer/worker_pool.hpp"

#include <algorithm>

namespace aakd {

WorkerPool::WorkerPool(int threads) {
  const int extra = std::max(threads, 1) - 1;
  workers_.reserve(static_cast<std::size_t>(extra));
  for (int i = 0; i < extra; ++i) workers_.emplace_back([this] { work(); });
}

WorkerPool::~WorkerPool() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  batch_ready_.notify_all();
  for (std::thread& worker : workers_) worker.join();
}

void WorkerPool::run(int count, const std::function<void(int)>& task) {
  if (count <= 0) return;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    task_ = &task;
    count_ = count;
    next_ = 0;
    running_ = 0;
    error_ = nullptr;
    ++batch_;
  }
  batch_ready_.notify_all();
  take_tasks();
  std::unique_lock<std::mutex> lock(mutex_);
  batch_done_.wait(lock, [this] { return next_ >= count_ && running_ == 0; });
  task_ = nullptr;
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void WorkerPool::work() {
  std::uint64_t seen = 0;
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      batch_ready_.wait(lock, [&] { return stopping_ || (batch_ != seen && task_ != nullptr); });
      if (stopping_) return;
      seen = batch_;
    }
    take_tasks();
  }
}

void WorkerPool::take_tasks() {
  while (true) {
    int i = 0;
    const std::function<void(int)>* task = nullptr;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (task_ == nullptr || next_ >= count_) return;
      i = next_++;
      ++running_;
      task = task_;
    }
    std::exception_ptr error;
    try {
      (*task)(i);
    } catch (...) {
      error = std::current_exception();
    }
    bool finished = false;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      --running_;
      if (error && !error_) {
        error_ = error;
        next_ = count_;  // skip the tasks not yet started
      }
      finished = next_ >= count_ && running_ == 0;
    }
    if (finished) batch_done_.notify_all();
  }
}

}  // namespace aakd
