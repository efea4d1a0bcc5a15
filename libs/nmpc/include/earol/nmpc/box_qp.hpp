#pragma once
/// \file
/// The per-stage control QP of the box-constrained iLQR (Box-DDP, Tassa, Mansard, Todorov,
/// ICRA 2014):  min ½ δᵀHδ + gᵀδ  s.t. lo ≤ δ ≤ hi,  H ≻ 0, solved by projected Newton
/// (Bertsekas 1982) with an Armijo search along the projection arc. Fixed-size, no heap.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>

#include "earol/nmpc/model.hpp"

namespace earol::nmpc {

using BoxQpMatrix = Eigen::Matrix<double, kInputDim, kInputDim>;

/// `delta` holds the start on entry (projected into the box) and the solution on return.
/// `free` marks the inputs not held at a bound by a gradient pushing outward, and
/// `H_free_llt` is the Cholesky factor of H restricted to them (identity on the clamped
/// ones), from which the feedback gains of the free inputs follow.
void solve_box_qp(const BoxQpMatrix& H, const Input& g, const Input& lo, const Input& hi,
                  Input& delta, std::array<bool, kInputDim>& free,
                  Eigen::LLT<BoxQpMatrix>& H_free_llt);

}  // namespace earol::nmpc
