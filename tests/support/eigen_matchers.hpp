#pragma once
// A Catch2 matcher for Eigen matrices: |actual - expected|_max <= abs_tol + rel_tol |expected|_max.
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <Eigen/Core>

namespace tricept::test {

class MatrixNear : public Catch::MatcherBase<Eigen::MatrixXd> {
 public:
  MatrixNear(Eigen::MatrixXd expected, double rel_tol, double abs_tol = 0.0)
      : expected_(std::move(expected)), rel_(rel_tol), abs_(abs_tol) {}

  bool match(const Eigen::MatrixXd& actual) const override {
    if (actual.rows() != expected_.rows() || actual.cols() != expected_.cols()) return false;
    if (!actual.allFinite()) return false;
    const double scale = expected_.cwiseAbs().maxCoeff();
    return (actual - expected_).cwiseAbs().maxCoeff() <= abs_ + rel_ * scale;
  }

  std::string describe() const override {
    std::ostringstream os;
    os.precision(17);
    os << "is within " << abs_ << " + " << rel_ << " * max|expected| of\n" << expected_;
    return os.str();
  }

 private:
  Eigen::MatrixXd expected_;
  double rel_, abs_;
};

/// `REQUIRE_THAT(Eigen::MatrixXd(a), IsNear(b, 1e-10));`
inline MatrixNear IsNear(const Eigen::MatrixXd& expected, double rel_tol, double abs_tol = 0.0) {
  return MatrixNear(expected, rel_tol, abs_tol);
}

}  // namespace tricept::test

namespace Catch {
template <>
struct StringMaker<Eigen::MatrixXd> {
  static std::string convert(const Eigen::MatrixXd& m) {
    std::ostringstream os;
    os.precision(17);
    os << "\n" << m;
    return os.str();
  }
};
}  // namespace Catch
