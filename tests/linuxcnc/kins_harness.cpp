// tricept_kins.so outside LinuxCNC: the built module is loaded with dlopen into this program,
// which stands in for rtapi_app and HAL (the few functions the module calls), then
//  - a bad module parameter makes rtapi_app_main fail with a one-line reason (no config, a file
//    that does not exist, a YAML error);
//  - with the machine's config, kinematicsInverse equals the library's inverse kinematics of the
//    same config bit for bit (joints = commanded lengths of A0, A1, A-1), kinematicsForward
//    returns to the point within 1e-9 mm from a warm and from a far start, and failures are -1
//    with the world left as it was;
//  - with a config of springs and loads (data/tricept-stiffness.yaml, beside CONFIG), the sag:
//    kinematicsInverse commands the library's IK of sag_compensated_target's aim bit for bit,
//    kinematicsForward returns to the target within 1e-9 mm, the sag pins say what was corrected,
//    sag-enable 0 gives the plain kinematics, a payload mass moves the aim as the library does;
//  - the tool-length pin (LinuxCNC's Z offset o): the joints are the library's IK of the tip
//    (world - o e_z) with the tool lengthened by -o along its axis, bit for bit; the tip that the
//    pose of the plain machine's FK reaches with the lengthened tool (its rotation applied to the
//    lever, an independent route) is the programmed point within 1e-9 mm, at every tilt of the cube;
//  - the temperature pin: the joints are the library's IK of the machine at T (the thermal
//    input's direction times dT) bit for bit and differ from the reference's; with a tool offset
//    too, of the longer tool's machine expanded to T;
//  - bad pin values (NaN, infinity, out of range) refuse both directions (-1, status
//    invalid_input, counted on failures), and the module recovers when the pin is valid again;
//  - joint mode: kinematicsSwitch(1) makes both directions the identity, (2) is refused, (0)
//    brings the Tricept back;
//  - the kinematics allocate nothing: malloc and its relatives are replaced here (the module's
//    calls reach them too) and count while the kinematics run; a deliberate allocation under the
//    same counter shows that the count sees one.
// Usage: tricept_kins_harness MODULE.so CONFIG.yaml WORK_DIR; exit 0 when every check holds.
#include <dlfcn.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "linuxcnc/module_host.hpp"

#include <filesystem>

#include "io/config.hpp"
#include "tricept/kinematics.hpp"
#include "tricept/model/error_model.hpp"
#include "tricept/stiffness/loads.hpp"

// ---- the allocation counter: glibc's allocator behind a count --------------------------------
extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);
extern "C" void __libc_free(void*);

static std::atomic<bool> counting{false};
static std::atomic<long> allocations{0};
static void count() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
extern "C" void* malloc(size_t n) { count(); return __libc_malloc(n); }
extern "C" void* calloc(size_t n, size_t m) { count(); return __libc_calloc(n, m); }
extern "C" void* realloc(void* p, size_t n) { count(); return __libc_realloc(p, n); }
extern "C" void* memalign(size_t a, size_t n) { count(); return __libc_memalign(a, n); }
extern "C" void* aligned_alloc(size_t a, size_t n) { count(); return __libc_memalign(a, n); }
extern "C" int posix_memalign(void** p, size_t a, size_t n) {
  count();
  *p = __libc_memalign(a, n);
  return *p ? 0 : ENOMEM;
}
extern "C" void free(void* p) { __libc_free(p); }

namespace {

int failures = 0;
void check(bool ok, const std::string& what) {
  if (!ok) {
    ++failures;
    std::fprintf(stderr, "FAILED: %s\n", what.c_str());
  }
}

EmcPose world_at(const Eigen::Vector3d& Q) {
  EmcPose w;
  std::memset(&w, 0, sizeof w);
  w.tran.x = Q[0];
  w.tran.y = Q[1];
  w.tran.z = Q[2];
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s MODULE.so CONFIG.yaml WORK_DIR\n", argv[0]);
    return 2;
  }
  const std::string module_path = argv[1], config_path = argv[2], work = argv[3];
  module_host::Module m(module_path);
  if (!m.ok) return 1;
  check(std::strcmp(m.config_type, "s") == 0, "config is a string parameter");
  check(m.type() == KINEMATICS_BOTH, "kinematicsType is KINEMATICS_BOTH");
  check(m.switchable() == 1, "switchable (joint mode)");
  // Only LinuxCNC's names are exported: not the library's or yaml-cpp's.
  check(dlsym(m.handle, "_ZN7tricept3app16load_config_fileERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEE") == nullptr,
        "the config reader is not exported");

