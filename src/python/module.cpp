// The Python module `tricept._tricept` (pybind11 + numpy): a Machine over the CLI's config, the
// kinematics and the uncertainty of arrays of points through the library (the batch kernels for
// the uncertainty), and the analyses as the command line's own JSON documents. The Python
// package `tricept` (src/python/tricept/__init__.py) wraps it with signatures, docstrings and
// result dataclasses.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <csignal>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "config.hpp"
#include "errors.hpp"
#include "interrupt.hpp"
#include "options.hpp"
#include "output.hpp"
#include "tricept/batch.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/support/parallel.hpp"
#include "tricept/version.hpp"

namespace py = pybind11;

namespace tricept::python {
namespace {

using cli::Config;
using Points = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A machine: one loaded config, immutable (shared by every call, on any thread).
struct Machine {
  std::shared_ptr<const Config> config;
};

/// tricept.KinematicsError (set at import).
PyObject* g_kinematics_error = nullptr;

/// Points per task of the parallel loops: large enough that a task's overhead vanishes, small
/// enough that two cores share 10^4 points.
constexpr std::size_t kChunk = 2048;

// ---- SIGINT during a long call -----------------------------------------------------------

extern "C" void on_sigint(int sig) { cli::raise_interrupt_flag(sig); }

/// While alive (on Python's main thread only, where signal handlers belong): SIGINT sets the
/// flag the library's loops poll instead of running Python's handler, which cannot run while
/// the GIL is released; the previous handler is restored at the end.
/// Python's main thread (read at import).
unsigned long g_main_thread = 0;

class SigintScope {
 public:
  explicit SigintScope(bool wanted) {
    cli::clear_interrupt();
    active_ = wanted && PyThread_get_thread_ident() == g_main_thread;
    if (!active_) return;
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &previous_);
  }
  ~SigintScope() {
    if (active_) sigaction(SIGINT, &previous_, nullptr);
  }
  SigintScope(const SigintScope&) = delete;
  SigintScope& operator=(const SigintScope&) = delete;

 private:
  bool active_ = false;
  struct sigaction previous_ {};
};

/// Runs `fn` without the GIL, SIGINT stopping it with KeyboardInterrupt when `long_call` (a
/// short one is not worth the two system calls), and the library's errors as Python's:
/// ValueError for a bad input (the command line's usage and config errors),
/// tricept.KinematicsError for what the machine cannot do.
template <class Fn>
auto call_released(Fn&& fn, bool long_call = true) {
  SigintScope sigint(long_call);
  std::string message;
  enum { none, value, kinematics, interrupted, runtime } kind = none;
  decltype(fn()) result{};
  {
    py::gil_scoped_release release;
    try {
      result = fn();
    } catch (const cli::Interrupted&) {
      kind = interrupted;
    } catch (const cli::ConfigError& e) {
      kind = value, message = std::string("config error: ") + e.what();
    } catch (const cli::UsageError& e) {
      kind = value, message = e.what();
    } catch (const cli::KinematicsError& e) {
      kind = kinematics, message = e.what();
    } catch (const std::invalid_argument& e) {
      kind = value, message = e.what();
    } catch (const std::exception& e) {
      kind = runtime, message = e.what();
    }
  }
  cli::clear_interrupt();
  switch (kind) {
    case none: break;
    case value: throw py::value_error(message);
    case kinematics: PyErr_SetString(g_kinematics_error, message.c_str()); throw py::error_already_set();
    case interrupted: PyErr_SetNone(PyExc_KeyboardInterrupt); throw py::error_already_set();
    case runtime: throw std::runtime_error(message);
  }
  return result;
}

// ---- JSON documents to Python ------------------------------------------------------------

/// A JSON value as Python: objects as dicts (in the document's order), arrays of numbers as
/// numpy arrays (float64; nested arrays of equal length as 2-D), arrays of booleans as bool
/// arrays, other arrays as lists.
py::object to_python(const nlohmann::ordered_json& j);

/// The rows x cols of a JSON array of arrays of numbers, or (-1, -1).
std::pair<long, long> numeric_shape(const nlohmann::ordered_json& j) {
  if (!j.is_array() || j.empty()) return {-1, -1};
  if (j.front().is_number()) {
    for (const auto& v : j)
      if (!v.is_number()) return {-1, -1};
    return {static_cast<long>(j.size()), 0};
  }
  if (!j.front().is_array() || j.front().empty()) return {-1, -1};
  const std::size_t cols = j.front().size();
  for (const auto& row : j) {
    if (!row.is_array() || row.size() != cols) return {-1, -1};
    for (const auto& v : row)
      if (!v.is_number()) return {-1, -1};
  }
  return {static_cast<long>(j.size()), static_cast<long>(cols)};
}

py::object to_python(const nlohmann::ordered_json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [key, value] : j.items()) d[py::str(key)] = to_python(value);
      return d;
    }
    case nlohmann::json::value_t::array: {
      const auto [rows, cols] = numeric_shape(j);
      if (rows > 0 && cols == 0) {
        py::array_t<double> a(rows);
        double* p = a.mutable_data();
        for (long i = 0; i < rows; ++i) p[i] = j[static_cast<std::size_t>(i)].get<double>();
        return a;
      }
      if (rows > 0) {
        py::array_t<double> a({rows, cols});
        double* p = a.mutable_data();
        for (long i = 0; i < rows; ++i)
          for (long k = 0; k < cols; ++k) p[i * cols + k] = j[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)].get<double>();
        return a;
      }
      bool booleans = !j.empty();
      for (const auto& v : j) booleans = booleans && v.is_boolean();
      if (booleans) {
        py::array_t<bool> a(static_cast<long>(j.size()));
        for (std::size_t i = 0; i < j.size(); ++i) a.mutable_data()[i] = j[i].get<bool>();
        return a;
      }
      py::list l;
      for (const auto& v : j) l.append(to_python(v));
      return l;
    }
    default: return py::none();
  }
}

