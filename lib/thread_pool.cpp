// Fixed thread pool with static chunking and spin-then-sleep hand-over.
#include "lib/thread_pool.hpp"

#include <chrono>

#include "lib/error.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace mice {

namespace {

// How long a waiting thread spins before it sleeps: longer than one environment step
// (tens of microseconds), short enough not to steal a core from real work for long.
constexpr auto kSpinFor = std::chrono::microseconds(50);

void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// Spins until done() or kSpinFor has passed; returns done().
template <typename Done>
bool spin_until(Done done) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0;; ++i) {
    if (done()) return true;
    cpu_relax();
    // read the clock only every 64 pauses
    if ((i & 63) == 63 && std::chrono::steady_clock::now() - t0 > kSpinFor) return done();
  }
}

}  // namespace

ThreadPool::ThreadPool(int num_threads) {
  if (num_threads < 1)
    throw InputError("threads", "must be >= 1, got " + std::to_string(num_threads));
  errors_.resize(num_threads);
  for (int w = 1; w < num_threads; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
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
  if (workers_.empty() || n <= 1) {
    // One thread, or a loop of at most one index: the caller runs it, no hand-over (it
    // computes exactly what the chunk of that index would)
    if (n > 0) fn(ctx, 0, n);
    return;
  }

  // Publish the loop, then the new generation (under the lock, so that a worker about
  // to sleep sees either the old generation and is notified, or the new one).
  n_ = n;
  fn_ = fn;
  ctx_ = ctx;
  for (auto& e : errors_) e = nullptr;
  pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    generation_.fetch_add(1, std::memory_order_release);
  }
  start_cv_.notify_all();

  // The caller runs chunk 0, then waits for the others: spin first, then sleep.
  run_chunk(0);
  auto all_done = [this] { return pending_.load(std::memory_order_acquire) == 0; };
  if (!spin_until(all_done)) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait(lock, all_done);
  }
  for (auto& e : errors_) {
    if (e) std::rethrow_exception(e);
  }
}

void ThreadPool::worker_loop(int w) {
  std::uint64_t seen = 0;
  for (;;) {
    // Wait for a new loop (or the stop signal): spin first, then sleep.
    auto ready = [&] {
      return stop_.load(std::memory_order_acquire) ||
             generation_.load(std::memory_order_acquire) != seen;
    };
    if (!spin_until(ready)) {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, ready);
    }
    if (stop_.load(std::memory_order_acquire)) return;
    seen = generation_.load(std::memory_order_acquire);
    run_chunk(w);
    // The last worker to finish wakes the caller (under the lock: no lost wake-up).
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mutex_);
      done_cv_.notify_one();
    }
  }
}

}  // namespace mice
