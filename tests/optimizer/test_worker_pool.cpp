// WorkerPool: every task of a batch runs exactly once, batches follow each other cleanly, and a task's exception
// reaches the caller without losing the pool.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "optimizer/worker_pool.hpp"

namespace aakd {
namespace {

TEST(WorkerPool, RunsEveryTaskOnceInEveryBatch) {
  for (const int threads : {1, 2, 4}) {
    WorkerPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    // Many short batches: a worker that joined a finished batch late, or missed one, would miscount.
    std::vector<std::atomic<int>> runs(37);
    for (int batch = 0; batch < 500; ++batch) pool.run(37, [&](int i) { runs[static_cast<std::size_t>(i)]++; });
    for (const auto& r : runs) EXPECT_EQ(r.load(), 500) << threads << " threads";
    pool.run(0, [](int) { FAIL() << "no task in an empty batch"; });
  }
}

TEST(WorkerPool, TasksRunSideBySide) {
  // Two tasks that each wait for the other finish only if two threads run them at once.
  WorkerPool pool(2);
  std::atomic<int> arrived{0};
  pool.run(2, [&](int) {
    arrived++;
    while (arrived.load() < 2) std::this_thread::yield();
  });
  EXPECT_EQ(arrived.load(), 2);
}

TEST(WorkerPool, ATasksExceptionReachesTheCallerAndThePoolGoesOn) {
  WorkerPool pool(3);
  std::atomic<int> runs{0};
  EXPECT_THROW(pool.run(8, [&](int i) {
    runs++;
    if (i == 0) throw std::runtime_error("task 0 failed");
  }),
               std::runtime_error);
  EXPECT_GE(runs.load(), 1);
  EXPECT_LE(runs.load(), 8);
  std::atomic<int> after{0};
  pool.run(8, [&](int) { after++; });
  EXPECT_EQ(after.load(), 8);
}

}  // namespace
}  // namespace aakd
