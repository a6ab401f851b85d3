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
/// Compressed sparse row matrix: fast row access and parallel products with dense vectors.
using SpMat = Eigen::SparseMatrix<double, Eigen::RowMajor, std::int64_t>;
/// Compressed sparse column matrix: the layout SuiteSparse factorizes.
using SpMatCol = Eigen::SparseMatrix<double, Eigen::ColMajor, std::int64_t>;
/// (row, column, value) entry used to assemble sparse matrices.
using Triplet = Eigen::Triplet<double, std::int64_t>;
/// Index type for states, actions and matrix rows.
using Index = std::int64_t;

}  // namespace mice
