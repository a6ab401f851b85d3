// The collective operations of data-parallel training, behind an interface that has no
// MPI in it: a one-process implementation here, the MPI one in deep/dist.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "lib/types.hpp"

namespace mice {

/// A group of `size()` processes that take the same steps on different data. Every
/// collective must be called by every process of the group, in the same order, from
/// one thread. Every process must receive the same bits from a sum (the trainer
/// checks its ranks' parameters after every epoch).
class Comm {
 public:
  virtual ~Comm() = default;
  /// This process's index in [0, size()).
  virtual int rank() const = 0;
  /// Number of processes.
  virtual int size() const = 0;
  /// data[i] <- the sum over processes of data[i], in place; allocates nothing.
  virtual void allreduce_sum(double* data, Index n) = 0;
  /// The same in single precision (half the bytes; for gradients of float networks).
  virtual void allreduce_sum(float* data, Index n) = 0;
  /// data <- root's data, in place; allocates nothing.
  virtual void broadcast(double* data, Index n, int root) = 0;
  /// Every process's text, in rank order (for configurations and random-engine states).
  virtual std::vector<std::string> allgather(const std::string& text) = 0;
  /// Ends every process of the group with `status` (after a failure on one of them).
  [[noreturn]] virtual void abort(int status) = 0;

  /// Sums a vector in place (no-op for one process).
  void allreduce_sum(Vec& v) { allreduce_sum(v.data(), v.size()); }
  /// Sums one number.
  double sum(double x) {
    allreduce_sum(&x, 1);
    return x;
  }
  /// Every process's `mine` concatenated in rank order into `all` (resized; it keeps its
  /// capacity between calls), on every process: the counts are summed, then copies of
  /// `mine` zero-padded to their offsets, so every process gets the same bits. Returns
  /// the offset of this process's values in `all`.
  std::size_t gather_concat(const std::vector<double>& mine, std::vector<double>& all);
};

/// The group of one process: every collective is the identity.
class SerialComm final : public Comm {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void allreduce_sum(double*, Index) override {}
  void allreduce_sum(float*, Index) override {}
  void broadcast(double*, Index, int) override {}
  std::vector<std::string> allgather(const std::string& text) override { return {text}; }
  [[noreturn]] void abort(int status) override;
};

/// A SerialComm shared by everything that runs without a launcher.
Comm& serial_comm();

}  // namespace mice
