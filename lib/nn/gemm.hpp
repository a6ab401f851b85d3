// Sequential, allocation-free matrix products for the MLP. Eigen's own products may
// run on OpenMP threads and allocate packing buffers on the heap for large operands;
// these reuse packing buffers sized once, and always run on the calling thread (the
// toolkit parallelizes over environments and MPI ranks, not inside a layer).
#pragma once

#include "lib/types.hpp"

namespace mice::nn {

/// Cache-blocking sizes and packing buffers for products C (m x n) += A B of depth k.
/// Built once for the largest shape; any product may reuse it (blocks never exceed
/// the sizes planned here, so smaller or larger operands only change the speed).
class GemmBlocking {
 public:
  GemmBlocking() = default;
  /// Plans for C of `rows` x `cols` with inner dimension `depth` (all >= 1).
  GemmBlocking(Index rows, Index cols, Index depth);

 private:
  friend struct GemmAccess;
  Index kc_ = 0, mc_ = 0, nc_ = 0;  // Eigen's blocking of the transposed (column-major) problem
  Vec block_a_, block_b_;           // packing buffers
};

/// Row-major m x k operand (a batch, or a block of rows of one).
using ConstRowBlock = Eigen::Ref<const RowMat>;
/// Row-major destination.
using RowBlock = Eigen::Ref<RowMat>;

/// C += A B^T with A m x k and B n x k (B is a weight matrix stored out x in).
void gemm_abt(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking);

/// C += A B with A m x k and B k x n.
void gemm_ab(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking);

/// C += A^T B with A k x m and B k x n.
void gemm_atb(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking);

}  // namespace mice::nn
