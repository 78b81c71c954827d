#pragma once
// The batch benchmarks' inputs (bench_batch.cpp, bench_isa.cpp): the same 4096 points of the
// paper's cube and the same full error models, so that their numbers compare.
#include <random>
#include <vector>

#include <Eigen/Core>

#include "tricept/batch.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/model/paper.hpp"
#include "tricept/model/parameters.hpp"

namespace tricept::bench {

constexpr std::size_t kPoints = 4096;

/// Points of the paper's cube, as array of vectors and as structure of arrays.
struct Points {
  std::vector<double> x, y, z;
  std::vector<Eigen::Vector3d> q;
  Points() {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-79.3, 79.3);
    for (std::size_t k = 0; k < kPoints; ++k) {
      q.emplace_back(2.0 + u(rng), u(rng), 685.0 + u(rng));
      x.push_back(q.back()[0]);
      y.push_back(q.back()[1]);
      z.push_back(q.back()[2]);
    }
  }
  PointsSoA soa() const { return {x, y, z}; }
};

inline const Points& points() {
  static const Points p;
  return p;
}

/// The full model's 31 deviations, each an input; `correlated` false: of 5 um or 1e-5 each
/// (variance 25e-6), independent; true: beside a thermal input, U_x dense (a calibration's
/// posterior: every pair correlated by 0.3).
inline ErrorModel full_model(bool correlated) {
  const CircularDesign d;
  ErrorModel m = paper_error_model(d, paper_input_covariance());
  m.inputs.clear();
  for (int k = 0; k < kParameterCount; ++k) {
    Input x;
    x.name = parameter_name(k);
    x.direction[k] = 1.0;
    m.inputs.push_back(x);
  }
  if (!correlated) {
    m.U_x = Eigen::MatrixXd::Identity(kParameterCount, kParameterCount) * 25e-6;
    return m;
  }
  Input t;
  t.name = "thermal.shop";
  t.direction = thermal_direction(m.geometry, {11.5e-6, 11.5e-6, 23e-6, 11.5e-6});
  m.inputs.push_back(t);
  const int n = m.size();
  Eigen::VectorXd s = Eigen::VectorXd::Constant(n, 5e-3);
  s.segment<3>(parameter::rod_scale(0)).setConstant(1e-5);
  s[n - 1] = 0.6;
  const Eigen::MatrixXd C = 0.7 * Eigen::MatrixXd::Identity(n, n) + 0.3 * Eigen::MatrixXd::Ones(n, n);
  m.U_x = s.asDiagonal() * C * s.asDiagonal();
  return m;
}

}  // namespace tricept::bench
