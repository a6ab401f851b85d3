#include "lib/nn/gemm.hpp"

#include "lib/error.hpp"

namespace mice::nn {

// Eigen's level-3 blocking interface, pointed at a GemmBlocking's buffers.
struct GemmAccess : Eigen::internal::level3_blocking<double, double> {
  explicit GemmAccess(GemmBlocking& b) {
    m_kc = b.kc_;
    m_mc = b.mc_;
    m_nc = b.nc_;
    m_blockA = b.block_a_.data();
    m_blockB = b.block_b_.data();
  }
};

namespace {

// C (row-major) += A B on the calling thread, with A and B in the given storage orders.
template <int LhsOrder, int RhsOrder>
void run(Index m, Index n, Index k, const double* a, Index lda, const double* b, Index ldb,
         double* c, Index ldc, GemmBlocking& blocking) {
  if (m == 0 || n == 0 || k == 0) return;
  GemmAccess level3(blocking);
  Eigen::internal::general_matrix_matrix_product<Eigen::Index, double, LhsOrder, false, double,
                                                 RhsOrder, false, Eigen::RowMajor, 1>::run(m, n, k,
                                                                                           a, lda,
                                                                                           b, ldb,
                                                                                           c, 1,
                                                                                           ldc, 1.0,
                                                                                           level3,
                                                                                           nullptr);
}

// Throws unless C is m x n and the inner dimensions agree.
void check(Index a_inner, Index b_inner, Index m, Index n, const RowBlock& c, const char* what) {
  if (a_inner != b_inner || c.rows() != m || c.cols() != n) {
    throw InputError(what, "matrix product dimensions do not agree");
  }
}

}  // namespace

GemmBlocking::GemmBlocking(Index rows, Index cols, Index depth) {
  // The row-major product is computed as its column-major transpose: Eigen's M is our n.
  kc_ = std::max<Index>(depth, 1);
  mc_ = std::max<Index>(cols, 1);
  nc_ = std::max<Index>(rows, 1);
  Eigen::internal::computeProductBlockingSizes<double, double, 1, Eigen::Index>(kc_, mc_, nc_, 1);
  block_a_ = Vec::Zero(kc_ * mc_);
  block_b_ = Vec::Zero(kc_ * nc_);
}

void gemm_abt(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking) {
  check(a.cols(), b.cols(), a.rows(), b.rows(), c, "gemm_abt");
  // B^T of a row-major B is column-major with B's row stride.
  run<Eigen::RowMajor, Eigen::ColMajor>(a.rows(), b.rows(), a.cols(), a.data(), a.outerStride(),
                                        b.data(), b.outerStride(), c.data(), c.outerStride(),
                                        blocking);
}

void gemm_ab(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking) {
  check(a.cols(), b.rows(), a.rows(), b.cols(), c, "gemm_ab");
  run<Eigen::RowMajor, Eigen::RowMajor>(a.rows(), b.cols(), a.cols(), a.data(), a.outerStride(),
                                        b.data(), b.outerStride(), c.data(), c.outerStride(),
                                        blocking);
}

void gemm_atb(const ConstRowBlock& a, const ConstRowBlock& b, RowBlock c, GemmBlocking& blocking) {
  check(a.rows(), b.rows(), a.cols(), b.cols(), c, "gemm_atb");
  // A^T of a row-major A is column-major with A's row stride.
  run<Eigen::ColMajor, Eigen::RowMajor>(a.cols(), b.cols(), a.rows(), a.data(), a.outerStride(),
                                        b.data(), b.outerStride(), c.data(), c.outerStride(),
                                        blocking);
}

}  // namespace mice::nn
