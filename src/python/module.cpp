// The Python module `tricept._tricept` (pybind11 + numpy): a Machine over the CLI's config, the
// kinematics and the uncertainty of arrays of points through the library (the batch kernels for
// the uncertainty), and the analyses as the command line's own JSON documents. The Python
// package `tricept` (src/python/tricept/__init__.py) wraps it with signatures, docstrings and
// result dataclasses.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <csignal>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/analyses.hpp"
#include "report/report.hpp"
#include "app/option_fields.hpp"
#include "io/config.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/output.hpp"
#include "tricept/batch.hpp"
#include "tricept/kinematics/forward.hpp"
#include "tricept/kinematics/inverse.hpp"
#include "tricept/stiffness/loads.hpp"
#include "tricept/support/parallel.hpp"
#include "tricept/version.hpp"

#include "python/result_array.hpp"

namespace py = pybind11;

namespace tricept::python {
namespace {

using app::Config;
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

/// While a call of Python's main thread runs: the flag SIGINT sets, the call's cancellation token
/// (an analysis polls its own), or null (the array functions poll the process's interrupt flag).
std::atomic<std::atomic<bool>*> g_sigint_target{nullptr};
/// Whether SIGINT came during the call (KeyboardInterrupt), rather than its token's owner
/// (tricept.Cancelled).
std::atomic<bool> g_sigint_arrived{false};
static_assert(std::atomic<std::atomic<bool>*>::is_always_lock_free, "set from a signal handler");

extern "C" void on_sigint(int sig) {
  g_sigint_arrived.store(true);
  if (std::atomic<bool>* token = g_sigint_target.load())
    token->store(true);
  else
    app::raise_interrupt_flag(sig);
}

/// tricept.Cancelled (set at import): a call stopped by its tricept.Cancel.
PyObject* g_cancelled = nullptr;

/// tricept.Cancel: a cancellation token. An analysis given it (`cancel=`) stops soon after
/// `set()` (from any thread) with tricept.Cancelled; other calls run on.
struct CancelToken {
  std::atomic<bool> flag{false};
};

/// While alive (on Python's main thread only, where signal handlers belong): SIGINT sets the
/// flag the library's loops poll instead of running Python's handler, which cannot run while
/// the GIL is released; the previous handler is restored at the end.
/// Python's main thread (read at import).
unsigned long g_main_thread = 0;

class SigintScope {
 public:
  /// `token`: the call's own flag, which SIGINT then sets (not the process's).
  explicit SigintScope(bool wanted, std::atomic<bool>* token = nullptr) {
    if (token == nullptr) app::clear_interrupt();
    active_ = wanted && PyThread_get_thread_ident() == g_main_thread;
    if (!active_) return;
    g_sigint_arrived.store(false);
    g_sigint_target.store(token);
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &previous_);
  }
  ~SigintScope() {
    if (!active_) return;
    sigaction(SIGINT, &previous_, nullptr);
    g_sigint_target.store(nullptr);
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
auto call_released(Fn&& fn, bool long_call = true, std::atomic<bool>* token = nullptr) {
  SigintScope sigint(long_call, token);
  std::string message;
  enum { none, value, kinematics, interrupted, output, runtime } kind = none;
  decltype(fn()) result{};
  {
    py::gil_scoped_release release;
    try {
      result = fn();
    } catch (const app::Interrupted&) {
      kind = interrupted;
    } catch (const app::ConfigError& e) {
      kind = value, message = std::string("config error: ") + e.what();
    } catch (const app::UsageError& e) {
      kind = value, message = e.what();
    } catch (const app::KinematicsError& e) {
      kind = kinematics, message = e.what();
    } catch (const app::OutputError& e) {
      kind = output, message = e.what();
    } catch (const std::invalid_argument& e) {
      kind = value, message = e.what();
    } catch (const std::exception& e) {
      kind = runtime, message = e.what();
    }
  }
  if (token == nullptr) app::clear_interrupt();
  if (kind == interrupted && token != nullptr && !g_sigint_arrived.load()) {
    PyErr_SetString(g_cancelled, "cancelled");
    throw py::error_already_set();
  }
  switch (kind) {
    case none: break;
    case value: throw py::value_error(message);
    case kinematics: PyErr_SetString(g_kinematics_error, message.c_str()); throw py::error_already_set();
    case interrupted: PyErr_SetNone(PyExc_KeyboardInterrupt); throw py::error_already_set();
    case output: PyErr_SetString(PyExc_OSError, message.c_str()); throw py::error_already_set();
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

/// `fn()`'s value, or its UsageError as Python's ValueError (an option's setter).
template <class Fn>
auto value_or_raise(Fn&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const app::UsageError& e) {
    throw py::value_error(e.what());
  }
}

/// The call's cancellation token (app/analyses.hpp, `cancel`): the caller's tricept.Cancel, or
/// `own`, so that SIGINT stops this call and no other; null for an analysis without one.
template <class Options>
std::atomic<bool>* attach_token(Options& options, std::atomic<bool>& own) {
  if constexpr (requires { options.cancel; }) {
    if (options.cancel == nullptr) options.cancel = &own;
    // The caller's flag is a CancelToken's (the `cancel` property's setter), not const.
    return const_cast<std::atomic<bool>*>(options.cancel);
  } else {
    return nullptr;
  }
}

/// An analysis of the application layer (app/analyses.hpp) on `machine`'s config with `options`
/// (built by the package from keyword arguments): the same checks, messages and document as the
/// command line's --json. Returns (exit code, document, warnings); a failure throws (call_released).
template <class Options, class Fn>
py::tuple analysis(Options options, Fn&& fn) {
  options.json = true;
  std::atomic<bool> own{false};
  std::atomic<bool>* token = attach_token(options, own);
  const app::Result r = call_released([&] { return fn(options); }, true, token);
  return py::make_tuple(r.exit_code, to_python(r.document), r.warnings);
}

// ---- Arrays of points ----------------------------------------------------------------------

/// An (N, 3) or (3,) float64 array of points (C order), read in place chunk by chunk.
struct PointsIn {
  const double* data = nullptr;
  std::size_t n = 0;
  bool single = false;  ///< given as one point, shape (3,)
  Eigen::Vector3d operator[](std::size_t k) const { return {data[3 * k], data[3 * k + 1], data[3 * k + 2]}; }
};

PointsIn points_in(const Points& a, const char* what) {
  PointsIn p;
  if (a.ndim() == 1 && a.shape(0) == 3) {
    p.single = true;
  } else if (a.ndim() != 2 || a.shape(1) != 3) {
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    throw py::value_error(std::string(what) + ": expected an array of shape (3,) or (N, 3), got shape (" + shape +
                          (a.ndim() == 1 ? ",)" : ")"));
  }
  p.n = p.single ? 1 : static_cast<std::size_t>(a.shape(0));
  p.data = a.data();
  return p;
}

/// The shape of a result for N points: (N, rest...), or (rest...) for one point given as (3,).
std::vector<py::ssize_t> dims(const PointsIn& p, std::initializer_list<py::ssize_t> rest) {
  std::vector<py::ssize_t> d;
  if (!p.single) d.push_back(static_cast<py::ssize_t>(p.n));
  d.insert(d.end(), rest);
  return d;
}

/// A per-point scalar result: an (N,) array, or for one point a Python number (no array to make:
/// the call's overhead is the arrays it creates).
template <class T>
struct PerPoint {
  PerPoint(const PointsIn& p) {
    if (!p.single) {
      array = new_result_array<T>({static_cast<py::ssize_t>(p.n)});
      data = array.mutable_data();
    }
  }
  py::object result(bool as_int = false) const {
    if (data != &one) return array;
    return as_int ? py::object(py::int_(static_cast<long>(one))) : py::object(py::float_(static_cast<double>(one)));
  }
  py::array_t<T> array;
  T one{};
  T* data = &one;
};

/// fn(begin, end) over [0, n) in chunks on `threads` threads (0: all cores), stopping on SIGINT.
template <class Fn>
void for_chunks(std::size_t n, int threads, Fn&& fn) {
  const int chunks = static_cast<int>((n + kChunk - 1) / kChunk);
  parallel_for(chunks, n < 2 * kChunk ? 1 : threads, [&](int c) {
    const std::size_t begin = static_cast<std::size_t>(c) * kChunk;
    fn(begin, std::min(n, begin + kChunk));
  }, app::interrupt_flag());
  app::throw_if_interrupted();
}

/// A new, uninitialised float64 array (large ones on huge pages: result_array.hpp).
py::array_t<double> new_array(const std::vector<py::ssize_t>& shape) { return new_result_array<double>(shape); }

/// A status array's element type: the value of tricept::Status.
using StatusCode = std::int8_t;


/// A pose as alpha, beta, z at `out`, or zeros when there is none.
void put_pose(double* out, bool posed, const Pose<double>& pose) {
  out[0] = posed ? pose.alpha : 0.0;
  out[1] = posed ? pose.beta : 0.0;
  out[2] = posed ? pose.z : 0.0;
}

/// (pose, rods, commanded, in_stroke, status, single).
py::tuple ik(const Machine& machine, const Points& Q, int threads) {
  const PointsIn p = points_in(Q, "ik");
  py::array_t<double> pose = new_array(dims(p, {3})), rods = new_array(dims(p, {3})), commanded = new_array(dims(p, {3}));
  py::array_t<bool> in_stroke = new_result_array<bool>(dims(p, {3}));
  PerPoint<StatusCode> status(p);
  double *pose_d = pose.mutable_data(), *rods_d = rods.mutable_data(), *cmd_d = commanded.mutable_data();
  bool* in_d = in_stroke.mutable_data();
  StatusCode* st = status.data;
  const Geometry<double>& g = machine.config->model.geometry;
  const auto work = [&] {
    for_chunks(p.n, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const InverseResult<double> r = inverse_kinematics(g, p[k]);
        const bool posed = has_pose(r.status);
        st[k] = static_cast<StatusCode>(r.status);
        put_pose(pose_d + 3 * k, posed, r.pose);
        for (int i = 0; i < 3; ++i) {
          rods_d[3 * k + i] = posed ? r.rods[i] : 0.0;
          cmd_d[3 * k + i] = posed ? r.commanded[i] : 0.0;
          in_d[3 * k + i] = posed && r.in_stroke[static_cast<std::size_t>(i)];
        }
      }
    });
    return 0;
  };
  // The GIL released (and SIGINT polled: long calls only) for more than one point.
  p.n > 1 ? call_released(work, p.n > kChunk) : work();
  return py::make_tuple(pose, rods, commanded, in_stroke, status.result(true), p.single);
}

/// The stiffness at points Q (tricept/stiffness, issue 53): (compliance [mm/N], translational
/// stiffness [N/um] ascending, its directions, rod stiffness [N/um], deflection [mm] and rod
/// forces [N] under the config's loads (None without loads), status, single). A point without a
/// usable stiffness (no pose, a singular one) has zeros and its status.
py::tuple stiffness(const Machine& machine, const Points& Q, int threads) {
  if (!machine.config->stiffness)
    throw std::invalid_argument("stiffness: the config " + machine.config->source +
                                " has no stiffness section (docs/config.md, \"Stiffness and loads\")");
  const PointsIn p = points_in(Q, "stiffness");
  const app::StiffnessSection& section = *machine.config->stiffness;
  const bool loaded = section.loads.has_value();
  py::array_t<double> compliance = new_array(dims(p, {3, 3})), values = new_array(dims(p, {3})),
                      directions = new_array(dims(p, {3, 3})), rods = new_array(dims(p, {3}));
  py::array_t<double> deflection_a = new_array(dims(p, {loaded ? 3 : 0})), force = new_array(dims(p, {loaded ? 3 : 0}));
  PerPoint<StatusCode> status(p);
  double *c_d = compliance.mutable_data(), *v_d = values.mutable_data(), *dir_d = directions.mutable_data(), *r_d = rods.mutable_data();
  double *d_d = deflection_a.mutable_data(), *f_d = force.mutable_data();
  StatusCode* st = status.data;
  const Geometry<double>& g = machine.config->model.geometry;
  const auto work = [&] {
    for_chunks(p.n, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const PoseStiffness ps = pose_stiffness(g, section.springs, p[k]);
        const bool ok = ps.status == Status::ok || ps.status == Status::out_of_stroke;
        st[k] = static_cast<StatusCode>(ps.status);
        const TranslationalStiffness t = translational_stiffness(ps.compliance);
        for (int i = 0; i < 3; ++i) {
          v_d[3 * k + i] = ok ? 1e-3 * t.values[i] : 0.0;
          r_d[3 * k + i] = ok ? 1e-3 * ps.rod_stiffness[i] : 0.0;
          for (int j = 0; j < 3; ++j) {
            c_d[9 * k + 3 * i + j] = ok ? ps.compliance(i, j) : 0.0;
            dir_d[9 * k + 3 * i + j] = ok ? t.directions(i, j) : 0.0;  // column j: values[j]'s direction
          }
        }
        if (!loaded) continue;
        const Deflection d = deflection(ps, load_wrench(ps, g.tool, *section.loads));
        for (int i = 0; i < 3; ++i) {
          d_d[3 * k + i] = ok ? d.tool[i] : 0.0;
          f_d[3 * k + i] = ok ? d.rod_force[i] : 0.0;
        }
      }
    });
    return 0;
  };
  p.n > 1 ? call_released(work, p.n > kChunk) : work();
  return py::make_tuple(compliance, values, directions, rods, loaded ? py::object(deflection_a) : py::object(py::none()),
                        loaded ? py::object(force) : py::object(py::none()), status.result(true), p.single);
}

