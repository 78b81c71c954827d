#include "design/eval.hpp"
#include "io/csv.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/output.hpp"
#include "io/sha256.hpp"
#include "io/text.hpp"
#include "tricept/stiffness/extremum.hpp"
#include "tricept/stiffness/loads.hpp"
#include "tricept/support/parallel.hpp"

namespace tricept::app {
namespace {

constexpr double kPenalty = 1e9;
const char* const kStatuses[] = {"ok", "out_of_stroke", "unreachable", "singular", "ill_conditioned",
                                 "invalid_config", "invalid_input", "not_converged", "cancelled", "behind_base", "joint_limit"};
constexpr int kStatusCount = sizeof kStatuses / sizeof kStatuses[0];

int status_index(const std::string& s) {
  for (int i = 0; i < kStatusCount; ++i)
    if (s == kStatuses[i]) return i;
  return -1;
}

bool parse_num(const std::string& s, double& v) { return read_number(s, v) == NumberStatus::ok; }

/// A record's numbers in one order, shared by the checkpoint's columns (after the status) and the
/// MPI messages (after the id and status): violation, the largest cube (side, centre), the
/// margin, sqrt_lambda_max and where, u_z and where, stroke, tolerance cost, the smallest
/// stiffness and where, and the two timings.
constexpr std::size_t kMetricValues = 22;
constexpr std::size_t kTimingValues = 2;

std::array<double, kMetricValues> metric_values(const DesignRecord& r) {
  const DesignMetrics& m = r.metrics;
  return {r.violation, m.largest.side, m.largest.center[0], m.largest.center[1], m.largest.center[2], m.margin,
          m.largest_sd, m.largest_sd_at[0], m.largest_sd_at[1], m.largest_sd_at[2], m.u_z, m.u_z_at[0],
          m.u_z_at[1], m.u_z_at[2], m.stroke, r.cost, r.min_stiffness, r.min_stiffness_at[0], r.min_stiffness_at[1],
          r.min_stiffness_at[2], m.cube_seconds, m.accuracy_seconds};
}

void set_metric_values(DesignRecord& r, const double* v) {
  DesignMetrics& m = r.metrics;
  r.violation = v[0];
  m.largest.side = v[1];
  m.largest.center = Eigen::Vector3d(v[2], v[3], v[4]);
  m.margin = v[5];
  m.largest_sd = v[6];
  m.largest_sd_at = Eigen::Vector3d(v[7], v[8], v[9]);
  m.u_z = v[10];
  m.u_z_at = Eigen::Vector3d(v[11], v[12], v[13]);
  m.stroke = v[14];
  r.cost = v[15];
  r.min_stiffness = v[16];
  r.min_stiffness_at = Eigen::Vector3d(v[17], v[18], v[19]);
  m.cube_seconds = v[20];
  m.accuracy_seconds = v[21];
  m.judged_accuracy = r.status == "ok";
}

/// The design's model for the metrics: the paper's closed form when its five inputs on the
/// paper's joint angles, else the autodiff route (as `sweep_model`).
DesignModel design_model(const Config& c) {
  DesignModel m;
  m.model = c.model;
  const std::optional<CircularDesign> d = closed_form_design(c);
  m.closed_form = d.has_value();
  if (d) m.design = *d;
  return m;
}

}  // namespace

DesignRecord evaluate_design(const DesignSpec& spec, long id, const std::vector<double>& x) {
  DesignRecord r;
  r.id = id;
  r.x = x;
  Config config;
  try {
    config = design_config(spec, x, format("design %ld", id));
  } catch (const ConfigError&) {
    r.status = "invalid_config";
    r.violation = 1e6;
    return r;
  }
  r.cost = tolerance_cost(spec, config) + grade_cost(spec, x);
  DesignMetricOptions o;
  o.cube = spec.required_cube;
  o.grid = spec.grid;
  o.inscribed.min_margin_mm = spec.min_stroke_margin;
  bool needs_side = spec.min_side.has_value();
  for (Objective ob : spec.objectives) needs_side = needs_side || ob == Objective::side;
  o.largest_cube = needs_side || !spec.required_cube;
  if (spec.min_side) o.abandon_below_side_mm = *spec.min_side;
  r.metrics = design_metrics(design_model(config), o);
  const DesignMetrics& m = r.metrics;
  r.status = std::string(to_string(m.status));
  if (m.status == Status::ok && spec.needs_stiffness()) {
    // The smallest translational stiffness over the judged cube (tricept/stiffness/extremum.hpp,
    // as stiffness --cube finds it, on the spec's grid); a pose without a usable stiffness is
    // the design's status.
    const StiffnessSearch k = minimise_stiffness_over_box(
        config.model.geometry, config.stiffness->springs, m.judged.lower(), m.judged.upper(), spec.grid, 1,
        [](const PoseStiffness& p) { return translational_stiffness(p.compliance).min(); });
    if (k.status != Status::ok) {
      r.metrics.status = k.status;
      r.status = std::string(to_string(k.status));
    } else {
      r.min_stiffness = 1e-3 * k.value;  // N/um
      r.min_stiffness_at = k.at;
    }
  }
  if (m.status == Status::ok) {
    double v = 0.0;
    if (spec.min_side) v += std::max(0.0, (*spec.min_side - m.largest.side) / *spec.min_side);
    if (spec.max_sqrt_lambda_max) v += std::max(0.0, (m.largest_sd - *spec.max_sqrt_lambda_max) / *spec.max_sqrt_lambda_max);
    if (spec.max_u_z) v += std::max(0.0, (m.u_z - *spec.max_u_z) / *spec.max_u_z);
    if (spec.min_stiffness) v += std::max(0.0, (*spec.min_stiffness - r.min_stiffness) / *spec.min_stiffness);
    r.violation = v;
  } else if (m.status == Status::out_of_stroke) {
    // The required cube leaves the stroke (by how much, relative to its side), or the largest
    // cube is below min_side (by how much, relative to it).
    if (spec.required_cube && m.margin < spec.min_stroke_margin)
      r.violation = 1.0 + (spec.min_stroke_margin - m.margin) / spec.required_cube->side;
    else if (spec.min_side)
      r.violation = 1.0 + (*spec.min_side - m.largest.side) / *spec.min_side;
    else
      r.violation = 2.0;
  } else if (m.status == Status::joint_limit) {
    // The required cube leaves a joint limit: by how much [rad] (a degree adds 0.017).
    r.violation = 1.0 + std::max(0.0, -m.joint_margin);
  } else {
    r.violation = 1e3;  // no usable pose somewhere: the worst kind of infeasible but a bad config
  }
  return r;
}

double objective_value(const DesignRecord& r, Objective o) {
  switch (o) {
    case Objective::side: return r.metrics.largest.side;
    case Objective::sqrt_lambda_max: return r.metrics.largest_sd;
    case Objective::u_z: return r.metrics.u_z;
    case Objective::stroke: return r.metrics.stroke;
    case Objective::tolerance_cost: return r.cost;
    case Objective::cost: return r.cost + r.geometry_cost;
    case Objective::min_stiffness: return r.min_stiffness;
  }
  return 0.0;
}

std::vector<double> fitness(const DesignSpec& spec, const DesignRecord& r) {
  std::vector<double> f;
  for (Objective o : spec.objectives) {
    if (!r.feasible())
      f.push_back(kPenalty + r.violation);
    else
      f.push_back(objective_maximised(o) ? -objective_value(r, o) : objective_value(r, o));
  }
  return f;
}

std::string violated_constraints(const DesignSpec& spec, const DesignRecord& r) {
  if (r.feasible()) return "";
  const DesignMetrics& m = r.metrics;
  if (r.status == "invalid_config") return "invalid_config";
  if (r.status == "joint_limit") return "joint_limits";
  if (r.status == "out_of_stroke")
    return spec.required_cube && m.margin < spec.min_stroke_margin ? (spec.min_stroke_margin > 0.0 ? "min_stroke_margin" : "cube_in_stroke")
                                                                   : "min_side";
  if (r.status != "ok") return "pose";
  std::string out;
  const auto add = [&out](const char* name) { out += (out.empty() ? "" : "+") + std::string(name); };
  if (spec.min_side && m.largest.side < *spec.min_side) add("min_side");
  if (spec.max_sqrt_lambda_max && m.largest_sd > *spec.max_sqrt_lambda_max) add("max_sqrt_lambda_max");
  if (spec.max_u_z && m.u_z > *spec.max_u_z) add("max_u_z");
  if (spec.min_stiffness && r.min_stiffness < *spec.min_stiffness) add("min_stiffness");
  return out.empty() ? "violation" : out;
}

std::string checkpoint_magic(const DesignSpec& spec) {
  return "# tricept-unc design checkpoint v3 spec-sha256=" +
         sha256_hex(spec.text + "\n# base config\n" + spec.base_text + "\n# seed " + std::to_string(spec.seed));
}

std::string csv_header(const DesignSpec& spec, bool timings) {
  std::string h = "id,origin";
  for (const DesignParameter& p : spec.parameters) h += "," + p.path;
  h += ",status,constraint,violation,side,center_x,center_y,center_z,margin,sqrt_lambda_max,sqrt_lambda_max_x,sqrt_lambda_max_y,"
       "sqrt_lambda_max_z,u_z,u_z_x,u_z_y,u_z_z,stroke,tolerance_cost,min_stiffness,min_stiffness_x,min_stiffness_y,min_stiffness_z";
  if (timings) h += ",cube_seconds,accuracy_seconds";
  return h;
}

std::string csv_row(const DesignSpec& spec, const DesignRecord& r, bool timings) {
  std::string s = std::to_string(r.id);
  // Appended cell by cell (GCC 12 warns falsely on "," + std::string chains: -Wstringop-overflow).
  const auto cell = [&s](const std::string& v) {
    s.push_back(',');
    s.append(v);
  };
  cell(r.origin);
  for (double v : r.x) cell(exact_number(v));
  cell(r.status);
  cell(violated_constraints(spec, r));
  const auto values = metric_values(r);
  for (std::size_t k = 0; k < kMetricValues - (timings ? 0 : kTimingValues); ++k) cell(exact_number(values[k]));
  return s;
}

std::size_t record_doubles(std::size_t parameters) { return 2 + kMetricValues + parameters; }

std::vector<double> record_to_doubles(const DesignRecord& r) {
  std::vector<double> v = {static_cast<double>(r.id), static_cast<double>(status_index(r.status))};
  const auto values = metric_values(r);
  v.insert(v.end(), values.begin(), values.end());
  v.insert(v.end(), r.x.begin(), r.x.end());
  return v;
}

DesignRecord record_from_doubles(const double* v, std::size_t parameters) {
  DesignRecord r;
  r.id = static_cast<long>(v[0]);
  const int s = static_cast<int>(v[1]);
  r.status = s >= 0 && s < kStatusCount ? kStatuses[s] : "invalid_input";
  set_metric_values(r, v + 2);
  r.x.assign(v + 2 + kMetricValues, v + 2 + kMetricValues + parameters);
  return r;
}

DesignEvaluator::DesignEvaluator(const DesignSpec& spec, std::string path, bool resume, int threads, Remote remote)
    : spec_(spec), path_(std::move(path)), threads_(threads), remote_(std::move(remote)) {
  const std::string magic = checkpoint_magic(spec), header = csv_header(spec, true);
  struct stat st {};
  const bool exists = ::stat(path_.c_str(), &st) == 0;
  if (exists && !resume)
    throw UsageError(format("design: %s exists (a run's checkpoint): --resume continues it; or remove it, or choose another --out",
                            path_.c_str()));
  if (exists) {
    std::ifstream f(path_, std::ios::binary);
    if (!f) throw UsageError(format("design: %s: cannot read the checkpoint", path_.c_str()));
    std::ostringstream ss;
    ss << f.rdbuf();
    const std::string text = ss.str();
    // Only complete lines count: a line cut by a kill (no newline yet) is dropped below.
    const std::size_t complete = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
    std::istringstream lines(text.substr(0, complete));
    std::string line;
    long lineno = 0;
    const auto refuse = [&](const std::string& why) {
      throw UsageError(format("design: %s:%ld: %s; the checkpoint was not changed", path_.c_str(), lineno, why.c_str()));
    };
    if (!std::getline(lines, line) || (++lineno, line.rfind("# tricept-unc design checkpoint", 0) != 0))
      refuse("not a checkpoint of tricept-unc design");
    if (line.rfind("# tricept-unc design checkpoint v1 ", 0) == 0)
      refuse("a checkpoint of an earlier tricept-unc (format v1, before the constraint column): start a new run in another --out");
    if (line != magic) refuse("the checkpoint belongs to another spec or base config (its SHA-256 differs)");
    if (!std::getline(lines, line) || (++lineno, line != header)) refuse("the column names are not this spec's");
    const std::size_t np = spec.parameters.size();
    while (std::getline(lines, line)) {
      ++lineno;
      std::vector<std::string_view> views;
      split_csv(line, views);
      const std::vector<std::string> cells(views.begin(), views.end());
      const std::size_t want = 4 + np + kMetricValues;
      if (cells.size() != want) refuse(format("corrupt row: %zu fields, expected %zu", cells.size(), want));
      DesignRecord r;
      double v = 0.0;
      if (!parse_num(cells[0], v) || v < 0 || v != std::floor(v)) refuse("corrupt row: bad id '" + cells[0] + "'");
      r.id = static_cast<long>(v);
      r.origin = cells[1];
      std::vector<double> vals;
      for (std::size_t k = 2; k < cells.size(); ++k) {
        if (k == 2 + np || k == 3 + np) continue;  // the status and the constraint (derived from the numbers)
        double d = 0.0;
        if (!parse_num(cells[k], d)) refuse(format("corrupt row: field %zu is not a number: '%s'", k + 1, cells[k].c_str()));
        vals.push_back(d);
      }
      r.x.assign(vals.begin(), vals.begin() + static_cast<std::ptrdiff_t>(np));
      r.status = cells[2 + np];
      if (status_index(r.status) < 0) refuse("corrupt row: unknown status '" + r.status + "'");
      set_metric_values(r, vals.data() + np);
      if (!checkpoint_.emplace(r.id, std::move(r)).second) refuse("corrupt checkpoint: a design id twice");
    }
    if (complete != text.size() && ::truncate(path_.c_str(), static_cast<off_t>(complete)) != 0)
      throw UsageError(format("design: %s: cannot drop its unfinished last line: %s", path_.c_str(), std::strerror(errno)));
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  } else {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ >= 0) {
      const std::string head = magic + "\n" + header + "\n";
      if (::write(fd_, head.data(), head.size()) != static_cast<ssize_t>(head.size())) {
        const int e = errno;
        ::close(fd_);
        ::unlink(path_.c_str());
        throw OutputError(format("design: %s: cannot write: %s", path_.c_str(), std::strerror(e)));
      }
    }
  }
  if (fd_ < 0) throw UsageError(format("design: %s: cannot open for writing: %s", path_.c_str(), std::strerror(errno)));
}