/// An analysis as the command line runs it (`args`: a subcommand and its options, without
/// --config and --json): the same parse, checks, computation and JSON document, on `machine`'s
/// config. Returns (exit code, document); a command that fails throws (call_released).
py::tuple run_command(const Machine& machine, std::vector<std::string> args) {
  if (args.empty()) throw py::value_error("no command given");
  args.insert(args.begin() + 1, "--json");  // before any "--" that ends the options
  const std::function<int()> action = [&] {
    try {
      return cli::parse_command_line(args);
    } catch (const cli::UsageError& e) {
      throw py::value_error(e.what());
    }
  }();
  nlohmann::ordered_json document;
  const int code = call_released([&] {
    cli::ConfigOverride config(*machine.config);
    cli::DocumentCapture capture;
    const int c = action();
    document = std::move(capture.document);
    return c;
  });
  return py::make_tuple(code, to_python(document));
}

// ---- Arrays of points ----------------------------------------------------------------------

/// An (N, 3) or (3,) array of points as structure of arrays; `single` when it was one point.
struct PointArrays {
  std::vector<double> x, y, z;
  bool single = false;
  std::size_t size() const { return x.size(); }
};

PointArrays points_of(const Points& a, const char* what) {
  PointArrays p;
  if (a.ndim() == 1 && a.shape(0) == 3) {
    p.single = true;
  } else if (a.ndim() != 2 || a.shape(1) != 3) {
    throw py::value_error(std::string(what) + ": expected an array of shape (3,) or (N, 3), got shape (" +
                          [&] {
                            std::string s;
                            for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
                            return s + (a.ndim() == 1 ? "," : "");
                          }() + ")");
  }
  const std::size_t n = p.single ? 1 : static_cast<std::size_t>(a.shape(0));
  p.x.resize(n);
  p.y.resize(n);
  p.z.resize(n);
  const double* d = a.data();
  for (std::size_t k = 0; k < n; ++k) {
    p.x[k] = d[3 * k];
    p.y[k] = d[3 * k + 1];
    p.z[k] = d[3 * k + 2];
  }
  return p;
}

/// fn(begin, end) over [0, n) in chunks on `threads` threads (0: all cores), stopping on SIGINT.
template <class Fn>
void for_chunks(std::size_t n, int threads, Fn&& fn) {
  const int chunks = static_cast<int>((n + kChunk - 1) / kChunk);
  parallel_for(chunks, n < 2 * kChunk ? 1 : threads, [&](int c) {
    const std::size_t begin = static_cast<std::size_t>(c) * kChunk;
    fn(begin, std::min(n, begin + kChunk));
  }, cli::interrupt_flag());
  cli::throw_if_interrupted();
}

/// A new float64 array of `shape`, its data.
py::array_t<double> new_array(std::vector<py::ssize_t> shape) { return py::array_t<double>(shape); }

/// A status array's element type: the value of tricept::Status.
using StatusCode = std::int8_t;

bool has_pose(Status s) { return s == Status::ok || s == Status::out_of_stroke; }