/// (point, pose, in_stroke, status, iterations, single).
py::tuple fk(const Machine& machine, const Points& lengths, int threads) {
  const PointsIn p = points_in(lengths, "fk");
  py::array_t<double> point = new_array(dims(p, {3})), pose = new_array(dims(p, {3}));
  py::array_t<bool> in_stroke = new_result_array<bool>(dims(p, {3}));
  PerPoint<StatusCode> status(p);
  PerPoint<std::int32_t> iterations(p);
  double *point_d = point.mutable_data(), *pose_d = pose.mutable_data();
  bool* in_d = in_stroke.mutable_data();
  StatusCode* st = status.data;
  std::int32_t* it = iterations.data;
  const Geometry<double>& g = machine.config->model.geometry;
  const auto work = [&] {
    for_chunks(p.n, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const ForwardResult<double> r = forward_kinematics_commanded(g, p[k]);
        const bool posed = has_pose(r.status);
        st[k] = static_cast<StatusCode>(r.status);
        it[k] = r.iterations;
        put_pose(pose_d + 3 * k, posed, r.pose);
        // The lengths' own stroke verdicts, also where no pose was found (fk of 100 mm rods said
        // only not_converged: issue 51): a length out of stroke says why there is none.
        const std::array<bool, kRodCount> in = posed ? r.in_stroke : rods_in_stroke(g, joint_lengths_of_commanded(g, p[k]));
        for (int i = 0; i < 3; ++i) {
          point_d[3 * k + i] = posed ? r.point[i] : 0.0;
          in_d[3 * k + i] = in[static_cast<std::size_t>(i)];
        }
      }
    });
    return 0;
  };
  p.n > 1 ? call_released(work, p.n > kChunk) : work();
  return py::make_tuple(point, pose, in_stroke, status.result(true), iterations.result(true), p.single);
}

