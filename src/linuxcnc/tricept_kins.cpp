/// \file
/// tricept_kins: a LinuxCNC 2.9 kinematics module for a Tricept (docs/controller.md, "LinuxCNC").
///
///     [KINS] KINEMATICS = tricept_kins config=/abs/path/machine.yaml
///
/// Joints 0, 1, 2 are the commanded lengths of the rods A0, A1, A-1 [mm] (what the drives
/// measure: with a calibrated config's rod offsets and scales), the world is X Y Z of the end
/// point in the fixed frame [mm] ([TRAJ] LINEAR_UNITS = mm); A B C U V W are not used (0).
///
/// The machine is read once, when the module loads, from the config file that `config=` names
/// (the tool's YAML: the nominal machine, or a `calibrate --out` result; `config=paper` is the
/// paper's machine built in), with the tool's own reader and its checks: a recalibration is a new
/// file named in the INI, not a new build. A config that cannot be read makes the module refuse to
/// load, with its one-line reason in LinuxCNC's log. After that nothing allocates, throws or
/// does I/O: the kinematics are the library's `noexcept` double paths on an immutable geometry.
///
/// The sag (docs/stiffness.md): a config with `stiffness` and `loads` sections makes the module
/// compensate the tool point's deflection under the loads. The inverse kinematics aims at the
/// point whose deflected landing is the target (`sag_compensated_target`); the forward
/// kinematics adds the deflection at the pose the joints give, so that forward(inverse(Q)) = Q.
/// Pins: tricept-kins.sag-enable (in, bit, 1 at load: 0 turns the compensation off; switch it at
/// rest, as the position steps by the sag), tricept-kins.payload-mass (in, float, kg: a mass at
/// the tool point beside the config's, 0 at load), tricept-kins.sag-x/-y/-z (out, float, mm: the
/// last inverse kinematics' deflection corrected). Without the sections, no sag and no such pins.
///
/// The temperature (docs/config.md, "Temperature at run time"): a config with thermal inputs gets
/// a float input pin for each, tricept-kins.temperature [degC] when it has one, else
/// tricept-kins.temperature-NAME (NAME the input's without "thermal."), each at its reference
/// temperature at load. Read on every call: the machine is the config's with every input's
/// expansion times dT = T - its reference (what `tricept-unc ik --temperature T` computes), redone
/// only when a pin changed.
///
/// The tool (docs/controller.md, "Tool length along the tool axis"): tricept-kins.tool-length (in,
/// float, mm, 0 at load), connected to motion.tooloffset.z. LinuxCNC adds that offset o along its
/// Z before the kinematics; the module takes it back off (the tip is world - o e_z) and solves for
/// the tip with the tool lengthened by -o along the tool's axis (`tricept::tool_axis`: along q,
/// the platform's z for q = 0), which at zero tilt is LinuxCNC's plain offset: the machine's z
/// points from the base towards the work, so a longer tool has o = -L, as touch-off gives it.
/// The forward kinematics adds o e_z to the tip again. With a temperature, the longer tool
/// expands as the config's tool does (the machine of a config written with the longer tool).
///
/// A temperature that is not finite or lies outside its input's temperature_range, or a tool length
/// that is not finite or beyond +-1000 mm, refuses every pose (-1, status invalid_input, counted on
/// tricept-kins.failures) until the pin is valid again: never a pose of a wrong machine.
///
/// Joint mode (switchable kinematics, LinuxCNC's motion.switchkins-type): type 0 is the Tricept's,
/// type 1 identity, X Y Z the joints 0 1 2 (the commanded lengths of A0 A1 A-1 [mm]), so that a
/// machine stopped at a stroke or joint limit can be jogged out rod by rod; other types are refused.
///
/// Failure is reported as LinuxCNC expects it, never as a wrong pose: -1 from kinematicsInverse
/// when no pose reaches the point (unreachable, singular), -1 from kinematicsForward when Newton's
/// iteration finds no pose of the K = S = 1 branch; LinuxCNC then stops the motion with its
/// error. Rods beyond their stroke are still valid kinematics (return 0): LinuxCNC's joint limits,
/// [JOINT_n] MIN_LIMIT and MAX_LIMIT = the commanded lengths at the stroke's ends, refuse the move.