py::dict ik(const Machine& machine, const Points& Q, int threads) {
  const PointArrays p = points_of(Q, "ik");
  const std::size_t n = p.size();
  const std::vector<py::ssize_t> row = {static_cast<py::ssize_t>(n), 3};
  py::array_t<double> pose = new_array(row), rods = new_array(row), commanded = new_array(row);
  py::array_t<bool> in_stroke(row);
  py::array_t<StatusCode> status(static_cast<py::ssize_t>(n));
  double *pose_d = pose.mutable_data(), *rods_d = rods.mutable_data(), *cmd_d = commanded.mutable_data();
  bool* in_d = in_stroke.mutable_data();
  StatusCode* st = status.mutable_data();
  const Geometry<double>& g = machine.config->model.geometry;
  call_released([&] {
    for_chunks(n, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const InverseResult<double> r = inverse_kinematics(g, Eigen::Vector3d(p.x[k], p.y[k], p.z[k]));
        const bool posed = has_pose(r.status);
        st[k] = static_cast<StatusCode>(r.status);
        pose_d[3 * k] = posed ? r.pose.alpha : 0.0;
        pose_d[3 * k + 1] = posed ? r.pose.beta : 0.0;
        pose_d[3 * k + 2] = posed ? r.pose.z : 0.0;
        for (int i = 0; i < 3; ++i) {
          rods_d[3 * k + i] = posed ? r.rods[i] : 0.0;
          cmd_d[3 * k + i] = posed ? r.commanded[i] : 0.0;
          in_d[3 * k + i] = posed && r.in_stroke[static_cast<std::size_t>(i)];
        }
      }
    });
    return 0;
  }, n > kChunk);
  py::dict d;
  d["pose"] = pose;
  d["rods"] = rods;
  d["commanded"] = commanded;
  d["in_stroke"] = in_stroke;
  d["status"] = status;
  d["single"] = p.single;
  return d;
}

py::dict fk(const Machine& machine, const Points& lengths, int threads) {
  const PointArrays p = points_of(lengths, "fk");
  const std::size_t n = p.size();
  const std::vector<py::ssize_t> row = {static_cast<py::ssize_t>(n), 3};
  py::array_t<double> point = new_array(row), pose = new_array(row);
  py::array_t<bool> in_stroke(row);
  py::array_t<StatusCode> status(static_cast<py::ssize_t>(n));
  py::array_t<std::int32_t> iterations(static_cast<py::ssize_t>(n));
  double *point_d = point.mutable_data(), *pose_d = pose.mutable_data();
  bool* in_d = in_stroke.mutable_data();
  StatusCode* st = status.mutable_data();
  std::int32_t* it = iterations.mutable_data();
  const Geometry<double>& g = machine.config->model.geometry;
  call_released([&] {
    for_chunks(n, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const ForwardResult<double> r = forward_kinematics_commanded(g, Eigen::Vector3d(p.x[k], p.y[k], p.z[k]));
        const bool posed = has_pose(r.status);
        st[k] = static_cast<StatusCode>(r.status);
        it[k] = r.iterations;
        pose_d[3 * k] = posed ? r.pose.alpha : 0.0;
        pose_d[3 * k + 1] = posed ? r.pose.beta : 0.0;
        pose_d[3 * k + 2] = posed ? r.pose.z : 0.0;
        for (int i = 0; i < 3; ++i) {
          point_d[3 * k + i] = posed ? r.point[i] : 0.0;
          in_d[3 * k + i] = posed && r.in_stroke[static_cast<std::size_t>(i)];
        }
      }
    });
    return 0;
  }, n > kChunk);
  py::dict d;
  d["point"] = point;
  d["pose"] = pose;
  d["in_stroke"] = in_stroke;
  d["status"] = status;
  d["iterations"] = iterations;
  d["single"] = p.single;
  return d;
}

/// The closed form applies: the paper's five inputs on its joint angles (as the sweep decides).
bool closed_form_applies(const Config& c) { return c.paper_form && has_paper_joint_angles(c.design); }