/// The closed form applies: the paper's five inputs on its joint angles (as the sweep decides).
bool closed_form_applies(const Config& c) { return closed_form_design(c).has_value(); }

/// The kernel an uncertainty call runs.
enum class Route {
  closed_form,  ///< the paper's closed form (eq. 20), SIMD: `paper_uncertainty_batch`
  full,         ///< the full model with its derivatives written out, SIMD: `model_uncertainty_batch`
  autodiff,     ///< the full model by autodiff, point by point: `tricept-unc point`'s numbers to the bit
};

/// The name a result reports for its route.
const char* route_name(Route r) {
  return r == Route::closed_form ? "closed form (eq. 20)" : r == Route::full ? "full model (SIMD)" : "autodiff of the full model";
}

/// route "auto" (the paper's closed form where it applies, else the full model's SIMD kernel),
/// "closed_form", "full" or "autodiff".
Route route_of(const Config& config, const std::string& route, bool check_condition) {
  if (route != "auto" && route != "closed_form" && route != "full" && route != "autodiff")
    throw py::value_error("route: expected auto, closed_form, full or autodiff, got '" + route + "'");
  const bool closed = route == "closed_form" || (route == "auto" && closed_form_applies(config));
  if (closed && !closed_form_applies(config))
    throw py::value_error("route closed_form: the config is not the paper's form (five inputs, joint angles 0, +-120 deg)");
  if (!closed && !check_condition)
    throw py::value_error("check_condition=False: only the closed form skips the condition number");
  return closed ? Route::closed_form : route == "autodiff" ? Route::autodiff : Route::full;
}