#include <array>
#include <cerrno>
#include <cmath>
#include <stdexcept>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "emcpos.h"  // before kinematics.h: its posemath has C++ overloads
extern "C" {
#include "hal.h"
#include "kinematics.h"
#include "rtapi.h"
#include "rtapi_app.h"
}

#include "io/config.hpp"
#include "tricept/kinematics.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/stiffness/loads.hpp"

namespace {

/// The config's machine: written once by rtapi_app_main, read-only afterwards.
tricept::Geometry<double> nominal;
/// The machine the kinematics use: the nominal one at the pins' temperatures, its tool lengthened
/// by the tool-length pin's; rebuilt by `update_machine` when a pin changed (the servo thread's
/// alone: LinuxCNC calls the kinematics from its motion controller only).
tricept::Geometry<double> machine;
Eigen::Vector3d axis_of_tool = Eigen::Vector3d::UnitZ();  ///< tool_axis(nominal), platform frame
int comp_id = -1;
/// 0: the Tricept's kinematics; 1: identity (joint mode).
int kins_type = 0;

/// The config's thermal inputs, as the module applies them.
constexpr int kMaxThermal = 8;
struct ThermalInput {
  tricept::ThermalExpansion expansion;  ///< its coefficients [1/K]: the direction of the machine with the tool in force
  double reference = 20.0;              ///< [degC]
  double low = 0.0, high = 0.0;  ///< temperature_range [degC]
};
ThermalInput thermal[kMaxThermal];
int thermal_count = 0;
/// The largest tool length the pin may carry [mm].
constexpr double kMaxToolLength = 1000.0;
/// Its springs and loads (the config's stiffness and loads sections), when it has them.
bool has_sag = false;
tricept::StiffnessParameters springs;
tricept::Loads loads;

/// HAL pins for the integrator (in hal_malloc'ed memory, as HAL requires).
struct Pins {
  hal_s32_t* status;         ///< the last call's tricept::Status (0 = ok, 1 = out_of_stroke, ...)
  hal_u32_t* fk_iterations;  ///< Newton iterations of the last forward kinematics
  hal_u32_t* failures;       ///< calls that returned -1, since the module loaded
  hal_float_t* temperature[kMaxThermal];  ///< in: each thermal input's temperature [degC]
  hal_float_t* tool_length;  ///< in: LinuxCNC's tool offset along Z [mm] (motion.tooloffset.z)
  // With the sag (a config with stiffness and loads):
  hal_bit_t* sag_enable;     ///< in: compensate the sag (1 at load)
  hal_float_t* payload;      ///< in: a mass at the tool point [kg] beside the config's
  hal_float_t* sag[3];       ///< out: the last inverse kinematics' deflection [mm]
};
Pins* pins = nullptr;
/// The pins' values `machine` was built for (NaN before the first build).
double applied_temperature[kMaxThermal];
double applied_tool_length = 0.0;

void note(tricept::Status status, bool failed) noexcept {
  if (!pins) return;
  *pins->status = static_cast<rtapi_s32>(status);
  if (failed) *pins->failures = *pins->failures + 1;
}

}  // namespace

static char no_config[] = "";
/// The config file of the machine (absolute path), or `paper`.
char* config = no_config;
RTAPI_MP_STRING(config, "the machine's tricept config (YAML, absolute path), or paper")

MODULE_LICENSE("GPL");
MODULE_AUTHOR("tricept");
MODULE_DESCRIPTION("Tricept kinematics (3 telescopic rods and a passive central rod) from a tricept config");

KINEMATICS_TYPE kinematicsType() { return KINEMATICS_BOTH; }

int kinematicsSwitchable() { return 1; }

/// 0: the Tricept's kinematics, 1: identity; -1 (refused, the type kept) for any other.
int kinematicsSwitch(int switchkins_type) {
  if (switchkins_type != 0 && switchkins_type != 1) return -1;
  kins_type = switchkins_type;
  return 0;
}

