#pragma once
// A dense symmetric matrix assembled from the forms' Hessian blocks (fem/forms.hpp), for tests
// that compare a form's Hessian with finite differences or read its eigenvalues.
#include <cstddef>

#include <Eigen/Core>

#include "fem/forms.hpp"

namespace tearlab::fem::testing {

class DenseSink : public HessianSink {
 public:
  explicit DenseSink(int n) : H(Eigen::MatrixXd::Zero(n, n)) {}
  void add(const int* dofs, int n, const double* block) override {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (dofs[i] >= 0 && dofs[j] >= 0) H(dofs[i], dofs[j]) += block[static_cast<std::ptrdiff_t>(j) * n + i];
  }
  Eigen::MatrixXd H;
};

}  // namespace tearlab::fem::testing