/// What an uncertainty call returns besides U_y.
struct Wanted {
  double* covariance = nullptr;   ///< (N, 3, 3), or null
  double* sensitivity = nullptr;  ///< (N, 3, m), or null
  bool details = false;           ///< u, sqrt(lambda_max), condition, rods, in-stroke flags, status
};

/// The batch kernels over the points chunk by chunk: each chunk's structure of arrays in
/// per-thread scratch (a few hundred KB, in cache), then `sink(begin, count, batch)` writes the
/// rows. The sensitivity goes straight into its (N, 3, m) array: the kernels' own layout.
template <class Sink>
void uncertainty_chunks(const Config& config, Route route, bool check_condition, const PointsIn& p, int threads,
                        const Wanted& want, Sink&& sink) {
  const std::size_t m = static_cast<std::size_t>(config.model.size());
  for_chunks(p.n, threads, [&](std::size_t begin, std::size_t end) {
    const std::size_t c = end - begin;
    thread_local std::vector<double> xyz;
    thread_local UncertaintyBatch batch;
    xyz.resize(3 * c);
    double* soa = xyz.data();
    const double* aos = p.data + 3 * begin;
    for (std::size_t k = 0; k < c; ++k)
      for (std::size_t i = 0; i < 3; ++i) soa[i * c + k] = aos[3 * k + i];
    batch.status.resize(c);
    for (auto& a : batch.covariance) a.resize(c);
    UncertaintyBatchView view;
    view.status = std::span<Status>(batch.status.data(), c);
    for (int e = 0; e < 6; ++e) view.covariance[e] = std::span<double>(batch.covariance[e].data(), c);
    if (want.details) {
      for (int i = 0; i < 3; ++i) {
        batch.rods[i].resize(c);
        batch.u[i].resize(c);
        view.rods[i] = std::span<double>(batch.rods[i].data(), c);
        view.u[i] = std::span<double>(batch.u[i].data(), c);
      }
      batch.in_stroke.resize(c);
      batch.largest.resize(c);
      batch.condition.resize(c);
      view.in_stroke = std::span<std::uint8_t>(batch.in_stroke.data(), c);
      view.largest = std::span<double>(batch.largest.data(), c);
      if (check_condition) view.condition = std::span<double>(batch.condition.data(), c);
    }
    if (want.sensitivity != nullptr) view.sensitivity = std::span<double>(want.sensitivity + begin * 3 * m, c * 3 * m);
    const PointsSoA P{std::span<const double>(xyz.data(), c), std::span<const double>(xyz.data() + c, c),
                      std::span<const double>(xyz.data() + 2 * c, c)};
    const Status s = route == Route::closed_form
                         ? paper_uncertainty_batch(*closed_form_design(config), config.U_x, P, view, {check_condition})
                     : route == Route::full ? model_uncertainty_batch(config.model, P, view)
                                            : detail::model_uncertainty_scalar(config.model, P, view);
    if (s != Status::ok) throw std::runtime_error("uncertainty: the batch kernel refused its arrays (a bug)");
    if (want.covariance != nullptr) {
      // From local pointers (the thread-local vectors' data pointers loaded once).
      const double *c0 = batch.covariance[0].data(), *c1 = batch.covariance[1].data(), *c2 = batch.covariance[2].data(),
                   *c3 = batch.covariance[3].data(), *c4 = batch.covariance[4].data(), *c5 = batch.covariance[5].data();
      double* out = want.covariance + 9 * begin;
      for (std::size_t k = 0; k < c; ++k, out += 9) {
        out[0] = c0[k];
        out[1] = out[3] = c1[k];
        out[2] = out[6] = c2[k];
        out[4] = c3[k];
        out[5] = out[7] = c4[k];
        out[8] = c5[k];
      }
    }
    sink(begin, c, batch);
  });
}