namespace {

/// Brings `machine` to the pins' temperatures and tool length; false (the pose to be refused)
/// when a pin's value is not one the module may apply. No allocation: fixed-size Eigen only.
bool update_machine() noexcept {
  if (!pins) return true;
  bool changed = *pins->tool_length != applied_tool_length;
  for (int k = 0; k < thermal_count; ++k) changed = changed || *pins->temperature[k] != applied_temperature[k];
  if (!changed) return true;  // also false for NaN: a NaN pin is checked below on every call
  const double o = *pins->tool_length;
  if (!(std::abs(o) <= kMaxToolLength)) return false;
  for (int k = 0; k < thermal_count; ++k) {
    const double T = *pins->temperature[k];
    if (!(T >= thermal[k].low && T <= thermal[k].high)) return false;
  }
  // The tool lengthened first, then every length expanded, the longer tool's too (the config's
  // rule for a config written with that tool; `ik --temperature` for o = 0).
  const tricept::Geometry<double> tooled = tricept::with_tool_length(nominal, -o, axis_of_tool);
  tricept::ParameterVector<double> theta = tricept::ParameterVector<double>::Zero();
  for (int k = 0; k < thermal_count; ++k)
    theta += tricept::thermal_direction(tooled, thermal[k].expansion) * (*pins->temperature[k] - thermal[k].reference);
  machine = thermal_count ? tricept::perturbed_geometry(tooled, theta) : tooled;
  for (int k = 0; k < thermal_count; ++k) applied_temperature[k] = *pins->temperature[k];
  applied_tool_length = o;
  return true;
}

/// LinuxCNC's tool offset along Z [mm]: the world less it is the tool tip.
double tool_offset() noexcept { return pins ? applied_tool_length : 0.0; }

/// The sag's pins say to compensate it.
bool sag_on() noexcept { return has_sag && pins && *pins->sag_enable; }

/// The payload pin's mass at the tool point.
tricept::PointMass payload() noexcept {
  tricept::PointMass m;
  m.mass = pins ? static_cast<double>(*pins->payload) : 0.0;
  m.at = machine.tool;
  return m;
}

}  // namespace

int kinematicsInverse(const EmcPose* world, double* joints, const KINEMATICS_INVERSE_FLAGS* /*iflags*/,
                      KINEMATICS_FORWARD_FLAGS* /*fflags*/) {
  if (kins_type == 1) {  // joint mode: the axes are the joints
    joints[0] = world->tran.x;
    joints[1] = world->tran.y;
    joints[2] = world->tran.z;
    return 0;
  }
  if (!update_machine()) {
    note(tricept::Status::invalid_input, true);
    return -1;
  }
  Eigen::Vector3d Q(world->tran.x, world->tran.y, world->tran.z - tool_offset());
  if (sag_on()) {
    // Aim where the deflected machine lands on Q; a target whose aim has no usable stiffness
    // (no pose, singular) is refused as one without a pose.
    const tricept::SagAim aim = tricept::sag_compensated_target(machine, springs, loads, Q, 1e-12, 20, payload());
    if (aim.status != tricept::Status::ok) {
      note(aim.status, true);
      return -1;
    }
    Q = aim.aim;
    for (int i = 0; i < 3; ++i) *pins->sag[i] = aim.deflection[i];
  }
  const tricept::InverseResult<double> ik = tricept::inverse_kinematics(machine, Q);
  // A pose beyond a joint limit (machine.joint_limits) is refused, also when a rod is out of its
  // stroke as well (LinuxCNC's own joint limits guard the strokes, nothing of its guards the tilts).
  const bool posed = tricept::has_pose(ik.status) && ik.joint.joint == tricept::Joint::none;
  note(ik.joint.joint != tricept::Joint::none ? tricept::Status::joint_limit : ik.status, !posed);
  if (!posed) return -1;
  for (int i = 0; i < tricept::kRodCount; ++i) joints[i] = ik.commanded[i];
  return 0;
}