DesignEvaluator::~DesignEvaluator() {
  if (fd_ >= 0) ::close(fd_);
}

void DesignEvaluator::append(const DesignRecord& r) {
  const std::string line = csv_row(spec_, r, true) + "\n";
  // One write of the whole line (O_APPEND): a kill leaves whole lines, and at most a cut last
  // line that --resume drops.
  // On a failed write (disk full) the part written is cut off again: the checkpoint keeps whole
  // lines only.
  const off_t before = ::lseek(fd_, 0, SEEK_END);
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t w = ::write(fd_, line.data() + done, line.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int e = w == 0 ? EIO : errno;
      if (before >= 0 && done > 0 && ::ftruncate(fd_, before) != 0) {
        // nothing more to do: --resume drops a cut last line
      }
      throw OutputError(format("design: %s: write failed: %s", path_.c_str(), std::strerror(e)));
    }
    done += static_cast<std::size_t>(w);
  }
}

std::vector<DesignRecord> DesignEvaluator::evaluate(const std::vector<std::vector<double>>& xs, const std::string& origin) {
  std::vector<DesignRecord> out(xs.size());
  std::vector<std::pair<long, std::vector<double>>> todo;
  std::vector<std::size_t> slot;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const long id = next_id_++;
    const auto it = checkpoint_.find(id);
    if (it != checkpoint_.end()) {
      if (it->second.x != xs[k])
        throw UsageError(format("design: %s: design %ld of the checkpoint has other parameter values than this run's "
                                "(another seed or search settings?); the checkpoint was not changed",
                                path_.c_str(), id));
      out[k] = it->second;
      out[k].origin = origin;
      ++reused_;
    } else {
      todo.emplace_back(id, xs[k]);
      slot.push_back(k);
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  long finished = 0;
  const long total = static_cast<long>(todo.size());
  std::map<long, std::size_t> where;
  for (std::size_t t = 0; t < todo.size(); ++t) where[todo[t].first] = slot[t];
  const auto done = [&](DesignRecord&& r) {
    const std::lock_guard<std::mutex> lock(mutex_);
    r.origin = origin;
    append(r);
    const std::size_t k = where.at(r.id);
    out[k] = std::move(r);
    ++computed_;
    ++finished;
    if (progress) progress(finished, total);
  };
  if (remote_) {
    remote_(todo, done);
  } else {
    parallel_for(static_cast<int>(todo.size()), threads_,
                 [&](int t) { done(evaluate_design(spec_, todo[static_cast<std::size_t>(t)].first, todo[static_cast<std::size_t>(t)].second)); },
                 cancel_flag(cancel));
  }
  compute_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  throw_if_cancelled(cancel);
  if (finished != total) throw std::runtime_error("design: a batch ended with designs missing");
  for (DesignRecord& r : out) {
    r.geometry_cost = geometry_cost(spec_, r.x);  // from x, wherever the record came from (thread, rank, checkpoint)
    records_[r.id] = r;
  }
  return out;
}

}  // namespace tricept::app
