#!/usr/bin/env python3
"""A mutation campaign over the core (run by hand, not in CI: about an hour on 2 cores).

Each mutant is one plausible one-line bug (a sign, a dropped term, a missing rounding, a wrong
constant) in the sensitivities, the propagation, the calibration's covariance, the certified
enclosures and their rounding, the cube bound, the budget, the samplers, the coverage factors and
the batch kernels. It is applied alone to the source tree, the suite rebuilt incrementally in
BUILD (-O1, the library at -O2, as the sanitizer stage builds it), the tests that cover that
code run, and the file restored. A mutant is killed when a test fails (or the run exceeds its
time limit); it survives when they all pass. Prints a Markdown table (docs/reliability.md,
"Mutation campaign").

Usage: tools/mutants.py [--build DIR] [--only ID,...]
"""
import argparse
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# (id, file, text, replacement, Catch2 test spec, what it is)
MUTANTS = [
    ("S1", "include/tricept/uncertainty/sensitivity_paper.hpp", "-(W33.inverse() * paper_W3x5(", "(W33.inverse() * paper_W3x5(",
     "[sensitivity]", "eq. 20: the sign of M_3x5 = -W^-1 W_3x5"),
    ("S2", "include/tricept/uncertainty/sensitivity_paper.hpp", "-(paper_F(t).inverse() * paper_G(", "(paper_F(t).inverse() * paper_G(",
     "[sensitivity]", "eq. 20: the sign of M_3x3 = -F^-1 G"),
    ("S3", "include/tricept/kinematics/inverse.hpp", "  z = w - q[2];", "  z = w + q[2];", "[kinematics]",
     "inverse kinematics: z = w + q_z"),
    ("S4", "include/tricept/autodiff/full_sensitivity_at_pose.hpp", "J_f_theta(i, parameter::base_joint(i, k)) = -f.v[k];",
     "J_f_theta(i, parameter::base_joint(i, k)) = f.v[k];", "[sensitivity],[full],[calibration]",
     "full model: the sign of a base joint's column"),
    ("P1", "include/tricept/uncertainty/propagation.hpp", "A * U_x * A.transpose();", "A * Eigen::Matrix<double, N, N>(U_x.diagonal().asDiagonal()) * A.transpose();",
     "[propagation]", "U_y = A U_x A^T with the correlations dropped"),
    ("P2", "include/tricept/uncertainty/propagation.hpp", "U.diagonal().cwiseMax(0.0).cwiseSqrt()", "U.diagonal().cwiseMax(0.0)",
     "[uncertainty],[cli]", "standard uncertainties without the square root"),
    ("T1", "include/tricept/uncertainty/type_b.hpp", "case Distribution::rectangular: return a / std::sqrt(3.0);",
     "case Distribution::rectangular: return a / 3.0;", "[type-b]", "rectangular u = a / 3"),
    ("T2", "include/tricept/uncertainty/type_b.hpp", "case Distribution::triangular: return a / std::sqrt(6.0);",
     "case Distribution::triangular: return a / std::sqrt(3.0);", "[type-b]", "triangular u = a / sqrt(3)"),
    ("R1", "include/tricept/uncertainty/random.hpp", "return scale * (rng.uniform() + rng.uniform() - 1.0);",
     "return scale * (2.0 * rng.uniform() - 1.0) / std::sqrt(2.0);", "[samplers]",
     "triangular drawn as a rectangle of the same variance"),
    ("R2", "include/tricept/uncertainty/random.hpp", "return scale * std::sin(std::numbers::pi * (rng.uniform() - 0.5));",
     "return scale * std::sqrt(0.5) * (rng.uniform() < 0.5 ? -1.0 : 1.0);", "[samplers]",
     "U-shaped drawn as two points of the same variance"),
    ("R3", "include/tricept/uncertainty/random.hpp", "(static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53",
     "(static_cast<double>(next() >> 12) + 0.5) * 0x1.0p-53", "[samplers],[random]", "uniform on (0, 1/2)"),
    ("R4", "include/tricept/uncertainty/random.hpp", "return static_cast<std::uint64_t>(m >> 64);",
     "return static_cast<std::uint64_t>(m >> 64) % (n > 1 ? n - 1 : 1);", "[random]", "bounded integers that never reach n - 1"),
    ("M1", "include/tricept/uncertainty/monte_carlo.txx", "if (h >= 2 && detail::adaptive_stable(", "if (h >= 2 || detail::adaptive_stable(",
     "[adaptive]", "the adaptive run stops after two batches"),
    ("C1", "include/tricept/uncertainty/coverage.txx", "return 2.0 * boost::math::gamma_q_inv(1.5, 1.0 - p, detail::QuantilePolicy());",
     "return 2.0 * boost::math::gamma_p_inv(1.5, p, detail::QuantilePolicy());", "[coverage]",
     "chi-square upper quantile from p, not from the exact 1 - p"),
    ("C2", "include/tricept/uncertainty/coverage.txx", "return std::numbers::sqrt2 * boost::math::erf_inv(p, detail::QuantilePolicy());",
     "return std::numbers::sqrt2 * boost::math::erfc_inv(2.0 * (1.0 - (0.5 + 0.5 * p)), detail::QuantilePolicy());", "[coverage]",
     "k_p from the rounded 0.5 + 0.5 p (the old route)"),
    ("B1", "include/tricept/uncertainty/budget.hpp", "b.covariance_share[k] = b.variance[k] > 0.0 ? off / b.variance[k] : 0.0;",
     "b.covariance_share[k] = 0.0;", "[budget]", "the covariance terms' share dropped"),
    ("B2", "include/tricept/uncertainty/budget.hpp", "A(k, i) * A(k, i) * U_x(i, i) / b.variance[k]",
     "std::abs(A(k, i)) * U_x(i, i) / b.variance[k]", "[budget]", "a share with |c| for c^2"),
    ("I1", "include/tricept/certify/interval.hpp", "{ return Interval(down(lo), up(hi)); }", "{ return Interval(lo, hi); }",
     "[interval]", "no outward rounding"),
    ("I2", "include/tricept/certify/interval.hpp", "return x - (std::abs(x) * 0x1p-52 + kStepFloor);",
     "return x - kStepFloor;", "[interval]", "rounding down by the fixed floor only (no relative step)"),
    ("I3", "include/tricept/certify/interval.hpp", "const double l = a.lo_ > 0.0 ? down(std::sqrt(a.lo_)) : 0.0;",
     "const double l = a.lo_ > 0.0 ? std::sqrt(a.lo_) : 0.0;", "[interval]", "sqrt's lower end not rounded down"),
    ("I4", "include/tricept/certify/interval.hpp",
     "return outward(std::min(std::min(p0, p1), std::min(p2, p3)), std::max(std::max(p0, p1), std::max(p2, p3)));\n  }\n  /// By a double",
     "return outward(std::min(p0, p3), std::max(p0, p3));\n  }\n  /// By a double", "[interval],[inclusion]",
     "a product of intervals from two of its four corner products"),
    ("Q1", "include/tricept/certify/cube_bound.txx", "  out.side_upper = hi;", "  out.side_upper = out.attained.side;", "[cube]",
     "the cube bound is the attained side"),
    ("Q2", "include/tricept/certify/cube_bound.txx", "if (rod.lo() > c.g.stroke_max || rod.hi() < c.g.stroke_min) return true;",
     "if (rod.hi() > c.g.stroke_max || rod.hi() < c.g.stroke_min) return true;", "[cube]",
     "a box ruled out when a rod only reaches beyond the stroke"),
    ("Q3", "include/tricept/certify/cube_bound.txx", "const Box P{w.box.lo + h * s, w.box.hi + h * s};",
     "const Box P{w.box.lo + 0.5 * h * s, w.box.hi + 0.5 * h * s};", "[cube]", "the cube's corners at half its half-side"),
    ("K1", "include/tricept/calibration/calibrate.txx", "S.topLeftCorner(q, q) += Ninv - Ninv * Lambda * Ninv;",
     "S.topLeftCorner(q, q) += Ninv;", "[calibration]", "MAP: the noise term without the prior's correction"),
    ("K2", "include/tricept/calibration/calibrate.txx", "G.topRightCorner(q, c) = -K;", "G.topRightCorner(q, c) = K;",
     "[calibration]", "consider analysis: the sign of the cross term"),
    ("K3", "include/tricept/calibration/calibrate.txx", "out.covariance = 0.5 * (out.covariance + out.covariance.transpose()).eval();",
     "out.covariance = (out.s0_squared * 0.5 * (out.covariance + out.covariance.transpose())).eval();", "[calibration]",
     "the covariance scaled by s0^2"),
    ("K4", "include/tricept/calibration/calibrate.txx", "out.chi2_passed = chi2 >= out.chi2_low && chi2 <= out.chi2_high;",
     "out.chi2_passed = chi2 <= out.chi2_high;", "[calibration]", "the chi-square test one-sided (too good a fit passes)"),
    ("K5", "include/tricept/calibration/calibrate.txx", "out.dof = out.residual_count - out.unknowns;", "out.dof = out.residual_count;",
     "[calibration]", "degrees of freedom without the unknowns"),
    ("K6", "include/tricept/calibration/calibrate.txx", "Lambda.topLeftCorner(p, p) = llt.solve(Eigen::MatrixXd::Identity(p, p));",
     "Lambda.topLeftCorner(p, p) = 0.5 * llt.solve(Eigen::MatrixXd::Identity(p, p));", "[calibration]",
     "MAP: half the prior's information"),
    ("K7", "include/tricept/calibration/calibrate.txx", "Jw.middleRows(3 * k, 3) *= w;", "Jw.middleRows(3 * k, 3) *= w * w;",
     "[calibration]", "robust weights applied squared in the covariance"),
    # Issue 58's audit: four mutants today's suite let through, and three kills that rested on one
    # indirect check, each with a test that states the property it protects.
    ("U1", "src/io/measurements.cpp", "m.covariance *= unit_mm * unit_mm;", "m.covariance *= unit_mm;",
     "calibrate --points-unit: the covariance columns*", "covariance columns converted by the points' unit once, not squared"),
    ("G1", "src/io/path_input.cpp", "offset[a] = value[\"IJK\"[a] - 'A'] * unit_;", "offset[a] = value[\"IJK\"[a] - 'A'];",
     "[path]", "G20: an arc's centre offsets I, J, K not in inches"),
    ("G2", "src/io/path_input.cpp", "arc(motion_ == 2, to", "arc(motion_ == 3, to", "[path]", "G2 and G3 swapped"),
    ("L1", "src/linuxcnc/tricept_kins.cpp", "fk = tricept::forward_kinematics(machine, lengths, start.pose);",
     "fk = tricept::forward_kinematics(machine, lengths);", "ctest:^linuxcnc_module$",
     "LinuxCNC module: the forward kinematics not warm-started from the previous cycle"),
    ("K8", "include/tricept/calibration/calibrate.txx", "T * Eigen::Matrix<double, 6, 6>(Cr) * T.transpose();",
     "T.transpose() * Eigen::Matrix<double, 6, 6>(Cr) * T;", "The registration's stated covariance*",
     "the registration's covariance T^T Cr T for T Cr T^T"),
    ("T3", "include/tricept/calibration/measurement.hpp",
     "Sigma = s_r * s_r * uu + s_t * s_t * (Eigen::Matrix3d::Identity() - uu);",
     "Sigma = s_t * s_t * uu + s_r * s_r * (Eigen::Matrix3d::Identity() - uu);", "simulate's tracker noise*",
     "the tracker's range and transverse terms swapped"),
    ("T4", "include/tricept/uncertainty/type_b.hpp", "case Distribution::normal: return a / coverage_factor;",
     "case Distribution::normal: return a / coverage_factor / coverage_factor;", "Config variants that are valid",
     "a normal input's u divided by k twice"),
    ("O1", "src/app/option_text.cpp", "if (parts.size() != static_cast<std::size_t>(N)) {", "if (parts.size() > static_cast<std::size_t>(N)) {",
     "path --work-offset*,A tracker: simulate draws*", "a typed option's text with too few numbers let through to the number parser"),
    ("O2", "src/app/option_text.cpp", "return text == \"instrument\" ? MeasurementFrame::instrument : MeasurementFrame::machine;",
     "return MeasurementFrame::machine;", "[calibration]", "--frame instrument read as machine"),
    ("Z1", "src/io/interrupt.cpp", "if (token->load()) throw Interrupted(0);", "if (false && token->load()) throw Interrupted(0);",
     "ctest:python_test_documents", "an analysis' own cancellation token not polled"),
    # Issue 53's stiffness at a pose, issue 52's subview and Python results (2026-12-24).
    ("F1", "include/tricept/stiffness/stiffness.hpp",
     "const Eigen::Matrix3d omega_dP0 = e_y * angles_dP0.row(1) - Ry_ex * angles_dP0.row(0);",
     "const Eigen::Matrix3d omega_dP0 = Ry_ex * angles_dP0.row(0) - e_y * angles_dP0.row(1);", "[stiffness]",
     "stiffness: the central rod's guide turning the wrong way"),
    ("F2", "include/tricept/stiffness/stiffness.hpp", "const double k = 1.0 / (1.0 / s.drive[i] + l / (s.rod_E[i] * s.rod_A[i]));",
     "const double k = 1.0 / (1.0 / s.drive[i]);", "[stiffness]", "stiffness: a rod's tube left out of its series compliance"),
    ("F3", "include/tricept/stiffness/loads.hpp",
     "for (const PointMass& m : loads.masses) w += platform_wrench(k.R * m.at, m.mass * loads.gravity);",
     "for (const PointMass& m : loads.masses) w += platform_wrench(Eigen::Vector3d::Zero(), m.mass * loads.gravity);",
     "[stiffness]", "stiffness: a mass's weight at the platform's origin, not at its point"),
    ("F4", "include/tricept/stiffness/loads.hpp", "S.col(kRodCount + i) = per_k * (ki * ki * l / (E * E * A));",
     "S.col(kRodCount + i) = per_k * (ki * ki / (E * E * A));", "[stiffness]",
     "stiffness: the tube's length dropped from the deflection's derivative by E"),
    ("F5", "src/app/stiffness.cpp", "const Eigen::Vector3d c_u = share.sensitivity * share.standard_uncertainty;",
     "const Eigen::Vector3d c_u = share.sensitivity * std::sqrt(share.standard_uncertainty);", "[stiffness]",
     "stiffness: the GUM's propagation with sqrt(u) for u"),
    ("F6", "src/io/stiffness_config.cpp", 'uncertain_value(in, node["drive"], key + ".drive", name + "drive", "N/um", 1e3, out);',
     'uncertain_value(in, node["drive"], key + ".drive", name + "drive", "N/um", 1.0, out);', "[stiffness]",
     "stiffness config: a drive's N/um read as N/mm"),
    ("F7", "include/tricept/stiffness/extremum.hpp", "constexpr int kMaxIterations = 10000;", "constexpr int kMaxIterations = 1;", "[stiffness]",
     "stiffness --cube: the grid's best point reported, the polish cut short"),
    ("F8", "include/tricept/stiffness/loads.hpp",
     "d.rod_force[i] = k.rod_stiffness[i] * (k.J_rod_xi[static_cast<std::size_t>(i)] * d.xi)(0);",
     "d.rod_force[i] = -k.rod_stiffness[i] * (k.J_rod_xi[static_cast<std::size_t>(i)] * d.xi)(0);", "[stiffness]",
     "stiffness: the rods' forces with the wrong sign (compression as tension)"),
    ("F9", "src/python/module.cpp", "dir_d[9 * k + 3 * i + j] = ok ? t.directions(i, j) : 0.0;",
     "dir_d[9 * k + 3 * i + j] = ok ? t.directions(j, i) : 0.0;", "ctest:python_test_stiffness",
     "Python: the stiffness's directions transposed"),
    ("F10", "src/app/compensate.cpp", "const CompensationResult c = aimed == Status::ok ? compensate_point(ctl.model.geometry, cal.model.geometry, aim)",
     "const CompensationResult c = aimed == Status::ok ? compensate_point(ctl.model.geometry, cal.model.geometry, Q)",
     "[compensation]", "compensate --deflection: the sag's aim computed, the target compensated instead"),
    ("F11", "include/tricept/stiffness/loads.hpp", "const Eigen::Vector3d next = Q - out.deflection;",
     "const Eigen::Vector3d next = Q + out.deflection;", "[compensation]", "sag compensation: aimed past the target, not short of it"),
    ("V1", "include/tricept/uncertainty/batch_uncertainty.hpp",
     "v.sensitivity = part(sensitivity, status.empty() ? 0 : sensitivity.size() / status.size());",
     "v.sensitivity = part(sensitivity, 1);", "[batch]", "a subview's sensitivity offset in doubles, not in points"),
    ("Y1", "src/python/tricept/__init__.py", 'return self._d["checks"]["passed"] if "checks" in self._d else None',
     'return True if "checks" in self._d else None', "ctest:python_test_documents", "Python: a calibration's FAILED checks read as passed"),
    ("Y2", "src/python/tricept/__init__.py", "lambda m: names[m.group(1)] if m.group(1) in names else m.group(0), message)",
     "lambda m: m.group(0), message)", "ctest:python_test_documents", "Python: the command line's flags left in its messages"),
    ("X1", "include/tricept/batch_entry_points.txx", "if (!out.u[i].empty()) out.u[i][k] = std::sqrt(std::max(U_y(i, i), 0.0));",
     "if (!out.u[i].empty()) out.u[i][k] = std::max(U_y(i, i), 0.0);", "[batch]", "batch kernels: u without the square root"),
    # Issue 55's ISO 230-4, the instrument in the predictions, the tracker and simulate --iso230-2 (2026-12-25).
    ('A1', 'include/tricept/acceptance/iso230_4.txx', '      Jtr += J * (r - rho);',
     '      Jtr += J * (rho - r);', '[iso230_4]', "ISO 230-4: the least-squares circle's Gauss-Newton step with the residual's sign flipped"),
    ('A2', 'include/tricept/acceptance/iso230_4.txx', 'detail::ballbar_spread(pts, path->deviation, fig->circle.centre, fig->G,',
     'detail::ballbar_spread(pts, path->deviation, Eigen::Vector2d::Zero(), fig->G,', '[iso230_4]', 'ISO 230-4: G about the pivot, not the least-squares centre'),
    ('A3', 'include/tricept/acceptance/iso230_4.txx', '      double d = (q - circle.centre).norm() - circle.radius;',
     '      double d = (q - circle.centre - (q - circle.centre).dot(circle.e1().cross(circle.e2())) * circle.e1().cross(circle.e2())).norm() - circle.radius;', '[iso230_4]', "ISO 230-4: the reading the in-plane distance, not the ballbar's 3D length"),
    ('A4', 'include/tricept/acceptance/iso230_4.txx', '    y = u1 - s / K + (y - u + s / K) * a;',
     '    y = u1 + (y - u1) * a;', '[iso230_4]', 'ISO 230-4 servo: the command held over a step (its slope dropped)'),
    ('A5', 'include/tricept/acceptance/iso230_4.txx', '  const double t = (a - a0) / (a1 - a0);',
     '  const double t = 0.0;', '[iso230_4]', "ISO 230-4: H's interpolation the lower neighbour's value"),
    ('A6', 'include/tricept/acceptance/iso230_2.txx', '    sigma = std::sqrt(sigma * sigma + options.instrument_sd * options.instrument_sd);',
     '', '[iso230]', 'ISO 230-2: the instrument left out of the linear R'),
    ('A7', 'include/tricept/acceptance/iso9283.txx', "                                   C_instrument[static_cast<std::size_t>(k)];  // the instrument's noise a point",
     '                                   Eigen::Matrix3d::Zero();', '[iso9283]', 'ISO 9283: the instrument left out of the linear values'),
    ('A8', 'src/app/iso9283.cpp', '    C_instrument[k] = R.transpose() * Sigma * R;',
     '    C_instrument[k] = Sigma;', '[iso9283]', "iso9283 --tracker: the tracker's covariance not taken into the machine frame"),
    ('A9', 'src/app/simulate.cpp', 'line.direction.dot(fk.point - line.targets[static_cast<std::size_t>(i)])',
     'line.direction.dot(line.targets[static_cast<std::size_t>(i)] - fk.point)', '[iso230]', 'simulate --iso230-2: the deviation target minus measured'),
    ('A10', 'src/app/iso230_4.cpp', 'ev.figures.cw.given ? o.spec_g_um : 0.0, o.spec_gb_um',
     '0.0, o.spec_gb_um', '[iso230_4]', 'iso230-4 --spec-g: the cw path not judged'),
    ('A11', 'src/app/iso230_4.cpp', '    if (wrapped >= 360.0 - 1e-9) wrapped = 0.0;\n',
     '', '[iso230_4]', 'iso230-4 files: 360 deg not the same reading as 0'),
    ('A12', 'src/app/iso9283.cpp', '  if (std::abs(ratio - std::sqrt(2.0)) > 1e-3 * std::sqrt(2.0))',
     '  if (std::abs(ratio - std::sqrt(2.0)) > 1e-3 * std::sqrt(2.0) && false)', '[iso9283]', "ISO 9283 own poses: the diagonal plane's ratio not checked"),
    ('A13', 'src/app/iso230_2.cpp', '    if (ik.status != Status::ok)\n      throw UsageError(format("%s: target %d',
     '    if (!has_pose(ik.status))\n      throw UsageError(format("%s: target %d', '[iso230]', "ISO 230-2: a line's targets out of stroke let through"),
    # Issue 54 (this round): the module's temperature and tool pins and joint mode, the tool table in path and compensate.
    ('W1', 'src/linuxcnc/tricept_kins.cpp', 'Eigen::Vector3d Q(world->tran.x, world->tran.y, world->tran.z - tool_offset());',
     'Eigen::Vector3d Q(world->tran.x, world->tran.y, world->tran.z + tool_offset());', "ctest:^linuxcnc_module$",
     "the module: LinuxCNC's tool offset added to the tip instead of taken off"),
    ('W2', 'src/linuxcnc/tricept_kins.cpp', 'tricept::with_tool_length(nominal, -o, axis_of_tool)',
     'tricept::with_tool_length(nominal, o, axis_of_tool)', "ctest:^linuxcnc_module$", "the module: the tool shortened by a longer tool's offset"),
    ('W3', 'src/linuxcnc/tricept_kins.cpp', 'world->tran.z = landed[2] + tool_offset();', 'world->tran.z = landed[2];',
     "ctest:^linuxcnc_module$", "the module: the forward kinematics without the tool offset back"),
    ('W4', 'src/linuxcnc/tricept_kins.cpp', '    if (!(T >= thermal[k].low && T <= thermal[k].high)) return false;\n',
     '    if (std::isnan(T)) return false;\n', "ctest:^linuxcnc_module$", "the module: a temperature pin out of its range applied"),
    ('W5', 'src/linuxcnc/tricept_kins.cpp', 'theta += tricept::thermal_direction(tooled, thermal[k].expansion)',
     'theta += tricept::thermal_direction(nominal, thermal[k].expansion)', "ctest:^linuxcnc_module$",
     "the module: the longer tool not expanded at a temperature"),
    ('W6', 'src/linuxcnc/tricept_kins.cpp', '    joints[1] = world->tran.y;\n', '    joints[1] = world->tran.x;\n', "ctest:^linuxcnc_module$",
     "the module: joint mode's inverse takes rod A1 from X"),
    ('W7', 'src/io/path_input.cpp', 'if (have_position_) position_[2] -= offset - tool_offset_;',
     'if (have_position_) position_[2] += offset - tool_offset_;', '[tool]', "path: the program's position after G43 moved the wrong way"),
    ('W8', 'src/io/path_input.cpp', "* unit_ - (a == 2 ? tool_offset_ : 0.0)", "* unit_ + (a == 2 ? tool_offset_ : 0.0)", '[tool]',
     "path: a G53 move's tip with the tool offset added"),
    ('W9', 'src/io/path_input.cpp', '    p.tool_length = -tool_offset_;\n', '    p.tool_length = tool_offset_;\n', '[tool]',
     "path: the tool length L = +Z instead of -Z"),
    ('W10', 'src/app/tool_length.cpp', 'input.direction = thermal_direction(c.model.geometry, expansion), found = true;', 'found = true;',
     '[tool]', "path: the longer tool's thermal direction left the config's"),
    ('W11', 'src/io/path_input.cpp', '  if (w.m6) tool_loaded_ = tool_selected_;\n', '', '[tool]', "path: M6 does not load the selected tool"),
    ('W12', 'src/app/compensate.cpp', 'compensate_target(o, cal_tools.at(p->tool_length), ', 'compensate_target(o, cal, ', '[tool]',
     "compensate: the calibrated machine without the tool in force"),
    ('W13', 'tools/linuxcnc/make_config.py', 'net tool-offset-z motion.tooloffset.z => tricept-kins.tool-length',
     'net tool-offset-z motion.tooloffset.z', "ctest:^linuxcnc_run$", "LinuxCNC: G43's offset not connected to the module"),
    ('W14', 'include/tricept/calibration/calibrate.txx', 'theta_at_T += ((1.0 + kappa[k]) * m.temperature_deviation_K[k]) * d_thermal[k];',
     'theta_at_T += ((1.0 + kappa[0]) * m.temperature_deviation_K[k]) * d_thermal[k];', '[calibration]',
     "calibration: every thermal term expanded by the first term's kappa"),
    ('W15', 'include/tricept/calibration/calibrate.txx', 'out.J_theta * (m.temperature_deviation_K[k] * d_thermal[k]);',
     'out.J_theta * (m.temperature_deviation_K[k] * d_thermal[0]);', '[calibration]', "calibration: each kappa's Jacobian along the first term's direction"),
    ('W16', 'src/app/measurement_input.cpp', 'by_term[static_cast<std::size_t>(term_of_column[j])] = m.temperature_deviation_K[j];',
     'by_term[j] = m.temperature_deviation_K[j];', '[temperature]', "calibrate: T_NAME columns taken in the file's order, not the config's"),
    ('W17', 'src/app/simulate.cpp', 'TrialRng rng(o.seed ^ (0x7E3BULL + 0x10000ULL * j), static_cast<std::uint64_t>(k));',
     'TrialRng rng(o.seed ^ 0x7E3BULL, static_cast<std::uint64_t>(k));', '[temperature]', "simulate: every element at the same drawn temperature"),
    ('W18', 'src/io/calibrated_config.cpp', 'nominal_e.scaled(identified ? 1.0 + r.thermal_scale[static_cast<std::size_t>(t)] : 1.0)',
     'nominal_e.scaled(identified ? 1.0 + r.thermal_scale[0] : 1.0)', '[temperature]', "the calibrated config: every element's expansion scaled by the first kappa"),
    ('W19', 'src/app/measurement_input.cpp', 'theta += thermal[k]->direction * (m.temperature_deviation_K[k] - reference_temperature);',
     'theta += thermal[k]->direction * (m.temperature_deviation_K[0] - reference_temperature);', '[temperature]',
     "validate: every element at the first column's temperature"),
    # The machine's history (issue 57).
    ('H1', 'src/app/history_trend.cpp', 'const Eigen::MatrixXd C = va.F + vb.F + dK * g.P * dK.transpose();',
     'const Eigen::MatrixXd C = va.F + vb.F;', '[history]', "change test: the two fits' different K dropped"),
    ('H2', 'src/app/history_trend.cpp', 'const Eigen::MatrixXd C = va.F + vb.F + dK * g.P * dK.transpose();',
     'const Eigen::MatrixXd C = va.F + dK * g.P * dK.transpose();', '[history]', "change test: the later fit's noise dropped"),
    ('H3', 'src/app/history_trend.cpp', 'return boost::math::gamma_q(0.5 * dof, 0.5 * std::max(chi2, 0.0));',
     'return boost::math::gamma_p(0.5 * dof, 0.5 * std::max(chi2, 0.0));', '[history]', "chi-square's lower tail as the p-value"),
    ('H4', 'src/app/history_trend.cpp', 'c.significant = c.p_value < alpha / p;', 'c.significant = c.p_value < alpha;', '[history]',
     "a deviation's change flagged without Bonferroni"),
    ('H5', 'src/app/history_trend.cpp', 'const Eigen::MatrixXd N = A - B * Minv * B.transpose();', 'const Eigen::MatrixXd N = A;', '[history]',
     "drift: the considered deviations' common part dropped from the GLS"),
    ('H6', 'src/app/history_trend.cpp', 'g.tail(p) += ti * (Wi * w.v);', 'g.tail(p) += Wi * w.v;', '[history]', "drift: the slope's normal equation without t"),
    ('H7', 'src/app/history_trend.cpp', 'Eigen::Matrix3d M = s.U_y + tau * tau * Jb * Jb.transpose();', 'Eigen::Matrix3d M = s.U_y + tau * Jb * Jb.transpose();',
     '[history]', "next calibration: the drift's displacement linear in tau, not its square"),
    ('H8', 'src/app/history_trend.cpp', 'c.birge = dof > 0 ? std::max(1.0, std::sqrt(chi2 / dof)) : 1.0;', 'c.birge = 1.0;', '[history]',
     "an acceptance figure's date: the Birge ratio dropped"),
    ('H9', 'src/io/history_db.cpp', 'void begin_write() override { run("BEGIN IMMEDIATE", {}); }', 'void begin_write() override { run("BEGIN", {}); }',
     "ctest:^history_database_sqlite$", "SQLite: a deferred transaction (the write lock taken late)"),
    ('H10', 'src/app/history.cpp', '  r.sha256 = sha256_hex(text);', '  r.sha256 = sha256_hex(path);', '[history]',
     "the same file recognised by its name, not its bytes"),
    ('H11', 'src/app/history.cpp', 'if (t.drift.computed && t.drift.p_value >= alpha) since = 0;', '', '[history]',
     "a steady drift cut at its last change"),
    ('H12', 'src/io/calibrated_config.cpp', 'for (std::size_t a = 0; a < r.parameters.size(); ++a) os << (a ? ", " : "") << num(r.theta[r.parameters[a]]);',
     'for (std::size_t a = 0; a < r.parameters.size(); ++a) os << (a ? ", " : "") << num(r.theta[static_cast<int>(a)]);', '[history]',
     "the calibrated config's values in theta's order, not the identified deviations'"),
]


