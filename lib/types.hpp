// Eigen aliases used throughout the toolkit. Defined once, here.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <cstdint>

namespace mice {

/// Dense column vector of doubles.
using Vec = Eigen::VectorXd;
/// Dense column-major matrix of doubles.
using Mat = Eigen::MatrixXd;
/// Dense row-major matrix (tables indexed [state][action], batches [sample][feature]).
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Single-precision vector and row-major batch (the networks' float compute path).
using VecF = Eigen::VectorXf;
using RowMatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Compressed sparse row matrix with 32-bit indices (up to 2^31 non-zeros): fast row
/// access, and less memory traffic per non-zero in the solvers' products.
using SpMat = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
/// (row, column, value) entry used to assemble sparse matrices.
using Triplet = Eigen::Triplet<double, int>;
/// Index type for states, actions and matrix rows.
using Index = std::int64_t;

}  // namespace mice