  // Bad parameters: refused, one line naming the parameter and the reason.
  const std::string bad_yaml = work + "/bad.yaml";
  std::ofstream(bad_yaml) << "geometry: [1, 2\n";
  struct Bad {
    std::string value, expect;
  };
  const Bad bad[] = {{"", "config=: missing"},
                     {work + "/missing.yaml", "config=" + work + "/missing.yaml: "},
                     {bad_yaml, "config=" + bad_yaml + ":"}};
  for (const Bad& b : bad) {
    const int rc = m.load(b.value);
    check(rc < 0, "config=" + b.value + " is refused (rc " + std::to_string(rc) + ")");
    check(module_host::messages.rfind("tricept_kins: " + b.expect, 0) == 0 && module_host::messages.find('\n') == module_host::messages.size() - 1,
          "config=" + b.value + ": one line starting 'tricept_kins: " + b.expect + "', got: " + module_host::messages);
  }

  // The machine.
  check(m.load(config_path) == 0, "config=" + config_path + " loads: " + module_host::messages);
  const tricept::app::Config config = tricept::app::load_config_file(config_path);
  const tricept::Geometry<double>& g = config.model.geometry;
  const tricept::Cube cube = config.cube.value_or(tricept::Cube{});

  // Points over the cube, then beyond the stroke, then unreachable and singular ones.
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 2000; ++i)
    points.push_back(cube.center + cube.side * Eigen::Vector3d(u(rng), u(rng), u(rng)));
  const std::size_t in_cube = points.size();
  points.push_back(cube.center + Eigen::Vector3d(0, 0, 400));  // rods beyond the stroke: still kinematics
  // No pose: the central joint itself (within the tool's reach of its axis), a point on the y
  // axis through it (beta undetermined), a NaN, an infinity.
  const Eigen::Vector3d c = g.central_joint;
  // And a point below the base (only the platform flipped through the base reaches it).
  std::vector<Eigen::Vector3d> unposed = {c, c + Eigen::Vector3d(0, 50, 0), Eigen::Vector3d(NAN, 0, 600),
                                          Eigen::Vector3d(0, 0, INFINITY), c - Eigen::Vector3d(0, 0, 500)};

  std::vector<double> joints(3 * points.size());
  std::vector<EmcPose> back(points.size()), cold(points.size());
  std::vector<int> rc_inverse(points.size()), rc_forward(points.size()), rc_cold(points.size());
  std::vector<int> rc_unposed(unposed.size()), rc_bad_joints(3);
  std::vector<EmcPose> bad_world(3);
  const double bad_joints[3][3] = {{0, 0, 0}, {NAN, 700, 700}, {1e6, 1, 1}};

  allocations = 0;
  counting = true;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const EmcPose w = world_at(points[i]);
    rc_inverse[i] = m.inverse(&w, &joints[3 * i], nullptr, nullptr);
    back[i] = world_at(points[i == 0 ? 0 : i - 1]);  // warm: the previous point
    rc_forward[i] = m.forward(&joints[3 * i], &back[i], nullptr, nullptr);
    cold[i] = world_at(Eigen::Vector3d(0, 0, 0));  // no pose there: the zero-tilt start
    rc_cold[i] = m.forward(&joints[3 * i], &cold[i], nullptr, nullptr);
  }
  for (std::size_t i = 0; i < unposed.size(); ++i) {
    const EmcPose w = world_at(unposed[i]);
    double j[3] = {-1, -1, -1};
    rc_unposed[i] = m.inverse(&w, j, nullptr, nullptr);
  }
  for (int i = 0; i < 3; ++i) {
    bad_world[i] = world_at(cube.center);
    rc_bad_joints[i] = m.forward(bad_joints[i], &bad_world[i], nullptr, nullptr);
  }
  counting = false;
  const long during_kinematics = allocations.load();
  // The counter's own check: one allocation under it is seen.
  allocations = 0;
  counting = true;
  void* volatile probe = std::malloc(16);
  counting = false;
  std::free(probe);
  check(allocations.load() == 1, "the counter sees a malloc (" + std::to_string(allocations.load()) + ")");
  check(during_kinematics == 0, "no allocation in " + std::to_string(2 * points.size() + unposed.size() + 3) +
                                    " kinematics calls (" + std::to_string(during_kinematics) + " seen)");

  double worst_forward = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const tricept::InverseResult<double> ref = tricept::inverse_kinematics(g, points[i]);
    const bool posed = has_pose(ref.status);
    check(posed && rc_inverse[i] == 0, "inverse at point " + std::to_string(i));
    for (int k = 0; k < 3; ++k)
      check(joints[3 * i + k] == ref.commanded[k], "joint " + std::to_string(k) + " at point " + std::to_string(i) +
                                                        " is the library's commanded length");
    check(i < in_cube || ref.status == tricept::Status::out_of_stroke, "the point beyond the stroke is out of stroke");
    check(rc_forward[i] == 0 && rc_cold[i] == 0, "forward at point " + std::to_string(i));
    for (const EmcPose* w : {&back[i], &cold[i]}) {
      const double e = (Eigen::Vector3d(w->tran.x, w->tran.y, w->tran.z) - points[i]).norm();
      worst_forward = std::max(worst_forward, e);
      check(w->a == 0 && w->b == 0 && w->c == 0 && w->u == 0 && w->v == 0 && w->w == 0, "A B C U V W are 0");
    }
  }
  check(worst_forward <= 1e-9, "forward returns to the point within 1e-9 mm (worst " + std::to_string(worst_forward) + " mm)");
  for (std::size_t i = 0; i < unposed.size(); ++i) check(rc_unposed[i] == -1, "inverse fails at unposed point " + std::to_string(i));
  for (int i = 0; i < 3; ++i) {
    check(rc_bad_joints[i] == -1, "forward fails for bad joints " + std::to_string(i));
    check(bad_world[i].tran.x == cube.center[0] && bad_world[i].tran.y == cube.center[1] && bad_world[i].tran.z == cube.center[2],
          "a failed forward leaves the world as it was");
  }

  // Servo cycles: LinuxCNC calls the forward kinematics every cycle with the previous cycle's
  // position in `world`. Along a move at 50 mm/s sampled every 1 ms (0.05 mm a cycle) near the
  // cube's corners, where the platform tilts most, the warm start from that position takes at most
  // 3 Newton iterations (tricept-kins.fk-iterations: from 0.05 mm off, two steps reach the
  // rounding floor, a third shows its step below the 1e-12 mm tolerance); the zero-tilt start
  // (what the module would do without the warm start: the same poses, found later) takes more at
  // every one of them.
  {
    const auto pin = module_host::u32_pins.find("tricept-kins.fk-iterations");
    check(pin != module_host::u32_pins.end(), "the module makes the pin tricept-kins.fk-iterations");
    if (pin != module_host::u32_pins.end()) {
      const Eigen::Vector3d from = cube.center + 0.48 * cube.side * Eigen::Vector3d(-1, -1, 1);
      const Eigen::Vector3d to = cube.center + 0.48 * cube.side * Eigen::Vector3d(1, -1, -1);
      const int cycles = static_cast<int>((to - from).norm() / 0.05);
      EmcPose world = world_at(from);
      unsigned warm_worst = 0, cold_least = 1000;
      int failed = 0;
      for (int n = 1; n <= cycles; ++n) {
        const EmcPose target = world_at(from + (to - from) * (static_cast<double>(n) / cycles));
        double j[3];
        EmcPose cold = world_at(Eigen::Vector3d(0, 0, 0));  // no pose there: the zero-tilt start
        if (m.inverse(&target, j, nullptr, nullptr) != 0 || m.forward(j, &cold, nullptr, nullptr) != 0) ++failed;
        cold_least = std::min(cold_least, static_cast<unsigned>(*pin->second));
        if (m.forward(j, &world, nullptr, nullptr) != 0) ++failed;  // world: the previous cycle's position
        warm_worst = std::max(warm_worst, static_cast<unsigned>(*pin->second));
      }
      check(failed == 0, "every servo cycle of the move has a pose (" + std::to_string(failed) + " failed)");
      check(warm_worst <= 3, "a servo cycle's forward kinematics, warm from the previous cycle, takes at most 3 iterations (" +
                                 std::to_string(warm_worst) + " over " + std::to_string(cycles) + " cycles)");
      std::printf("tricept_kins: %d servo cycles of 0.05 mm: forward kinematics in at most %u iterations warm, at least %u cold\n",
                  cycles, warm_worst, cold_least);
      check(cold_least > warm_worst, "the zero-tilt start takes more iterations than the warm one at every cycle (" +
                                         std::to_string(cold_least) + " at least)");
    }
  }
  m.exit();

  // The sag: the config with springs and loads beside CONFIG.
  const std::string stiff = (std::filesystem::path(config_path).parent_path() / "tricept-stiffness.yaml").string();
  check(m.load(stiff) == 0, "config=" + stiff + " loads: " + module_host::messages);
  check(module_host::messages.find("the sag under its loads compensated") != std::string::npos, "the log says the sag is compensated");
  {
    const tricept::app::Config sc = tricept::app::load_config_file(stiff);
    const tricept::Geometry<double>& sg = sc.model.geometry;
    const auto enable = module_host::bit_pins.find("tricept-kins.sag-enable");
    const auto payload = module_host::float_pins.find("tricept-kins.payload-mass");
    const auto sag_x = module_host::float_pins.find("tricept-kins.sag-x");
    const bool pins_made = enable != module_host::bit_pins.end() && payload != module_host::float_pins.end() &&
                           sag_x != module_host::float_pins.end();
    check(pins_made, "the module makes the sag's pins");
    if (pins_made) {
      check(*enable->second == 1 && *payload->second == 0.0, "the sag is on at load, no payload");
      const tricept::Cube sq = *sc.cube;
      std::vector<Eigen::Vector3d> targets;
      for (int i = 0; i < 200; ++i) targets.push_back(sq.center + sq.side * Eigen::Vector3d(u(rng), u(rng), u(rng)));
      std::vector<double> j(3 * targets.size()), j_payload(3 * targets.size()), j_off(3 * targets.size());
      std::vector<EmcPose> landed(targets.size());
      std::vector<double> sag_pin(targets.size());
      int rc_sum = 0;
      allocations = 0;
      counting = true;
      for (std::size_t i = 0; i < targets.size(); ++i) {
        const EmcPose w = world_at(targets[i]);
        rc_sum += std::abs(m.inverse(&w, &j[3 * i], nullptr, nullptr));
        sag_pin[i] = *sag_x->second;
        landed[i] = world_at(targets[i == 0 ? 0 : i - 1]);
        rc_sum += std::abs(m.forward(&j[3 * i], &landed[i], nullptr, nullptr));
        *payload->second = 20.0;
        rc_sum += std::abs(m.inverse(&w, &j_payload[3 * i], nullptr, nullptr));
        *payload->second = 0.0;
        *enable->second = 0;
        rc_sum += std::abs(m.inverse(&w, &j_off[3 * i], nullptr, nullptr));
        *enable->second = 1;
      }
      counting = false;
      check(allocations.load() == 0, "no allocation in the sag's kinematics (" + std::to_string(allocations.load()) + " seen)");
      check(rc_sum == 0, "every sag call has a pose");
      double worst = 0.0, smallest_sag = 1e9;
      bool bitwise = true, off_plain = true, payload_library = true;
      tricept::PointMass twenty;
      twenty.mass = 20.0;
      twenty.at = sg.tool;
      for (std::size_t i = 0; i < targets.size(); ++i) {
        const tricept::SagAim a = tricept::sag_compensated_target(sg, sc.stiffness->springs, *sc.stiffness->loads, targets[i]);
        const tricept::SagAim ap =
            tricept::sag_compensated_target(sg, sc.stiffness->springs, *sc.stiffness->loads, targets[i], 1e-12, 20, twenty);
        const tricept::InverseResult<double> ik = tricept::inverse_kinematics(sg, a.aim), ikp = tricept::inverse_kinematics(sg, ap.aim),
                                             plain = tricept::inverse_kinematics(sg, targets[i]);
        for (int k = 0; k < 3; ++k) {
          bitwise = bitwise && j[3 * i + k] == ik.commanded[k];
          payload_library = payload_library && j_payload[3 * i + k] == ikp.commanded[k] && j_payload[3 * i + k] != j[3 * i + k];
          off_plain = off_plain && j_off[3 * i + k] == plain.commanded[k];
        }
        bitwise = bitwise && sag_pin[i] == a.deflection[0];
        worst = std::max(worst, (Eigen::Vector3d(landed[i].tran.x, landed[i].tran.y, landed[i].tran.z) - targets[i]).norm());
        smallest_sag = std::min(smallest_sag, a.deflection.norm());
      }
      check(bitwise, "with the sag, the joints are the library's IK of the sag's aim, bit for bit, and sag-x its deflection");
      check(payload_library, "a payload of 20 kg moves the joints as the library's aim with it");
      check(off_plain, "sag-enable 0: the plain kinematics");
      check(worst <= 1e-9, "forward(inverse(Q)) = Q with the sag, within 1e-9 mm (worst " + std::to_string(worst) + " mm)");
      check(smallest_sag > 0.02, "the sag corrected is tens of um (smallest " + std::to_string(smallest_sag) + " mm)");
      std::printf("tricept_kins: the sag over %zu targets: corrected %.1f um at least, forward back within %.3g mm\n", targets.size(),
                  1e3 * smallest_sag, worst);
    }
  }
  m.exit();

  // A machine with joint limits: a pose beyond one is refused by the inverse kinematics (-1,
  // status 9), also where a rod is out of its stroke as well; the forward kinematics still says
  // where the machine is; a pose within the limits passes.
  const std::string limited = work + "/limited.yaml";
  std::ofstream(limited) << "machine: {base_radius: 330, platform_radius: 140, rod_length: [568, 858],\n"
                            "          joint_limits: {central: 20}}\n"
                            "inputs:\n  rods: {tolerance: 0.005, distribution: rectangular}\n"
                            "  platform_radius: {tolerance: 0.01, distribution: rectangular}\n"
                            "  base_radius: {tolerance: 0.01, distribution: rectangular}\n";
  check(m.load(limited) == 0, "config=" + limited + " loads: " + module_host::messages);
  {
    const tricept::app::Config lc = tricept::app::load_config_file(limited);
    double j[3] = {0, 0, 0};
    const EmcPose beyond = world_at(Eigen::Vector3d(300, 0, 650));  // the central joint at 24.8 deg
    check(m.inverse(&beyond, j, nullptr, nullptr) == -1, "inverse refuses a pose beyond the central joint's limit");
    const EmcPose far = world_at(Eigen::Vector3d(500, 0, 500));  // beyond it and out of stroke
    check(m.inverse(&far, j, nullptr, nullptr) == -1, "inverse refuses a pose beyond a joint limit and out of stroke");
    const EmcPose within = world_at(Eigen::Vector3d(100, 0, 700));
    check(m.inverse(&within, j, nullptr, nullptr) == 0, "inverse passes a pose within the limits");
    const tricept::InverseResult<double> ref = tricept::inverse_kinematics(lc.model.geometry, Eigen::Vector3d(300, 0, 650));
    check(ref.status == tricept::Status::joint_limit, "the library calls (300, 0, 650) joint_limit");
    double lengths[3] = {ref.commanded[0], ref.commanded[1], ref.commanded[2]};
    EmcPose where = world_at(Eigen::Vector3d(0, 0, 700));
    check(m.forward(lengths, &where, nullptr, nullptr) == 0 && std::abs(where.tran.x - 300.0) < 1e-9 &&
              std::abs(where.tran.z - 650.0) < 1e-9,
          "forward reports where the machine is beyond a joint limit");
  }
  m.exit();

  // The tool length, the temperature, bad pin values and joint mode, on CONFIG.
  check(m.load(config_path) == 0, "config=" + config_path + " loads again: " + module_host::messages);
  {
    const auto tool_pin = module_host::float_pins.find("tricept-kins.tool-length");
    const auto temp_pin = module_host::float_pins.find("tricept-kins.temperature");
    const auto status_pin = module_host::s32_pins.find("tricept-kins.status");
    const auto failures_pin = module_host::u32_pins.find("tricept-kins.failures");
    const bool made = tool_pin != module_host::float_pins.end() && temp_pin != module_host::float_pins.end() &&
                      status_pin != module_host::s32_pins.end() && failures_pin != module_host::u32_pins.end();
    check(made, "the module makes tricept-kins.tool-length and tricept-kins.temperature (CONFIG has one thermal input)");
    check(config.thermal_sensors.size() == 1, "CONFIG has one thermal input");
    if (made && config.thermal_sensors.size() == 1) {
      check(*tool_pin->second == 0.0 && *temp_pin->second == config.thermal_sensors[0].reference_temperature,
            "at load: no tool offset, the reference temperature");
      // A tool 60 mm longer than the config's: LinuxCNC's Z offset -60 (the machine's z points to the work).
      const double o = -60.0, L = -o;
      const tricept::Geometry<double> longer = tricept::with_tool_length(g, L, tricept::tool_axis(g));
      std::vector<Eigen::Vector3d> tips;
      for (int i = 0; i < 300; ++i) tips.push_back(cube.center + Eigen::Vector3d(0, 0, L) + cube.side * Eigen::Vector3d(u(rng), u(rng), u(rng)));
      std::vector<double> jt(3 * tips.size());
      std::vector<EmcPose> wt(tips.size());
      int rc_sum = 0;
      *tool_pin->second = o;
      allocations = 0;
      counting = true;
      for (std::size_t i = 0; i < tips.size(); ++i) {
        const EmcPose w = world_at(tips[i] + Eigen::Vector3d(0, 0, o));
        rc_sum += std::abs(m.inverse(&w, &jt[3 * i], nullptr, nullptr));
        wt[i] = world_at(tips[i == 0 ? 0 : i - 1] + Eigen::Vector3d(0, 0, o));
        rc_sum += std::abs(m.forward(&jt[3 * i], &wt[i], nullptr, nullptr));
      }
      counting = false;
      check(allocations.load() == 0, "no allocation with the tool-length pin (" + std::to_string(allocations.load()) + " seen)");
      check(rc_sum == 0, "every call with the tool length has a pose");
      bool bitwise = true;
      double worst_tip = 0.0, worst_back = 0.0, worst_plain = 0.0, largest_tilt = 0.0;
      for (std::size_t i = 0; i < tips.size(); ++i) {
        const tricept::InverseResult<double> ik = tricept::inverse_kinematics(longer, tips[i]);
        for (int k = 0; k < 3; ++k) bitwise = bitwise && jt[3 * i + k] == ik.commanded[k];
        // Independent: the plain machine's pose at these joints, its rotation applied to the lever.
        const Eigen::Vector3d commanded(jt[3 * i], jt[3 * i + 1], jt[3 * i + 2]);
        const tricept::ForwardResult<double> plain = tricept::forward_kinematics_commanded(g, commanded);
        const Eigen::Matrix3d R = tricept::rotation_fixed_platform(tricept::trig_of(plain.pose));
        worst_tip = std::max(worst_tip, (plain.point + R * (L * tricept::tool_axis(g)) - tips[i]).norm());
        worst_back = std::max(worst_back, (Eigen::Vector3d(wt[i].tran.x, wt[i].tran.y, wt[i].tran.z - o) - tips[i]).norm());
        // LinuxCNC's plain rule: the config's tool point at the tip less L along z, the lever rotated.
        const Eigen::Vector3d nose(tips[i] - Eigen::Vector3d(0, 0, L));
        const tricept::InverseResult<double> z_only = tricept::inverse_kinematics(g, nose);
        const Eigen::Matrix3d Rz = tricept::rotation_fixed_platform(tricept::trig_of(z_only.pose));
        worst_plain = std::max(worst_plain, (nose + Rz * (L * tricept::tool_axis(g)) - tips[i]).norm());
        largest_tilt = std::max(largest_tilt, std::acos(std::min(1.0, (R * tricept::tool_axis(g))[2])));
      }
      check(bitwise, "with a tool offset, the joints are the library's IK of the tip with the lengthened tool, bit for bit");
      check(worst_tip <= 1e-9, "the lengthened tool's tip is the programmed point within 1e-9 mm (worst " + std::to_string(worst_tip) + ")");
      check(worst_back <= 1e-9, "forward(inverse) returns LinuxCNC's world with the tool offset within 1e-9 mm (worst " +
                                    std::to_string(worst_back) + ")");
      check(worst_plain > 1.0, "LinuxCNC's plain Z offset misses the tip by more than 1 mm at the cube's tilts");
      std::printf("tricept_kins: a tool 60 mm longer, %zu tips tilted up to %.2f deg: tip within %.3g mm, forward back within %.3g mm; "
                  "the plain Z offset misses by up to %.3f mm\n",
                  tips.size(), largest_tilt * 180.0 / M_PI, worst_tip, worst_back, worst_plain);
      *tool_pin->second = 0.0;

      // The temperature: 27 degC, 7 K above the reference.
      const tricept::app::ThermalSensor& sensor = config.thermal_sensors[0];
      std::size_t j = 0;
      while (config.model.inputs[j].name != sensor.name) ++j;
      const tricept::Geometry<double> warm =
          tricept::perturbed_geometry(g, tricept::ParameterVector<double>(config.model.inputs[j].direction * (27.0 - sensor.reference_temperature)));
      bool warm_bitwise = true, moved = true;
      double warm_back = 0.0;
      *temp_pin->second = 27.0;
      int warm_rc = 0;
      std::vector<double> jw(3 * 100);
      std::vector<EmcPose> ww(100);
      allocations = 0;
      counting = true;
      for (int i = 0; i < 100; ++i) {
        const EmcPose w = world_at(points[static_cast<std::size_t>(i)]);
        warm_rc += std::abs(m.inverse(&w, &jw[3 * i], nullptr, nullptr));
        ww[i] = world_at(points[static_cast<std::size_t>(i)]);
        warm_rc += std::abs(m.forward(&jw[3 * i], &ww[i], nullptr, nullptr));
      }
      counting = false;
      check(allocations.load() == 0, "no allocation with the temperature pin (" + std::to_string(allocations.load()) + " seen)");
      check(warm_rc == 0, "every call at 27 degC has a pose");
      for (int i = 0; i < 100; ++i) {
        const tricept::InverseResult<double> ik = tricept::inverse_kinematics(warm, points[static_cast<std::size_t>(i)]);
        const tricept::InverseResult<double> cold_ik = tricept::inverse_kinematics(g, points[static_cast<std::size_t>(i)]);
        for (int k = 0; k < 3; ++k) {
          warm_bitwise = warm_bitwise && jw[3 * i + k] == ik.commanded[k];
          moved = moved && std::abs(jw[3 * i + k] - cold_ik.commanded[k]) > 1e-3;
        }
        warm_back = std::max(warm_back, (Eigen::Vector3d(ww[i].tran.x, ww[i].tran.y, ww[i].tran.z) - points[static_cast<std::size_t>(i)]).norm());
      }
      check(warm_bitwise, "at 27 degC the joints are the library's IK of the machine at 27 degC, bit for bit");
      // Both: the tool lengthened first, then every length expanded, the longer tool's too.
      {
        *tool_pin->second = o;
        const tricept::Geometry<double> tooled = tricept::with_tool_length(g, L, tricept::tool_axis(g));
        tricept::ThermalExpansion a;
        for (const auto& [name, e] : config.expansions)
          if (name == sensor.name) a = e;
        const tricept::Geometry<double> both =
            tricept::perturbed_geometry(tooled, tricept::ParameterVector<double>(tricept::thermal_direction(tooled, a) * (27.0 - sensor.reference_temperature)));
        bool both_bitwise = true;
        for (int i = 0; i < 50; ++i) {
          const Eigen::Vector3d tip = tips[static_cast<std::size_t>(i)];
          const EmcPose w = world_at(tip + Eigen::Vector3d(0, 0, o));
          double jb[3];
          both_bitwise = both_bitwise && m.inverse(&w, jb, nullptr, nullptr) == 0;
          const tricept::InverseResult<double> ik = tricept::inverse_kinematics(both, tip);
          for (int k = 0; k < 3; ++k) both_bitwise = both_bitwise && jb[k] == ik.commanded[k];
        }
        check(both_bitwise, "a tool offset at 27 degC: the library's IK of the longer tool's machine expanded to 27 degC, bit for bit");
        *tool_pin->second = 0.0;
      }
      check(moved, "7 K move every joint by more than 1 um");
      check(warm_back <= 1e-9, "at 27 degC forward(inverse(Q)) = Q within 1e-9 mm");

      // Bad pin values: every pose refused, counted, status invalid_input; then valid again.
      struct BadPin {
        hal_float_t* pin;
        double value;
        const char* what;
      };
      const double lo = tricept::app::temperature_range_of(config, sensor.name)[0];
      const BadPin bad_pins[] = {{temp_pin->second, NAN, "temperature NaN"},
                                 {temp_pin->second, INFINITY, "temperature infinity"},
                                 {temp_pin->second, lo - 0.5, "temperature below its range"},
                                 {tool_pin->second, NAN, "tool length NaN"},
                                 {tool_pin->second, -INFINITY, "tool length -infinity"},
                                 {tool_pin->second, 2000.0, "tool length 2000 mm"}};
      for (const BadPin& b : bad_pins) {
        const double keep = *b.pin;
        *b.pin = b.value;
        const unsigned before = *failures_pin->second;
        double jb[3] = {-1, -1, -1};
        const EmcPose w = world_at(cube.center);
        EmcPose wb = world_at(cube.center);
        const double good[3] = {jw[0], jw[1], jw[2]};
        const int ri = m.inverse(&w, jb, nullptr, nullptr);
        const int status_after_inverse = *status_pin->second;
        const int rf = m.forward(good, &wb, nullptr, nullptr);
        check(ri == -1 && rf == -1, std::string(b.what) + ": both directions refuse");
        check(status_after_inverse == static_cast<int>(tricept::Status::invalid_input) && *status_pin->second == status_after_inverse,
              std::string(b.what) + ": status invalid_input");
        check(*failures_pin->second == before + 2, std::string(b.what) + ": two failures counted");
        check(jb[0] == -1 && wb.tran.x == cube.center[0], std::string(b.what) + ": joints and world left as they were");
        *b.pin = keep;
        check(m.inverse(&w, jb, nullptr, nullptr) == 0, std::string(b.what) + " then valid again: a pose");
      }
      *temp_pin->second = sensor.reference_temperature;

      // Joint mode.
      const double some[3] = {700.0, 710.0, 720.0};
      EmcPose wj = world_at(cube.center);
      double jj[3] = {0, 0, 0};
      check(m.kswitch(1) == 0, "kinematicsSwitch(1) is accepted");
      check(m.forward(some, &wj, nullptr, nullptr) == 0 && wj.tran.x == 700.0 && wj.tran.y == 710.0 && wj.tran.z == 720.0,
            "joint mode: forward is the identity");
      const EmcPose far_away = world_at(g.central_joint);  // no Tricept pose there: the joints still are the axes
      check(m.inverse(&far_away, jj, nullptr, nullptr) == 0 && jj[0] == g.central_joint[0] && jj[1] == g.central_joint[1] &&
                jj[2] == g.central_joint[2],
            "joint mode: inverse is the identity");
      check(m.kswitch(2) == -1 && m.inverse(&far_away, jj, nullptr, nullptr) == 0, "kinematicsSwitch(2) is refused, joint mode kept");
      check(m.kswitch(0) == 0, "kinematicsSwitch(0) is accepted");
      const EmcPose centre = world_at(cube.center);
      const tricept::InverseResult<double> ref = tricept::inverse_kinematics(g, cube.center);
      check(m.inverse(&centre, jj, nullptr, nullptr) == 0 && jj[0] == ref.commanded[0] && jj[2] == ref.commanded[2],
            "back to type 0: the Tricept's inverse kinematics");
      check(m.inverse(&far_away, jj, nullptr, nullptr) == -1, "back to type 0: a point with no pose is refused again");
    }
  }
  m.exit();
  std::printf("tricept_kins: %zu points, %zu kinematics calls, %ld allocations, forward worst %.3g mm, %d failed checks\n",
              points.size(), 2 * points.size() + unposed.size() + 3, during_kinematics, worst_forward, failures);
  return failures == 0 ? 0 : 1;
}