/// The uncertainty of every point: route "auto" (the paper's closed form, eq. 20, in SIMD where
/// it applies, else the full model's autodiff), "closed_form" or "autodiff".
py::dict uncertainty(const Machine& machine, const Points& Q, const std::string& route, bool want_sensitivity,
                     bool check_condition, int threads) {
  const Config& config = *machine.config;
  if (route != "auto" && route != "closed_form" && route != "autodiff")
    throw py::value_error("route: expected auto, closed_form or autodiff, got '" + route + "'");
  const bool closed = route == "closed_form" || (route == "auto" && closed_form_applies(config));
  if (closed && !closed_form_applies(config))
    throw py::value_error("route closed_form: the config is not the paper's form (five inputs, joint angles 0, +-120 deg)");
  if (!closed && !check_condition)
    throw py::value_error("check_condition=False: only the closed form skips the condition number");
  const PointArrays p = points_of(Q, "uncertainty");
  const std::size_t n = p.size();
  const int m = config.model.size();
  const auto N = static_cast<py::ssize_t>(n);
  py::array_t<double> covariance = new_array({N, 3, 3}), u = new_array({N, 3}), rods = new_array({N, 3});
  py::array_t<double> largest = new_array({N}), condition = new_array({N});
  py::array_t<bool> in_stroke({N, py::ssize_t{3}});
  py::array_t<StatusCode> status(N);
  py::array_t<double> sensitivity = want_sensitivity ? new_array({N, 3, py::ssize_t{m}}) : new_array({0});
  double *cov_d = covariance.mutable_data(), *u_d = u.mutable_data(), *rods_d = rods.mutable_data();
  double *lam_d = largest.mutable_data(), *cond_d = condition.mutable_data();
  double* sens_d = sensitivity.mutable_data();
  bool* in_d = in_stroke.mutable_data();
  StatusCode* st = status.mutable_data();
  call_released([&] {
    for_chunks(n, threads, [&](std::size_t begin, std::size_t end) {
      const std::size_t c = end - begin;
      // The kernels' structure of arrays for this chunk (per-thread scratch), then the rows.
      thread_local UncertaintyBatch batch;
      thread_local std::vector<Status> statuses;
      batch.status.resize(c);
      for (auto& a : batch.rods) a.resize(c);
      batch.in_stroke.resize(c);
      for (auto& a : batch.covariance) a.resize(c);
      for (auto& a : batch.u) a.resize(c);
      batch.largest.resize(c);
      batch.condition.resize(c);
      UncertaintyBatchView view = batch.view();
      view.status = std::span<Status>(batch.status.data(), c);
      for (int i = 0; i < 3; ++i) {
        view.rods[i] = std::span<double>(batch.rods[i].data(), c);
        view.u[i] = std::span<double>(batch.u[i].data(), c);
      }
      for (int e = 0; e < 6; ++e) view.covariance[e] = std::span<double>(batch.covariance[e].data(), c);
      view.in_stroke = std::span<std::uint8_t>(batch.in_stroke.data(), c);
      view.largest = std::span<double>(batch.largest.data(), c);
      view.condition = std::span<double>(batch.condition.data(), c);
      // The sensitivity is (N, 3, m) row-major per point: the kernels' own layout.
      view.sensitivity = want_sensitivity ? std::span<double>(sens_d + begin * 3 * static_cast<std::size_t>(m), c * 3 * static_cast<std::size_t>(m))
                                          : std::span<double>();
      const PointsSoA P{std::span<const double>(p.x.data() + begin, c), std::span<const double>(p.y.data() + begin, c),
                        std::span<const double>(p.z.data() + begin, c)};
      const Status s = closed ? paper_uncertainty_batch(config.design, config.U_x, P, view, {check_condition})
                              : model_uncertainty_batch(config.model, P, view);
      if (s != Status::ok) throw std::runtime_error("uncertainty: the batch kernel refused its arrays (a bug)");
      for (std::size_t k = 0; k < c; ++k) {
        const std::size_t o = begin + k;
        st[o] = static_cast<StatusCode>(batch.status[k]);
        for (int e = 0; e < 6; ++e) {
          const auto [i, j] = kUyElements[e];
          cov_d[9 * o + 3 * i + j] = cov_d[9 * o + 3 * j + i] = batch.covariance[e][k];
        }
        for (int i = 0; i < 3; ++i) {
          u_d[3 * o + i] = batch.u[i][k];
          rods_d[3 * o + i] = batch.rods[i][k];
          in_d[3 * o + i] = ((batch.in_stroke[k] >> i) & 1) != 0;
        }
        lam_d[o] = batch.largest[k];
        cond_d[o] = check_condition ? batch.condition[k] : 0.0;
      }
    });
    return 0;
  }, n > kChunk);
  py::dict d;
  d["covariance"] = covariance;
  d["standard_uncertainty"] = u;
  d["largest_standard_uncertainty"] = largest;
  d["condition_number"] = condition;
  d["rods"] = rods;
  d["in_stroke"] = in_stroke;
  d["status"] = status;
  if (want_sensitivity) d["sensitivity"] = sensitivity;
  d["route"] = closed ? "closed form (eq. 20)" : "autodiff of the full model";
  d["single"] = p.single;
  return d;
}

