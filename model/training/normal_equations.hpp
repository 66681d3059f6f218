// The normal equations A'A s = A'T of the ELM's output layer, A = [H 1] (the column of ones only
// with an output bias).
#pragma once

#include <cstddef>

namespace gyrogate::model::training {

// hidden: n x l, column-major (leading dimension n); targets: n. Writes gram ((l+b) x (l+b),
// column-major, symmetric and complete) and rhs (l+b), b = 1 with an output bias, else 0.
// Dot products of columns over blocks of rows that stay in cache, each with eight partial sums
// combined in a fixed order: vectorised (AVX-512, AVX2 or SSE2, picked at run time) with the
// same operations in every version, so one training set gives the same bits, hence the same
// model file, on every x86-64 machine.
void accumulate_normal_equations(const double* hidden, std::size_t n, std::size_t l,
                                 const double* targets, bool output_bias, double* gram,
                                 double* rhs);

}  // namespace gyrogate::model::training