def run(cmd, timeout=None, cwd=ROOT):
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=str(ROOT / "build-mut"))
    ap.add_argument("--only", default="")
    ap.add_argument("--timeout", type=int, default=900)
    a = ap.parse_args()
    build = Path(a.build)
    only = set(x for x in a.only.split(",") if x)
    if not (build / "CMakeCache.txt").exists():
        r = run(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_CXX_FLAGS_RELEASE=-O1",
                 "-DTRICEPT_COMPILED_FLAGS=-O2", "-DTRICEPT_BUILD_BENCH=OFF", "-DTRICEPT_BUILD_PYTHON=OFF"])
        if r.returncode != 0:
            sys.exit("configure failed:\n" + r.stderr)
    r = run(["cmake", "--build", str(build), "-j2", "--target", "tricept_tests", "tricept-unc"])
    if r.returncode != 0:
        sys.exit("the unmutated build failed:\n" + r.stdout[-3000:])
    rows = []
    for mid, rel, old, new, spec, what in MUTANTS:
        if only and mid not in only:
            continue
        path = ROOT / rel
        text = path.read_text()
        if text.count(old) != 1:
            rows.append((mid, rel, what, spec, "not applied", f"the text occurs {text.count(old)} times"))
            print(rows[-1], flush=True)
            continue
        t0 = time.time()
        try:
            path.write_text(text.replace(old, new))
            b = run(["cmake", "--build", str(build), "-j2", "--target", "tricept_tests", "tricept-unc"])
            if b.returncode != 0:
                verdict, detail = "stillborn", "does not compile"
            else:
                try:
                    if spec.startswith("ctest:"):  # a ctest test (the LinuxCNC module's harness, the Python module's), all built first
                        m = run(["cmake", "--build", str(build), "-j2"])
                        t = run(["ctest", "--test-dir", str(build), "--output-on-failure", "-R", spec[6:]], timeout=a.timeout)
                    else:
                        m = None
                        t = run([str(build / "tests" / "tricept_tests"), spec, "--abort"], timeout=a.timeout)
                    if m is not None and m.returncode != 0:
                        verdict, detail = "stillborn", "a module does not compile (or LinuxCNC is not installed)"
                    elif spec.startswith("ctest:") and "No tests were found" in t.stdout + t.stderr:
                        verdict, detail = "not run", "no such ctest test here (LinuxCNC not installed?)"
                    elif t.returncode != 0:
                        failed = [l.strip() for l in t.stdout.splitlines() if l.strip().endswith("FAILED:")]
                        verdict, detail = "killed", (failed[0] if failed else f"exit {t.returncode}")
                    else:
                        last = [l for l in t.stdout.splitlines() if "passed" in l]
                        verdict, detail = "survived", (last[-1].strip() if last else "all passed")
                except subprocess.TimeoutExpired:
                    verdict, detail = "killed", f"over {a.timeout} s"
        finally:
            path.write_text(text)
        rows.append((mid, rel, what, spec, verdict, f"{detail} ({time.time() - t0:.0f} s)"))
        print(rows[-1], flush=True)
    run(["cmake", "--build", str(build), "-j2", "--target", "tricept_tests", "tricept-unc"])  # back to the unmutated build
    print("\n| id | where | mutation | tests run | result |")
    print("| --- | --- | --- | --- | --- |")
    for mid, rel, what, spec, verdict, detail in rows:
        print(f"| {mid} | `{rel.split('/')[-1]}` | {what} | `{spec}` | {verdict} |")
    killed = sum(1 for r in rows if r[4] == "killed")
    print(f"\n{killed} of {len(rows)} killed")


if __name__ == "__main__":
    main()