int kinematicsForward(const double* joints, EmcPose* world, const KINEMATICS_FORWARD_FLAGS* /*fflags*/,
                      KINEMATICS_INVERSE_FLAGS* /*iflags*/) {
  using tricept::Status;
  if (kins_type == 1) {  // joint mode: the axes are the joints
    world->tran.x = joints[0];
    world->tran.y = joints[1];
    world->tran.z = joints[2];
    world->a = world->b = world->c = 0.0;
    world->u = world->v = world->w = 0.0;
    return 0;
  }
  if (!update_machine()) {
    note(Status::invalid_input, true);
    return -1;
  }
  const Eigen::Vector3d commanded(joints[0], joints[1], joints[2]);
  const Eigen::Vector3d lengths = tricept::joint_lengths_of_commanded(machine, commanded);
  // Warm start: the pose of the previous position (world on entry), in closed form; else, or when
  // Newton from there leaves the branch, the zero-tilt start.
  const Eigen::Vector3d previous(world->tran.x, world->tran.y, world->tran.z - tool_offset());
  const tricept::InverseResult<double> start = tricept::inverse_kinematics(machine, previous);
  tricept::ForwardResult<double> fk;
  // Where the machine is, also beyond a joint limit (the inverse kinematics refuses moves there).
  if (tricept::has_pose(start.status))
    fk = tricept::forward_kinematics(machine, lengths, start.pose);
  if (!tricept::has_pose(fk.status)) fk = tricept::forward_kinematics(machine, lengths);
  const bool posed = tricept::has_pose(fk.status);
  if (pins) *pins->fk_iterations = static_cast<rtapi_u32>(fk.iterations);
  note(fk.status, !posed);
  if (!posed) return -1;
  Eigen::Vector3d landed = fk.point;
  if (sag_on()) {
    // Where the loaded machine is: the pose's deflection added.
    const tricept::PoseStiffness k = tricept::pose_stiffness(machine, springs, fk.point);
    if (k.status == tricept::Status::ok || k.status == tricept::Status::out_of_stroke) {
      landed += tricept::deflection(k, tricept::load_wrench(k, machine.tool, loads, payload())).tool;
    }
  }
  world->tran.x = landed[0];
  world->tran.y = landed[1];
  world->tran.z = landed[2] + tool_offset();
  world->a = world->b = world->c = 0.0;
  world->u = world->v = world->w = 0.0;
  return 0;
}

int kinematicsHome(EmcPose* world, double* joints, KINEMATICS_FORWARD_FLAGS* fflags, KINEMATICS_INVERSE_FLAGS* iflags) {
  *fflags = 0;
  *iflags = 0;
  return kinematicsForward(joints, world, fflags, iflags);
}

EXPORT_SYMBOL(kinematicsType);
EXPORT_SYMBOL(kinematicsForward);
EXPORT_SYMBOL(kinematicsInverse);
EXPORT_SYMBOL(kinematicsHome);
EXPORT_SYMBOL(kinematicsSwitchable);
EXPORT_SYMBOL(kinematicsSwitch);

