// Tests of lib/thread_pool: every index run once in fixed chunks for any thread count,
// exceptions reach the caller, and many short loops in a row hand over correctly.
// Source: lib/thread_pool.cpp.
#include <atomic>
#include <catch2/catch.hpp>
#include <stdexcept>
#include <thread>
#include <vector>

#include "lib/error.hpp"
#include "lib/thread_pool.hpp"

using mice::Index;
using mice::ThreadPool;

TEST_CASE("thread pool: every index once, same chunks for any thread count", "[thread_pool]") {
  for (int threads : {1, 2, 3, 4}) {
    ThreadPool pool(threads);
    CHECK(pool.size() == threads);
    for (Index n : {0, 1, 5, 17}) {
      std::vector<int> hits(static_cast<std::size_t>(n), 0);
      auto body = [&](Index begin, Index end) {
        for (Index i = begin; i < end; ++i) ++hits[i];
      };
      for (int rep = 0; rep < 3; ++rep) pool.parallel_for(n, body);
      for (int h : hits) CHECK(h == 3);
    }
    // an exception in a chunk reaches the caller; the pool stays usable
    auto failing = [](Index begin, Index) {
      if (begin > 0) throw std::runtime_error("chunk failed");
    };
    if (threads > 1) {
      CHECK_THROWS_WITH(pool.parallel_for(10, failing), "chunk failed");
    }
    std::atomic<int> count{0};
    auto counting = [&](Index begin, Index end) { count += static_cast<int>(end - begin); };
    pool.parallel_for(10, counting);
    CHECK(count == 10);
  }
  CHECK_THROWS_AS(ThreadPool(0), mice::InputError);
}

TEST_CASE("thread pool: chunk w of n runs from n*w/T up to n*(w+1)/T on thread w",
          "[thread_pool]") {
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    const Index n = 10;
    std::vector<Index> begins, ends;
    std::vector<std::thread::id> ids(static_cast<std::size_t>(n));
    auto body = [&](Index begin, Index end) {
      for (Index i = begin; i < end; ++i) ids[i] = std::this_thread::get_id();
    };
    pool.parallel_for(n, body);
    // the caller runs chunk 0
    for (Index i = 0; i < n * 1 / threads; ++i) CHECK(ids[i] == std::this_thread::get_id());
    // indices of one chunk share a thread; neighbouring chunks do not
    for (int w = 0; w < threads; ++w) {
      const Index b = n * w / threads, e = n * (w + 1) / threads;
      for (Index i = b; i < e; ++i) CHECK(ids[i] == ids[b]);
      if (w > 0) CHECK(ids[b] != ids[n * (w - 1) / threads]);
    }
  }
}

TEST_CASE("thread pool: 100,000 back-to-back loops lose no hand-over", "[thread_pool]") {
  // Short loops exercise both the spinning and the sleeping paths of the hand-over.
  ThreadPool pool(2);
  std::atomic<Index> total{0};
  auto body = [&](Index begin, Index end) { total += end - begin; };
  for (int rep = 0; rep < 100000; ++rep) pool.parallel_for(2, body);
  CHECK(total == 200000);
}
