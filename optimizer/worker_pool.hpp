#pragma once
/// WorkerPool: a fixed set of threads that runs the tasks of one batch at a time, the caller's thread taking part.
/// Problem (nlp_problem.hpp) uses it to evaluate its terms' derivatives side by side: each term owns its workspaces
/// and its blocks, so terms share nothing mutable.
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <utility>
#include <mutex>
#include <thread>
#include <vector>

namespace aakd {

class WorkerPool {
 public:
  /// `threads` in all, the caller's included: 1 starts none and runs every batch on the caller's thread.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Runs task(i) once for every i in [0, count), in increasing order of i as threads come free (put the longest
  /// tasks first), and returns when all have finished. The first exception a task throws is rethrown here, once
  /// the batch has ended; the tasks not yet started then are skipped.
  void run(int count, const std::function<void(int)>& task);

 private:
  void work();
  void take_tasks();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable batch_ready_;
  std::condition_variable batch_done_;
  const std::function<void(int)>* task_ = nullptr;  // the batch's task, while one runs
  int count_ = 0;
  int next_ = 0;                 // next task to start
  int running_ = 0;              // tasks started and not yet finished
  std::uint64_t batch_ = 0;      // counts batches, so that a worker joins each one once
  bool stopping_ = false;
  std::exception_ptr error_;
};

}  // namespace aakd
