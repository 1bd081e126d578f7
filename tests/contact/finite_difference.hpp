#pragma once
// Generic central finite differences for the contact tests.
//
//   fd_gradient(f, x, h)[k]   = (f(x + h e_k) - f(x - h e_k)) / (2h)          (error O(h^2))
//   fd_jacobian(g, x, h)(:,k) = (g(x + h e_k) - g(x - h e_k)) / (2h)
// f: Eigen::VectorXd -> double, g: Eigen::VectorXd -> Eigen::VectorXd (any fixed size that
// converts). Used as: gradient vs fd_gradient(value), Hessian vs fd_jacobian(gradient).
//
// expect_close(a, b, rtol, atol): |a - b|_max <= atol + rtol |b|_max, as a gtest assertion with
// the two matrices printed on failure.

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace tearlab::contact::test {

template <class F>
Eigen::VectorXd fd_gradient(const F& f, const Eigen::VectorXd& x, double h) {
  Eigen::VectorXd g(x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    Eigen::VectorXd xp = x, xm = x;
    xp(k) += h;
    xm(k) -= h;
    g(k) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return g;
}

template <class G>
Eigen::MatrixXd fd_jacobian(const G& g, const Eigen::VectorXd& x, double h) {
  const Eigen::VectorXd g0 = g(x);
  Eigen::MatrixXd j(g0.size(), x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    Eigen::VectorXd xp = x, xm = x;
    xp(k) += h;
    xm(k) -= h;
    const Eigen::VectorXd gp = g(xp), gm = g(xm);
    j.col(k) = (gp - gm) / (2.0 * h);
  }
  return j;
}

template <class A, class B>
::testing::AssertionResult close(const Eigen::MatrixBase<A>& a_in, const Eigen::MatrixBase<B>& b_in,
                                 double rtol, double atol) {
  // Evaluated into their own (fixed-size where possible) plain types, compared entry by entry.
  const typename A::PlainObject a = a_in;
  const typename B::PlainObject b = b_in;
  if (a.rows() != b.rows() || a.cols() != b.cols())
    return ::testing::AssertionFailure() << "shape mismatch";
  double err = 0.0, ref = 0.0;
  for (Eigen::Index c = 0; c < a.cols(); ++c)
    for (Eigen::Index r = 0; r < a.rows(); ++r) {
      err = std::max(err, std::abs(a(r, c) - b(r, c)));
      ref = std::max(ref, std::abs(b(r, c)));
    }
  if (err <= atol + rtol * ref) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os << "max error " << err << " > " << atol << " + " << rtol << " * " << ref << "\nactual:\n"
     << a << "\nexpected:\n"
     << b;
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace tearlab::contact::test
