#include "lib/file_writer.hpp"

#include <utility>

#include "lib/json_io.hpp"

namespace mice {

FileWriter::FileWriter(std::size_t max_pending)
    : max_pending_(max_pending < 1 ? 1 : max_pending), thread_([this] { loop(); }) {}

FileWriter::~FileWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void FileWriter::rethrow_failure() {
  if (failure_) {
    std::exception_ptr e = failure_;
    failure_ = nullptr;
    std::rethrow_exception(e);
  }
}

void FileWriter::queue(std::function<void()> job) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return jobs_.size() < max_pending_ || failure_; });
  rethrow_failure();
  jobs_.push_back(std::move(job));
  lock.unlock();
  changed_.notify_all();
}

void FileWriter::write(std::string path, std::string content) {
  queue(
      [path = std::move(path), content = std::move(content)] { write_file_atomic(path, content); });
}

void FileWriter::finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return (jobs_.empty() && !busy_) || failure_; });
  rethrow_failure();
}

void FileWriter::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    // Wait for a job; on stop, run what is left first.
    changed_.wait(lock, [&] { return !jobs_.empty() || stop_; });
    if (jobs_.empty()) return;
    std::function<void()> job = std::move(jobs_.front());
    jobs_.pop_front();
    busy_ = true;
    lock.unlock();
    std::exception_ptr error;
    try {
      job();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    busy_ = false;
    if (error && !failure_) {
      // Keep the first failure; what was queued after it is not written.
      failure_ = error;
      jobs_.clear();
    }
    changed_.notify_all();
  }
}

}  // namespace mice
