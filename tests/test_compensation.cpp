// Compensation of a program for a calibrated machine (tricept/compensation/compensate.hpp):
// the defining equation by an independent route (double kinematics, not the Jet pass), a
// machine shifted as a whole (Q_c = Q - d exactly), and the statuses.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "tricept/compensation.hpp"
#include "tricept/kinematics.hpp"
#include "tricept/model/parameters.hpp"

using namespace tricept;

namespace {

/// The paper's machine with every deviation of theta drawn (joints 20 um, rods' offsets 10 um and
/// scales 3e-5, the central joint and the tool 20 um): a machine as rich as a real one.
Geometry<double> deviated_machine(std::mt19937_64& rng, const Geometry<double>& nominal) {
  std::normal_distribution<double> n;
  ParameterVector<double> theta;
  for (int k = 0; k < kParameterCount; ++k) theta[k] = (k >= parameter::rod_scale(0) ? 3e-5 : 0.02) * n(rng);
  return perturbed_geometry(nominal, theta);
}

}  // namespace

TEST_CASE("Compensation: the machine driven by the controller's IK of Q_c reaches Q, where Q itself misses",
          "[compensation]") {
  const Geometry<double> nominal = make_geometry(CircularDesign{});
  std::mt19937_64 rng(GENERATE(1, 2, 3, 4));
  const Geometry<double> machine = deviated_machine(rng, nominal);
  std::uniform_real_distribution<double> u(-75.0, 75.0);
  double worst_before = 0.0, worst_after = 0.0, least_before = 1e9;
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d Q(2.0 + u(rng), u(rng), 685.0 + u(rng));
    const CompensationResult c = compensate_point(nominal, machine, Q);
    REQUIRE(c.status == Status::ok);
    CHECK(c.iterations <= 4);  // Newton from Q_c = Q, deviations of tens of um
    // Independently: the double kinematics of the commanded point, as a controller runs them.
    const InverseResult<double> ik = inverse_kinematics(nominal, c.commanded_point);
    REQUIRE(ik.status == Status::ok);
    CHECK((ik.commanded - c.commanded_lengths).cwiseAbs().maxCoeff() <= 1e-9);
    const ForwardResult<double> reached = forward_kinematics_commanded(machine, ik.commanded);
    REQUIRE(reached.status == Status::ok);
    const double after = (reached.point - Q).norm();
    CHECK(after <= 2e-9);
    worst_after = std::max(worst_after, after);
    // Uncompensated, the program misses by the deviations' effect.
    const ForwardResult<double> plain = forward_kinematics_commanded(machine, inverse_kinematics(nominal, Q).commanded);
    const double before = (plain.point - Q).norm();
    worst_before = std::max(worst_before, before);
    least_before = std::min(least_before, before);
    // The correction undoes the miss to first order: Q_c - Q is about Q - FK_machine(IK(Q)).
    CHECK((c.commanded_point - Q + (plain.point - Q)).norm() <= 1e-3 * before + 1e-9);
  }
  INFO("miss before " << least_before << " to " << worst_before << " mm, after at most " << worst_after << " mm");
  CHECK(least_before > 1e-3);
}

TEST_CASE("Compensation of a machine shifted as a whole is the shift, exactly", "[compensation]") {
  // Every fixed part (base joints, central joint) moved by d: the machine's FK is the nominal's
  // plus d, so Q_c = Q - d.
  const Geometry<double> nominal = make_geometry(CircularDesign{});
  Geometry<double> shifted = nominal;
  const Eigen::Vector3d d(0.012, -0.034, 0.021);
  for (int i = 0; i < kRodCount; ++i) shifted.base_joints[i] += d;
  shifted.central_joint += d;
  for (const Eigen::Vector3d& Q : {Eigen::Vector3d(2, 0, 685), Eigen::Vector3d(-60, 70, 760), Eigen::Vector3d(80, -79, 610)}) {
    const CompensationResult c = compensate_point(nominal, shifted, Q);
    REQUIRE(c.status == Status::ok);
    CHECK((c.commanded_point - (Q - d)).cwiseAbs().maxCoeff() <= 1e-9);
  }
}

TEST_CASE("Compensation statuses: out of stroke, singular, a non-finite target", "[compensation]") {
  const Geometry<double> nominal = make_geometry(CircularDesign{});
  Geometry<double> longer = nominal;
  longer.rod_offset = Eigen::Vector3d::Constant(-0.5);  // the machine's rods read 0.5 mm long
  // On the z axis with every rod 0.1 mm inside the stroke's upper end: the machine, whose rods
  // read 0.5 mm long, must be commanded 0.4 mm beyond it to get there.
  const ForwardResult<double> f = forward_kinematics(nominal, Eigen::Vector3d(Eigen::Vector3d::Constant(nominal.stroke_max - 0.1)));
  REQUIRE(f.status == Status::ok);
  const Eigen::Vector3d Q = f.point;
  const CompensationResult c = compensate_point(nominal, longer, Q);
  CHECK(c.status == Status::out_of_stroke);
  CHECK(c.residual_mm <= 1e-9);  // converged all the same: Q_c is given, with its status
  // On the y axis (Q_x = Q_z = 0) the controller's IK has no determined pose.
  CHECK(compensate_point(nominal, nominal, Eigen::Vector3d(0, 500, 0)).status == Status::singular);
  CHECK(compensate_point(nominal, nominal, Eigen::Vector3d(NAN, 0, 700)).status == Status::invalid_input);
  // The nominal machine needs no correction: Q_c = Q.
  const CompensationResult same = compensate_point(nominal, nominal, Eigen::Vector3d(10, 20, 700));
  REQUIRE(same.status == Status::ok);
  CHECK((same.commanded_point - Eigen::Vector3d(10, 20, 700)).norm() <= 1e-12);
  CHECK(same.iterations == 1);
}
