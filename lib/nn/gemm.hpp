// Sequential, allocation-free matrix products for the MLP. Eigen's own products may
// run on OpenMP threads and allocate packing buffers on the heap for large operands;
// these reuse packing buffers sized once, and always run on the calling thread (the
// toolkit parallelizes over environments and MPI ranks, not inside a layer).
// Double and float operands (the MLP's two compute precisions) share one implementation.
#pragma once

#include "lib/types.hpp"

namespace mice::nn {

/// Cache-blocking sizes and packing buffers for products C (m x n) += A B of depth k,
/// in scalar type S (double or float). Built once for the largest shape; any product
/// may reuse it (blocks never exceed the sizes planned here, so smaller or larger
/// operands only change the speed).
template <typename S>
class BasicGemmBlocking {
 public:
  BasicGemmBlocking() = default;
  /// Plans for C of `rows` x `cols` with inner dimension `depth` (all >= 1).
  BasicGemmBlocking(Index rows, Index cols, Index depth);

 private:
  template <typename>
  friend struct GemmAccess;
  Index kc_ = 0, mc_ = 0, nc_ = 0;  // Eigen's blocking of the transposed (column-major) problem
  Eigen::Matrix<S, Eigen::Dynamic, 1> block_a_, block_b_;  // packing buffers
};

/// Blocking of double products.
using GemmBlocking = BasicGemmBlocking<double>;
/// Blocking of float products.
using GemmBlockingF = BasicGemmBlocking<float>;

/// Row-major m x k operand (a batch, or a block of rows of one).
using ConstRowBlock = Eigen::Ref<const RowMat>;
/// Row-major destination.
using RowBlock = Eigen::Ref<RowMat>;
/// The float counterparts.
using ConstRowBlockF = Eigen::Ref<const RowMatF>;
using RowBlockF = Eigen::Ref<RowMatF>;

/// C += A B^T with A m x k and B n x k (B is a weight matrix stored out x in).
void gemm_abt(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking);
void gemm_abt(const ConstRowBlockF& a, const ConstRowBlockF& b, RowBlockF c,
              GemmBlockingF& blocking);

/// C += A B with A m x k and B k x n.
void gemm_ab(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking);
void gemm_ab(const ConstRowBlockF& a, const ConstRowBlockF& b, RowBlockF c,
             GemmBlockingF& blocking);

/// C += A^T B with A k x m and B k x n.
void gemm_atb(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking);
void gemm_atb(const ConstRowBlockF& a, const ConstRowBlockF& b, RowBlockF c,
              GemmBlockingF& blocking);

}  // namespace mice::nn
