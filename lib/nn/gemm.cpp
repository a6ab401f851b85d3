#include "lib/nn/gemm.hpp"

#include "lib/error.hpp"

namespace mice::nn {

// Eigen's level-3 blocking interface, pointed at a BasicGemmBlocking's buffers.
template <typename S>
struct GemmAccess : Eigen::internal::level3_blocking<S, S> {
  explicit GemmAccess(BasicGemmBlocking<S>& b) {
    this->m_kc = b.kc_;
    this->m_mc = b.mc_;
    this->m_nc = b.nc_;
    this->m_blockA = b.block_a_.data();
    this->m_blockB = b.block_b_.data();
  }
};

namespace {

// C (row-major) += A B on the calling thread, with A and B in the given storage orders.
template <int LhsOrder, int RhsOrder, typename S>
void run(Index m, Index n, Index k, const S* a, Index lda, const S* b, Index ldb, S* c, Index ldc,
         BasicGemmBlocking<S>& blocking) {
  if (m == 0 || n == 0 || k == 0) return;
  GemmAccess<S> level3(blocking);
  Eigen::internal::general_matrix_matrix_product<Eigen::Index, S, LhsOrder, false, S, RhsOrder,
                                                 false, Eigen::RowMajor, 1>::run(m, n, k, a, lda, b,
                                                                                 ldb, c, 1, ldc,
                                                                                 S(1), level3,
                                                                                 nullptr);
}

// Throws unless C is m x n and the inner dimensions agree.
template <typename Dst>
void check(Index a_inner, Index b_inner, Index m, Index n, const Dst& c, const char* what) {
  if (a_inner != b_inner || c.rows() != m || c.cols() != n) {
    throw InputError(what, "matrix product dimensions do not agree");
  }
}

// The three products for either scalar type.
template <typename A, typename C, typename S>
void abt(const A& a, const A& b, C& c, BasicGemmBlocking<S>& blocking) {
  check(a.cols(), b.cols(), a.rows(), b.rows(), c, "gemm_abt");
  // B^T of a row-major B is column-major with B's row stride.
  run<Eigen::RowMajor, Eigen::ColMajor>(a.rows(), b.rows(), a.cols(), a.data(), a.outerStride(),
                                        b.data(), b.outerStride(), c.data(), c.outerStride(),
                                        blocking);
}

template <typename A, typename C, typename S>
void ab(const A& a, const A& b, C& c, BasicGemmBlocking<S>& blocking) {
  check(a.cols(), b.rows(), a.rows(), b.cols(), c, "gemm_ab");
  run<Eigen::RowMajor, Eigen::RowMajor>(a.rows(), b.cols(), a.cols(), a.data(), a.outerStride(),
                                        b.data(), b.outerStride(), c.data(), c.outerStride(),
                                        blocking);
}

template <typename A, typename C, typename S>
void atb(const A& a, const A& b, C& c, BasicGemmBlocking<S>& blocking) {
  check(a.rows(), b.rows(), a.cols(), b.cols(), c, "gemm_atb");
  // A^T of a row-major A is column-major with A's row stride.
  run<Eigen::ColMajor, Eigen::RowMajor>(a.cols(), b.cols(), a.rows(), a.data(), a.outerStride(),
                                        b.data(), b.outerStride(), c.data(), c.outerStride(),
                                        blocking);
}

}  // namespace

template <typename S>
BasicGemmBlocking<S>::BasicGemmBlocking(Index rows, Index cols, Index depth) {
  // The row-major product is computed as its column-major transpose: Eigen's M is our n.
  kc_ = std::max<Index>(depth, 1);
  mc_ = std::max<Index>(cols, 1);
  nc_ = std::max<Index>(rows, 1);
  Eigen::internal::computeProductBlockingSizes<S, S, 1, Eigen::Index>(kc_, mc_, nc_, 1);
  block_a_.setZero(kc_ * mc_);
  block_b_.setZero(kc_ * nc_);
}

template class BasicGemmBlocking<double>;
template class BasicGemmBlocking<float>;

void gemm_abt(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking) {
  abt(a, b, c, blocking);
}
void gemm_abt(const ConstRowBlockF& a, const ConstRowBlockF& b, RowBlockF c,
              GemmBlockingF& blocking) {
  abt(a, b, c, blocking);
}
void gemm_ab(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking) {
  ab(a, b, c, blocking);
}
void gemm_ab(const ConstRowBlockF& a, const ConstRowBlockF& b, RowBlockF c,
             GemmBlockingF& blocking) {
  ab(a, b, c, blocking);
}
void gemm_atb(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking) {
  atb(a, b, c, blocking);
}
void gemm_atb(const ConstRowBlockF& a, const ConstRowBlockF& b, RowBlockF c,
              GemmBlockingF& blocking) {
  atb(a, b, c, blocking);
}

}  // namespace mice::nn