static_assert(kUyElements[0] == std::pair{0, 0} && kUyElements[1] == std::pair{0, 1} && kUyElements[2] == std::pair{0, 2} &&
                  kUyElements[3] == std::pair{1, 1} && kUyElements[4] == std::pair{1, 2} && kUyElements[5] == std::pair{2, 2},
              "the covariance rows above are written in this order");

/// U_y (N, 3, 3) [mm^2] alone, into `out` when given (an (N, 3, 3) float64 C-order array).
py::array_t<double> covariance(const Machine& machine, const Points& Q, const std::string& route, bool check_condition,
                               int threads, const py::object& out) {
  const Config& config = *machine.config;
  const Route kernel = route_of(config, route, check_condition);
  const PointsIn p = points_in(Q, "covariance");
  const auto N = static_cast<py::ssize_t>(p.n);
  py::array_t<double> U;
  if (!out.is_none()) {
    // Checked, never converted: a converted copy would take the results away from the caller.
    using Out = py::array_t<double, py::array::c_style>;
    const std::string want = "covariance: out must be a writeable C-contiguous float64 array of shape (" + std::to_string(N) + ", 3, 3)";
    if (p.single || !Out::check_(out)) throw py::value_error(want);
    U = py::reinterpret_borrow<Out>(out);
    if (U.ndim() != 3 || U.shape(0) != N || U.shape(1) != 3 || U.shape(2) != 3 || !U.writeable()) throw py::value_error(want);
  } else {
    U = new_array(dims(p, {3, 3}));
  }
  Wanted want;
  want.covariance = U.mutable_data();
  const auto work = [&] {
    uncertainty_chunks(config, kernel, check_condition, p, threads, want, [](std::size_t, std::size_t, const UncertaintyBatch&) {});
    return 0;
  };
  p.n > 1 ? call_released(work, p.n > kChunk) : work();
  return U;
}

