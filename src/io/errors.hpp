#pragma once
/// \file
/// Exit codes, the error types behind them, and the one place that turns a status into words.

#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "tricept/kinematics/joints.hpp"
#include "tricept/kinematics/status.hpp"

namespace tricept::app {

/// Exit codes of tricept-unc (docs/cli.md, "Exit codes").
enum ExitCode : int {
  kExitOk = 0,           ///< success
  kExitInternal = 1,     ///< an unexpected internal error
  kExitUsage = 2,        ///< bad command line or config
  kExitKinematics = 3,   ///< point unreachable, out of stroke, singular, or no forward solution
  kExitCalibration = 4,  ///< calibrate: the measurements cannot identify the parameters asked for
  kExitOutput = 5,       ///< an output could not be written (disk full, a failing device); no partial file
  kExitBrokenPipe = 141, ///< stdout's reader went away (`| head`): quiet, as if killed by SIGPIPE (128 + 13)
};

/// A bad command line: exit 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// An output could not be written (disk full, a device that refuses it, stdout failing): exit 5.
/// The message names the file and the system's reason.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Standard output's reader has gone (EPIPE, when SIGPIPE is ignored): exit 141 without a message.
struct BrokenPipe : std::runtime_error {
  BrokenPipe() : std::runtime_error("standard output's reader has gone") {}
};

/// The machine cannot do what was asked: exit 3.
struct KinematicsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// What a failed status means, in words ("unreachable (no pose of the platform reaches it)").
std::string status_message(Status status);

/// A joint beyond its limit, in words: "base joint B tilts 37.210 deg, beyond its limit of
/// 35.000 deg (machine.joint_limits.base)".
std::string joint_limit_message(const JointLimitHit& hit);

/// "a base joint tilts", "a platform joint tilts", "the central joint tilts": the subject of a
/// message about the largest tilt of a kind of joint over a cube.
const char* joint_tilts_phrase(Joint kind);

/// Throws KinematicsError "what: <status_message>", unless `status` is ok (or has a pose,
/// out_of_stroke or joint_limit, when `allow_out_of_stroke`: the caller then says which).
/// `joint`, when given, names the joint of a `joint_limit` status.
void require_status(Status status, const std::string& what, bool allow_out_of_stroke = false,
                    const JointLimitHit* joint = nullptr);

/// Throws std::runtime_error when any value is not finite (a guard: the library reports
/// failures as statuses, so this means a bug, never a silent NaN on the output).
void require_finite(const Eigen::MatrixXd& m, const char* what);

}  // namespace tricept::app
