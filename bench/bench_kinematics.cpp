// Benchmarks of the per-point paths, on points spread over the paper's cube.
// Run: build/bench/tricept_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "tricept/autodiff/full_sensitivity.hpp"
#include "tricept/autodiff/full_sensitivity_at_pose.hpp"
#include "tricept/autodiff/sensitivity.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/model/paper.hpp"
#include "tricept/uncertainty/propagation.hpp"
#include "tricept/uncertainty/sensitivity_paper.hpp"

using namespace tricept;

namespace {

struct Fixture {
  CircularDesign design;
  Geometry<double> geometry = make_geometry(design);
  std::vector<Eigen::Vector3d> points;
  std::vector<InverseResult<double>> ik;
  Eigen::Matrix<double, 5, 5> U_x = paper_input_covariance();

  Fixture() {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    const Eigen::Vector3d centre(2, 0, 685);
    for (int i = 0; i < 1024; ++i) {
      points.push_back(centre + 158.6 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
      ik.push_back(inverse_kinematics(geometry, points.back()));
    }
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_InverseKinematicsAndRods(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(inverse_kinematics(f.geometry, f.points[i++ & 1023]));
  }
}
BENCHMARK(BM_InverseKinematicsAndRods);

void BM_ForwardKinematicsCold(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(forward_kinematics(f.geometry, f.ik[i++ & 1023].rods));
  }
}
BENCHMARK(BM_ForwardKinematicsCold);

void BM_ForwardKinematicsWarm(benchmark::State& state) {
  // Servo use: start from the previous cycle's pose, here a pose about 0.1 mm away.
  const Fixture& f = fixture();
  std::vector<Pose<double>> starts;
  for (const auto& r : f.ik) starts.push_back({r.pose.alpha + 1e-4, r.pose.beta - 1e-4, r.pose.z + 0.1});
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & 1023;
    benchmark::DoNotOptimize(forward_kinematics(f.geometry, f.ik[k].rods, starts[k]));
  }
}
BENCHMARK(BM_ForwardKinematicsWarm);

void BM_SensitivityPaper(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& r = f.ik[i++ & 1023];
    benchmark::DoNotOptimize(sensitivity_paper(f.design, r.pose, r.rods));
  }
}
BENCHMARK(BM_SensitivityPaper);

void BM_SensitivityPaperNoCondition(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& r = f.ik[i++ & 1023];
    benchmark::DoNotOptimize(sensitivity_paper(f.design, r.pose, r.rods, 1e-12, false));
  }
}
BENCHMARK(BM_SensitivityPaperNoCondition);

void BM_SensitivityAutodiff(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& r = f.ik[i++ & 1023];
    benchmark::DoNotOptimize(sensitivity_autodiff(f.design, r.pose, r.rods));
  }
}
BENCHMARK(BM_SensitivityAutodiff);

void BM_SensitivityFullModel(benchmark::State& state) {
  // dQ/dtheta for all 31 deviations of the full error model (items a-g), with the condition check.
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& r = f.ik[i++ & 1023];
    benchmark::DoNotOptimize(full_sensitivity(f.geometry, r.trig, r.pose.z, r.rods));
  }
}
BENCHMARK(BM_SensitivityFullModel);

void BM_SensitivityFullModelAtPose(benchmark::State& state) {
  // The IFT alone: both autodiff passes and the 3x3 solve, without the condition number.
  const Fixture& f = fixture();
  std::size_t i = 0;
  Eigen::Matrix<double, 3, kParameterCount> J;
  for (auto _ : state) {
    const auto& r = f.ik[i++ & 1023];
    benchmark::DoNotOptimize(full_sensitivity_at_pose(f.geometry, r.trig, r.pose.z, r.rods, J));
    benchmark::DoNotOptimize(J);
  }
}
BENCHMARK(BM_SensitivityFullModelAtPose);

void BM_CovariancePerPoint(benchmark::State& state) {
  // The whole per-point job: IK, autodiff sensitivity, U_y = A U_x A^T.
  const Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto ik = inverse_kinematics(f.geometry, f.points[i++ & 1023]);
    const Sensitivity A = sensitivity_autodiff(f.design, ik.pose, ik.rods);
    benchmark::DoNotOptimize(propagate(A.J_Q_x, f.U_x));
  }
}
BENCHMARK(BM_CovariancePerPoint);

}  // namespace

BENCHMARK_MAIN();