namespace {

/// Reads the machine; 0, or -EINVAL with the reason in LinuxCNC's log.
/// The thermal pins' names (made at load, before the pins; strings are fine there).
std::string thermal_names[kMaxThermal];

int load_machine() {
  const std::string name = config ? config : "";
  if (name.empty()) {
    rtapi_print_msg(RTAPI_MSG_ERR, "tricept_kins: config=: missing: name the machine's tricept config "
                                   "(loadrt tricept_kins config=/abs/path/machine.yaml, or config=paper)\n");
    return -EINVAL;
  }
  try {
    const tricept::app::Config c = name == "paper" ? tricept::app::paper_config() : tricept::app::load_config_file(name);
    nominal = machine = c.model.geometry;
    axis_of_tool = tricept::tool_axis(nominal);
    if (c.thermal_sensors.size() > static_cast<std::size_t>(kMaxThermal))
      throw std::runtime_error("more thermal inputs than the module's " + std::to_string(kMaxThermal));
    thermal_count = static_cast<int>(c.thermal_sensors.size());
    for (int k = 0; k < thermal_count; ++k) {
      const tricept::app::ThermalSensor& sensor = c.thermal_sensors[static_cast<std::size_t>(k)];
      bool found = false;
      for (const auto& [input, expansion] : c.expansions)
        if (input == sensor.name) thermal[k].expansion = expansion, found = true;
      if (!found) throw std::runtime_error("thermal input " + sensor.name + " has no expansion coefficients");
      thermal[k].reference = sensor.reference_temperature;
      const std::array<double, 2> range = tricept::app::temperature_range_of(c, sensor.name);
      thermal[k].low = range[0];
      thermal[k].high = range[1];
      thermal_names[k] = thermal_count == 1 ? std::string("tricept-kins.temperature")
                                            : "tricept-kins.temperature-" + sensor.name.substr(sensor.name.rfind("thermal.", 0) == 0 ? 8 : 0);
      if (thermal_names[k].size() > HAL_NAME_LEN)
        throw std::runtime_error("the pin name " + thermal_names[k] + " is longer than HAL's " + std::to_string(HAL_NAME_LEN) +
                                 " characters: give " + sensor.name + " a shorter name");
    }
    has_sag = c.stiffness && c.stiffness->loads;
    if (has_sag) springs = c.stiffness->springs, loads = *c.stiffness->loads;
  } catch (const std::exception& e) {
    rtapi_print_msg(RTAPI_MSG_ERR, "tricept_kins: config=%s: %s\n", name.c_str(), e.what());
    return -EINVAL;
  }
  // The config's reader checked the machine; one pose through both directions proves it usable.
  const double mid = 0.5 * (machine.stroke_min + machine.stroke_max);
  const tricept::ForwardResult<double> fk =
      tricept::forward_kinematics_commanded(machine, tricept::commanded_of_joint_lengths(machine, Eigen::Vector3d(Eigen::Vector3d::Constant(mid))));
  if (fk.status != tricept::Status::ok) {
    rtapi_print_msg(RTAPI_MSG_ERR, "tricept_kins: config=%s: no pose at mid-stroke (%s): not a Tricept this module can drive\n",
                    name.c_str(), std::string(tricept::to_string(fk.status)).c_str());
    return -EINVAL;
  }
  rtapi_print_msg(RTAPI_MSG_INFO, "tricept_kins: machine from %s, stroke [%.6f, %.6f] mm joint to joint%s; %d thermal input%s\n",
                  name.c_str(), machine.stroke_min, machine.stroke_max,
                  has_sag ? "; the sag under its loads compensated (tricept-kins.sag-enable)" : "", thermal_count,
                  thermal_count == 1 ? " (tricept-kins.temperature)" : "s");
  return 0;
}

int make_pins() {
  pins = static_cast<Pins*>(hal_malloc(sizeof(Pins)));
  if (!pins) return -ENOMEM;
  int rc = hal_pin_s32_new("tricept-kins.status", HAL_OUT, &pins->status, comp_id);
  if (rc == 0) rc = hal_pin_u32_new("tricept-kins.fk-iterations", HAL_OUT, &pins->fk_iterations, comp_id);
  if (rc == 0) rc = hal_pin_u32_new("tricept-kins.failures", HAL_OUT, &pins->failures, comp_id);
  if (rc == 0) rc = hal_pin_float_new("tricept-kins.tool-length", HAL_IN, &pins->tool_length, comp_id);
  for (int k = 0; k < thermal_count && rc == 0; ++k)
    rc = hal_pin_float_new(thermal_names[k].c_str(), HAL_IN, &pins->temperature[k], comp_id);
  if (rc == 0 && has_sag) {
    rc = hal_pin_bit_new("tricept-kins.sag-enable", HAL_IN, &pins->sag_enable, comp_id);
    if (rc == 0) rc = hal_pin_float_new("tricept-kins.payload-mass", HAL_IN, &pins->payload, comp_id);
    const char* names[3] = {"tricept-kins.sag-x", "tricept-kins.sag-y", "tricept-kins.sag-z"};
    for (int i = 0; i < 3 && rc == 0; ++i) rc = hal_pin_float_new(names[i], HAL_OUT, &pins->sag[i], comp_id);
  }
  if (rc != 0) {
    pins = nullptr;
    return rc;
  }
  *pins->status = 0;
  *pins->fk_iterations = 0;
  *pins->failures = 0;
  *pins->tool_length = 0.0;
  applied_tool_length = 0.0;
  for (int k = 0; k < thermal_count; ++k) *pins->temperature[k] = applied_temperature[k] = thermal[k].reference;
  if (has_sag) {
    *pins->sag_enable = 1;
    *pins->payload = 0.0;
    for (hal_float_t* p : pins->sag) *p = 0.0;
  }
  return 0;
}

}  // namespace

extern "C" int rtapi_app_main(void) {
  comp_id = hal_init("tricept_kins");
  if (comp_id < 0) return comp_id;
  kins_type = 0;
  int rc = load_machine();
  if (rc == 0) rc = make_pins();
  if (rc != 0) {
    hal_exit(comp_id);
    return rc;
  }
  hal_ready(comp_id);
  return 0;
}

extern "C" void rtapi_app_exit(void) { hal_exit(comp_id); }