/// (covariance, u, U = k u, sqrt(lambda_max), condition, rods, in_stroke, status, sensitivity or
/// None, route, single); without the leading axis for one point given as (3,).
py::tuple uncertainty(const Machine& machine, const Points& Q, const std::string& route, bool want_sensitivity,
                      bool check_condition, double k, int threads) {
  const Config& config = *machine.config;
  const Route kernel = route_of(config, route, check_condition);
  const PointsIn p = points_in(Q, want_sensitivity ? "sensitivity" : "uncertainty");
  const auto m = static_cast<py::ssize_t>(config.model.size());
  py::array_t<double> U = new_array(dims(p, {3, 3})), u = new_array(dims(p, {3})), expanded = new_array(dims(p, {3}));
  py::array_t<double> rods = new_array(dims(p, {3}));
  PerPoint<double> largest(p), condition(p);
  py::array_t<bool> in_stroke = new_result_array<bool>(dims(p, {3}));
  PerPoint<StatusCode> status(p);
  py::object sensitivity = py::none();
  Wanted want;
  want.covariance = U.mutable_data();
  want.details = true;
  if (want_sensitivity) {
    py::array_t<double> A = new_array(dims(p, {3, m}));
    want.sensitivity = A.mutable_data();
    sensitivity = A;
  }
  double *u_d = u.mutable_data(), *U_d = expanded.mutable_data(), *rods_d = rods.mutable_data(), *lam_d = largest.data, *cond_d = condition.data;
  bool* in_d = in_stroke.mutable_data();
  StatusCode* st = status.data;
  const auto work = [&] {
    uncertainty_chunks(config, kernel, check_condition, p, threads, want,
                       [&](std::size_t begin, std::size_t c, const UncertaintyBatch& b) {
                         // One array at a time from local pointers: a store through the int8
                         // statuses or the bools may alias anything, and would make the compiler
                         // reload every other pointer after it, were they in one loop.
                         const Status* b_status = b.status.data();
                         StatusCode* st_o = st + begin;
                         for (std::size_t j = 0; j < c; ++j) st_o[j] = static_cast<StatusCode>(b_status[j]);
                         const std::uint8_t* b_in = b.in_stroke.data();
                         bool* in_o = in_d + 3 * begin;
                         for (std::size_t j = 0; j < c; ++j)
                           for (int i = 0; i < 3; ++i) in_o[3 * j + static_cast<std::size_t>(i)] = ((b_in[j] >> i) & 1) != 0;
                         for (int i = 0; i < 3; ++i) {
                           const double* b_u = b.u[i].data();
                           const double* b_rods = b.rods[i].data();
                           double* u_o = u_d + 3 * begin + i;
                           double* U_o = U_d + 3 * begin + i;
                           double* rods_o = rods_d + 3 * begin + i;
                           for (std::size_t j = 0; j < c; ++j) {
                             u_o[3 * j] = b_u[j];
                             U_o[3 * j] = k * b_u[j];
                             rods_o[3 * j] = b_rods[j];
                           }
                         }
                         const double* b_largest = b.largest.data();
                         const double* b_condition = b.condition.data();
                         double* lam_o = lam_d + begin;
                         double* cond_o = cond_d + begin;
                         for (std::size_t j = 0; j < c; ++j) {
                           lam_o[j] = b_largest[j];
                           cond_o[j] = check_condition ? b_condition[j] : 0.0;
                         }
                       });
    return 0;
  };
  p.n > 1 ? call_released(work, p.n > kChunk) : work();
  return py::make_tuple(U, u, expanded, largest.result(), condition.result(), rods, in_stroke, status.result(true), sensitivity,
                        route_name(kernel), p.single);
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

/// One field of an options class (app/option_fields.hpp) as a Python attribute, its help as its
/// docstring: a frame and a length unit by their names ("machine", "mm"; a wrong name is a
/// ValueError naming the attribute), an instrument model as (A, B) [um, um/m] or None, the rest
/// as pybind11 converts them (a point or a pair from any sequence of numbers, None for none).
template <class C, class F>
void bind_python_field(C& c, const F& f) {
  using O = typename F::Options;
  using T = typename F::Type;
  const auto member = f.member;
  const std::string name = f.name;
  if constexpr (std::is_same_v<T, MeasurementFrame>) {
    c.def_property(
        f.name, [member](const O& o) { return std::string(app::name_of(o.*member)); },
        [member, name](O& o, const std::string& v) { o.*member = value_or_raise([&] { return app::frame_from_text(v, name.c_str()); }); },
        f.help);
  } else if constexpr (std::is_same_v<T, app::LengthUnit>) {
    c.def_property(
        f.name, [member](const O& o) { return std::string(app::name_of(o.*member)); },
        [member, name](O& o, const std::string& v) { o.*member = value_or_raise([&] { return app::length_unit_from_text(v, name.c_str()); }); },
        f.help);
  } else if constexpr (std::is_same_v<T, std::optional<app::InstrumentModel>>) {
    c.def_property(
        f.name,
        [member](const O& o) -> py::object {
          if (!(o.*member)) return py::none();
          return py::make_tuple((o.*member)->a_um, (o.*member)->b_um_per_m);
        },
        [member](O& o, const std::optional<Eigen::Vector2d>& v) {
          o.*member = v ? std::optional<app::InstrumentModel>(app::InstrumentModel{(*v)[0], (*v)[1]}) : std::nullopt;
        },
        f.help);
  } else {
    c.def_readwrite(f.name, f.member, f.help);
  }
}

/// `O` as the Python class `name`: its fields (app/option_fields.hpp), and `_fields`, their names
/// and command-line flags in order (what the package's keyword arguments map to).
template <class O>
py::class_<O> bind_options_class(py::module_& m, const char* name) {
  py::class_<O> c(m, name);
  c.def(py::init<>());
  py::list fields;
  app::for_each_field<O>([&](const auto& f) {
    bind_python_field(c, f);
    fields.append(py::make_tuple(f.name, f.flag));
  });
  if constexpr (requires(O o) { o.cancel; }) {
    // A tricept.Cancel (kept alive with the options) or None.
    c.def_property(
        "cancel", [](const O& o) { return o.cancel != nullptr; },
        py::cpp_function([](O& o, CancelToken* t) { o.cancel = t ? &t->flag : nullptr; }, py::keep_alive<1, 2>()),
        "a tricept.Cancel that stops the analysis when set (tricept.Cancelled)");
    fields.append(py::make_tuple("cancel", ""));
  }
  c.attr("_fields") = fields;
  return c;
}

/// `_set_table(names, values)` of calibrate's and validate's options: the measurements as a table
/// of numbers (rows of `values`, columns named as a measurement file's), instead of files.
template <class O>
void bind_measurement_table(py::class_<O>& c) {
  c.def("_set_table", [](O& o, const std::vector<std::string>& names,
                         const py::array_t<double, py::array::c_style | py::array::forcecast>& values) {
    if (values.ndim() != 2 || values.shape(1) != static_cast<py::ssize_t>(names.size()))
      throw py::value_error("measurements: expected a table of " + std::to_string(names.size()) + " columns");
    app::CsvTable t;
    t.source = "arrays";
    t.set_header(names);
    // Each row named by its index in the arrays (numpy's, from 0): "arrays:2: column x: ...".
    for (py::ssize_t r = 0; r < values.shape(0); ++r) t.add_numbers(values.data(r, 0), static_cast<int>(r));
    o.table = std::move(t);
  });
}

/// The analyses' options (app/analyses.hpp): each class from its field list; the package sets
/// them from its keyword arguments. The point of point, mc and budget is the command line's
/// positional X Y Z, not a field.
void bind_options(py::module_& m) {
  using namespace tricept::app;
  bind_options_class<PointOptions>(m, "PointOptions").def_readwrite("point", &PointOptions::point);
  bind_options_class<SweepAnalysisOptions>(m, "SweepOptions");
  bind_options_class<CubeOptions>(m, "CubeOptions");
  bind_options_class<McOptions>(m, "McOptions").def_readwrite("point", &McOptions::point);
  bind_options_class<BudgetOptions>(m, "BudgetOptions").def_readwrite("point", &BudgetOptions::point);
  bind_options_class<StiffnessOptions>(m, "StiffnessOptions").def_readwrite("point", &StiffnessOptions::point);
  bind_options_class<CertifyAnalysisOptions>(m, "CertifyOptions");
  bind_options_class<TrackerOptions>(m, "TrackerOptions");
  auto calibrate = bind_options_class<CalibrateOptions>(m, "CalibrateOptions");
  bind_measurement_table(calibrate);
  auto validate = bind_options_class<ValidateOptions>(m, "ValidateOptions");
  bind_measurement_table(validate);
  bind_options_class<PlanAnalysisOptions>(m, "PlanOptions");
  bind_options_class<Iso9283Options>(m, "Iso9283Options");
  bind_options_class<Iso230Options>(m, "Iso230Options");
  bind_options_class<Iso230_4Options>(m, "Iso230_4Options");
  bind_options_class<ReportOptions>(m, "ReportOptions");
  bind_options_class<DesignOptions>(m, "DesignOptions");
  bind_options_class<CompensateOptions>(m, "CompensateOptions");
  bind_options_class<MapsOptions>(m, "MapsOptions");
  bind_options_class<SimulateOptions>(m, "SimulateOptions");
  bind_options_class<HistoryOptions>(m, "HistoryOptions");
  bind_options_class<PathOptions>(m, "PathOptions");
}

}  // namespace
}  // namespace tricept::python

