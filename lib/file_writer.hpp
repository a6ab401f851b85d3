// Writes files in the background, in the order they were queued: a training run hands
// over its progress files and checkpoint after each epoch and goes on with the next one
// while they are serialized, written and fsynced.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace mice {

/// One writer thread that runs queued jobs (each typically one write_file_atomic) one
/// after the other in submission order, so a file queued after another is never on
/// disk before it. At most `max_pending` jobs wait; queue() blocks beyond that, which
/// bounds the memory held by contents not yet written.
///
/// Failures: the first exception a job throws is kept, the jobs after it are dropped,
/// and it is rethrown by the next queue() or finish() on the submitting thread.
class FileWriter {
 public:
  /// Starts the writer thread.
  explicit FileWriter(std::size_t max_pending = 8);
  /// Runs what is still queued, then stops the thread. Does not throw: call finish()
  /// first to learn of a failure.
  ~FileWriter();
  FileWriter(const FileWriter&) = delete;
  FileWriter& operator=(const FileWriter&) = delete;

  /// Queues `job` behind everything queued before; rethrows an earlier job's failure.
  void queue(std::function<void()> job);
  /// Queues the atomic write (write_file_atomic) of `content` to `path`.
  void write(std::string path, std::string content);
  /// Returns once every queued job has run; rethrows the first failure.
  void finish();

 private:
  void loop();
  void rethrow_failure();  // with mutex_ held

  std::size_t max_pending_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::function<void()>> jobs_;
  bool busy_ = false, stop_ = false;
  std::exception_ptr failure_;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace mice
