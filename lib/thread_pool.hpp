// A fixed pool of worker threads that runs one data-parallel loop at a time.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "lib/types.hpp"

namespace mice {

/// `num_threads` threads (the caller plus num_threads - 1 workers created once) that
/// split a loop over [0, n) into fixed contiguous chunks: thread w gets
/// [n*w/T, n*(w+1)/T). The split depends only on n and T, and each index is run by
/// exactly one thread, so results that depend only on the index are the same for any T.
/// A loop of a single index runs on the caller. One loop at a time: parallel_for must
/// not be called concurrently or recursively.
///
/// Hand-over: a loop is published through an atomic generation counter. Idle workers
/// spin on it for a short while (about 50 us) before sleeping on a condition variable,
/// and the caller spins the same way for the last chunk to finish, so back-to-back loops
/// of a few tens of microseconds (one environment step each) cost no system call.
class ThreadPool {
 public:
  /// Throws InputError unless num_threads >= 1.
  explicit ThreadPool(int num_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  /// Number of threads taking part in a loop, the caller included.
  int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// Runs body(begin, end) on every chunk and returns when all are done. The first
  /// exception a chunk throws is rethrown here, after every chunk has finished.
  /// Allocates nothing.
  template <typename Body>
  void parallel_for(Index n, Body& body) {
    run(
        n, [](void* ctx, Index begin, Index end) { (*static_cast<Body*>(ctx))(begin, end); },
        &body);
  }

 private:
  using ChunkFn = void (*)(void*, Index, Index);
  void run(Index n, ChunkFn fn, void* ctx);
  void run_chunk(int w) noexcept;
  void worker_loop(int w);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
  // the loop being run (published before generation_ is incremented)
  Index n_ = 0;
  ChunkFn fn_ = nullptr;
  void* ctx_ = nullptr;
  std::vector<std::exception_ptr> errors_;
};

}  // namespace mice