PYBIND11_MODULE(_tricept, m) {
  using namespace tricept;
  using namespace tricept::python;
  m.doc() = "tricept's C++ core (use the package `tricept`, which wraps it)";
  m.attr("__version__") = kVersion;
  // The batch kernels' cap: a misspelt value would silently be no cap.
  if (const std::string isa = detail::batch_isa_environment_error(); !isa.empty()) throw py::import_error(isa);
  m.attr("batch_architecture") = batch_architecture();
  g_main_thread = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
  static py::exception<app::KinematicsError> kinematics_error(m, "KinematicsError", PyExc_RuntimeError);
  static py::exception<app::Interrupted> cancelled(m, "Cancelled", PyExc_RuntimeError);
  g_cancelled = cancelled.ptr();
  py::class_<CancelToken>(m, "Cancel", "A cancellation token: give it to an analysis (cancel=token); set() stops that analysis soon after "
                                       "(tricept.Cancelled), from any thread.")
      .def(py::init<>())
      .def("set", [](CancelToken& t) { t.flag.store(true); }, "stop the analyses that hold this token")
      .def("clear", [](CancelToken& t) { t.flag.store(false); }, "make the token usable again")
      .def_property_readonly("is_set", [](const CancelToken& t) { return t.flag.load(); });
  g_kinematics_error = kinematics_error.ptr();
  py::list statuses;
  for (int s = 0; s <= static_cast<int>(Status::joint_limit); ++s) statuses.append(std::string(to_string(static_cast<Status>(s))));
  m.attr("status_names") = statuses;

  py::class_<Machine>(m, "Machine")
      .def_static("paper", [] { return load([] { return app::paper_config(); }); })
      .def_static("from_yaml", [](const std::string& path) { return load([&] { return app::load_config_file(path); }); })
      .def_static("from_text", [](const std::string& text, const std::string& source) {
        return load([&] { return app::parse_config(text, source); });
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
      .def_property_readonly("input_model", [](const Machine& x) { return app::input_model_description(*x.config); })
      .def_property_readonly("cube", [](const Machine& x) -> py::object {
        if (!x.config->cube) return py::none();
        return py::make_tuple(vector_of(x.config->cube->center), x.config->cube->side);
      })
      .def("_ik", &ik, py::arg("Q"), py::arg("threads"))
      .def("_fk", &fk, py::arg("rods"), py::arg("threads"))
      .def("_stiffness", &stiffness, py::arg("Q"), py::arg("threads"))
      .def("_stiffness_analysis", [](const Machine& x, const app::StiffnessOptions& o) { return analysis(o, [&](const auto& p) { return app::stiffness(*x.config, p); }); })
      .def("_uncertainty", &uncertainty, py::arg("Q"), py::arg("route"), py::arg("sensitivity"), py::arg("check_condition"),
           py::arg("k"), py::arg("threads"))
      .def("_covariance", &covariance, py::arg("Q"), py::arg("route"), py::arg("check_condition"), py::arg("threads"),
           py::arg("out"))
      .def("_point", [](const Machine& x, const app::PointOptions& o) { return analysis(o, [&](const auto& p) { return app::point(*x.config, p); }); })
      .def("_sweep", [](const Machine& x, const app::SweepAnalysisOptions& o) { return analysis(o, [&](const auto& p) { return app::sweep(*x.config, p); }); })
      .def("_cube", [](const Machine& x, const app::CubeOptions& o) { return analysis(o, [&](const auto& p) { return app::cube(*x.config, p); }); })
      .def("_mc", [](const Machine& x, const app::McOptions& o) { return analysis(o, [&](const auto& p) { return app::mc(*x.config, p); }); })
      .def("_budget", [](const Machine& x, const app::BudgetOptions& o) { return analysis(o, [&](const auto& p) { return app::budget(*x.config, p); }); })
      .def("_certify", [](const Machine& x, const app::CertifyAnalysisOptions& o) { return analysis(o, [&](const auto& p) { return app::certify(*x.config, p); }); })
      .def("_calibrate", [](const Machine& x, const app::CalibrateOptions& o) { return analysis(o, [&](const auto& p) { return app::calibrate(*x.config, p); }); })
      .def("_plan", [](const Machine& x, const app::PlanAnalysisOptions& o) { return analysis(o, [&](const auto& p) { return app::plan(*x.config, p); }); })
      .def("_iso9283", [](const Machine& x, const app::Iso9283Options& o) { return analysis(o, [&](const auto& p) { return app::iso9283(*x.config, p); }); })
      .def("_iso230_2", [](const Machine& x, const app::Iso230Options& o) { return analysis(o, [&](const auto& p) { return app::iso230_2(*x.config, p); }); })
      .def("_iso230_4", [](const Machine& x, const app::Iso230_4Options& o) { return analysis(o, [&](const auto& p) { return app::iso230_4(*x.config, p); }); })
      .def("_maps", [](const Machine& x, const app::MapsOptions& o) { return analysis(o, [&](const auto& p) { return app::maps(*x.config, p); }); })
      .def("_simulate",
           [](const Machine& x, const app::SimulateOptions& o) {
             // Its CSV: the result's text when `out` is empty (the command line's stdout).
             const app::Result r = call_released([&] { return app::simulate(*x.config, o); });
             return py::make_tuple(r.exit_code, r.text, r.warnings);
           })
      .def("_path",
           [](const Machine& x, const app::PathOptions& o) {
             // The rows (CSV text) gathered here when `out` is empty, as the command line streams them to stdout.
             std::string rows;
             app::PathOptions p = o;
             p.json = true;
             std::atomic<bool> own{false};
             std::atomic<bool>* token = attach_token(p, own);
             const app::Result r = call_released(
                 [&] { return app::path(*x.config, p, [&rows](const std::string& text) { rows += text; }); }, true, token);
             return py::make_tuple(r.exit_code, to_python(r.document), r.warnings, py::bytes(rows));
           })
      .def("_report", [](const Machine& x, app::ReportOptions o) {
        o.invocation = "Python: tricept.Machine(" + x.config->source + ").report(out=" + o.out + ")";
        std::atomic<bool> own{false};
        std::atomic<bool>* token = attach_token(o, own);
        app::Result r = call_released([&] { return app::report(*x.config, o); }, true, token);
        return py::make_tuple(r.exit_code, py::none(), r.warnings);
      });
  m.def("_design", [](const app::DesignOptions& o) { return analysis(o, [](const auto& p) { return app::design(p); }); });
  m.def("_compensate", [](const app::CompensateOptions& o) { return analysis(o, [](const auto& p) { return app::compensate(p); }); });
  m.def("_validate", [](const app::ValidateOptions& o) { return analysis(o, [](const auto& p) { return app::validate(p); }); });
  // history's subcommand by name (tricept.History's methods).
  m.def("_history", [](app::HistoryOptions o, const std::string& action) {
    static const std::vector<std::pair<std::string, app::HistoryAction>> actions = {
        {"add", app::HistoryAction::add}, {"list", app::HistoryAction::list}, {"show", app::HistoryAction::show},
        {"remove", app::HistoryAction::remove}, {"export", app::HistoryAction::export_records}, {"trend", app::HistoryAction::trend}};
    for (const auto& [name, a] : actions)
      if (name == action) o.action = a;
    o.format = "json";
    return analysis(o, [](const auto& p) { return app::history(p); });
  });

  tricept::python::bind_options(m);
}