// ---- The machine's description -------------------------------------------------------------

py::array_t<double> vector_of(const Eigen::Vector3d& v) {
  py::array_t<double> a(3);
  for (int i = 0; i < 3; ++i) a.mutable_data()[i] = v[i];
  return a;
}

py::array_t<double> matrix_of(const Eigen::MatrixXd& m) {
  py::array_t<double> a({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) a.mutable_data()[i * m.cols() + j] = m(i, j);
  return a;
}

py::dict geometry_of(const Machine& machine) {
  const Geometry<double>& g = machine.config->model.geometry;
  Eigen::Matrix3d base, platform;
  for (int i = 0; i < 3; ++i) {
    base.row(i) = g.base_joints[static_cast<std::size_t>(i)].transpose();
    platform.row(i) = g.platform_joints[static_cast<std::size_t>(i)].transpose();
  }
  py::dict d;
  d["base_joints"] = matrix_of(base);
  d["platform_joints"] = matrix_of(platform);
  d["tool"] = vector_of(g.tool);
  d["central_joint"] = vector_of(g.central_joint);
  d["rod_offset"] = vector_of(g.rod_offset);
  d["rod_scale"] = vector_of(g.rod_scale);
  d["stroke"] = py::make_tuple(g.stroke_min, g.stroke_max);
  return d;
}

Machine machine_of(Config config) { return Machine{std::make_shared<const Config>(std::move(config))}; }

Machine load(const std::function<Config()>& fn) {
  return call_released([&] { return std::optional<Machine>(machine_of(fn())); }, false).value();
}

}  // namespace
}  // namespace tricept::python

PYBIND11_MODULE(_tricept, m) {
  using namespace tricept;
  using namespace tricept::python;
  m.doc() = "tricept's C++ core (use the package `tricept`, which wraps it)";
  m.attr("__version__") = kVersion;
  m.attr("batch_architecture") = batch_architecture();
  g_main_thread = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
  static py::exception<cli::KinematicsError> kinematics_error(m, "KinematicsError", PyExc_RuntimeError);
  g_kinematics_error = kinematics_error.ptr();
  py::list statuses;
  for (int s = 0; s <= static_cast<int>(Status::cancelled); ++s) statuses.append(std::string(to_string(static_cast<Status>(s))));
  m.attr("status_names") = statuses;

  py::class_<Machine>(m, "Machine")
      .def_static("paper", [] { return load([] { return cli::paper_config(); }); })
      .def_static("from_yaml", [](const std::string& path) { return load([&] { return cli::load_config_file(path); }); })
      .def_static("from_text", [](const std::string& text, const std::string& source) {
        return load([&] { return cli::parse_config(text, source); });
      })
      .def_property_readonly("source", [](const Machine& x) { return x.config->source; })
      .def_property_readonly("paper_form", [](const Machine& x) { return x.config->paper_form; })
      .def_property_readonly("closed_form", [](const Machine& x) { return closed_form_applies(*x.config); })
      .def_property_readonly("geometry", &geometry_of)
      .def_property_readonly("inputs", [](const Machine& x) {
        std::vector<std::string> names;
        for (const Input& i : x.config->model.inputs) names.push_back(i.name);
        return names;
      })
      .def_property_readonly("units", [](const Machine& x) {
        std::vector<std::string> units;
        for (const Input& i : x.config->model.inputs) units.push_back(i.unit);
        return units;
      })
      .def_property_readonly("input_covariance", [](const Machine& x) { return matrix_of(x.config->model.U_x); })
      .def_property_readonly("input_model", [](const Machine& x) { return cli::input_model_description(*x.config); })
      .def_property_readonly("cube", [](const Machine& x) -> py::object {
        if (!x.config->cube) return py::none();
        return py::make_tuple(vector_of(x.config->cube->center), x.config->cube->side);
      })
      .def("_ik", &ik, py::arg("Q"), py::arg("threads"))
      .def("_fk", &fk, py::arg("rods"), py::arg("threads"))
      .def("_uncertainty", &uncertainty, py::arg("Q"), py::arg("route"), py::arg("sensitivity"), py::arg("check_condition"),
           py::arg("threads"))
      .def("_run", &run_command, py::arg("args"));
}
