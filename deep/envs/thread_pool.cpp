// Fixed thread pool with static chunking.
#include "deep/envs/thread_pool.hpp"

#include "lib/error.hpp"

namespace mice::deep {

ThreadPool::ThreadPool(int num_threads) {
  if (num_threads < 1)
    throw InputError("threads", "must be >= 1, got " + std::to_string(num_threads));
  errors_.resize(num_threads);
  for (int w = 1; w < num_threads; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::run_chunk(int w) noexcept {
  const Index threads = size();
  const Index begin = n_ * w / threads, end = n_ * (w + 1) / threads;
  try {
    if (begin < end) fn_(ctx_, begin, end);
  } catch (...) {
    errors_[w] = std::current_exception();
  }
}

void ThreadPool::run(Index n, ChunkFn fn, void* ctx) {
  // publish the loop and wake the workers
  {
    std::lock_guard<std::mutex> lock(mutex_);
    n_ = n;
    fn_ = fn;
    ctx_ = ctx;
    for (auto& e : errors_) e = nullptr;
    pending_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  start_cv_.notify_all();

  // the caller runs chunk 0, then waits for the others
  run_chunk(0);
  {
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait(lock, [this] { return pending_ == 0; });
  }
  for (auto& e : errors_) {
    if (e) std::rethrow_exception(e);
  }
}

void ThreadPool::worker_loop(int w) {
  std::uint64_t seen = 0;
  for (;;) {
    // wait for a new loop (or the stop signal)
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    run_chunk(w);
    // the last worker to finish wakes the caller
    bool last = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last = --pending_ == 0;
    }
    if (last) done_cv_.notify_one();
  }
}

}  // namespace mice::deep
