#include "design/spec.hpp"
#include "io/yaml_checks.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "io/output.hpp"
#include "io/text.hpp"
#include "tricept/model/geometry.hpp"

namespace tricept::app {
namespace {

constexpr std::size_t kMaxSpecBytes = 1 << 20;
constexpr std::size_t kMaxParameters = 32;

/// Splits "a.b.c" at the dots.
std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : path) {
    if (ch == '.') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

/// The index that `segment` names in a sequence `seq`: a number, min/max (2 elements), x/y/z (3
/// elements), or the `name` of a map element; -1 when none.
long sequence_index(const YAML::Node& seq, const std::string& segment) {
  const std::size_t size = seq.size();
  long k = -1;
  if (!segment.empty() && segment.find_first_not_of("0123456789") == std::string::npos && segment.size() < 6)
    k = std::stol(segment);
  else if (size == 2 && (segment == "min" || segment == "max"))
    k = segment == "min" ? 0 : 1;
  else if (size == 3 && (segment == "x" || segment == "y" || segment == "z"))
    k = segment[0] - 'x';
  else
    for (std::size_t i = 0; i < size; ++i)
      // (A const lookup of a missing key gives an invalid node, on which IsScalar() throws: a list
      // of maps without names, such as correlations, was exit 1. Found by fuzz_design_spec.)
      if (const YAML::Node item = seq[i]; item.IsMap())
        if (const YAML::Node name = item["name"]; name.IsDefined() && name.IsScalar() && name.Scalar() == segment)
          k = static_cast<long>(i);
  return k >= 0 && static_cast<std::size_t>(k) < size ? k : -1;
}

/// The node at `path` in `root` (a view into root's tree: assigning a value to it sets it), or
/// an undefined node and `why` when there is none or it is not a number.
YAML::Node locate(YAML::Node root, const std::string& path, std::string& why) {
  YAML::Node node;
  node.reset(root);
  const std::vector<std::string> segs = split_path(path);
  std::string walked;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const std::string& seg = segs[i];
    const YAML::Node& view = node;
    if (seg.empty()) {
      why = "empty path segment";
      return YAML::Node(YAML::NodeType::Undefined);
    }
    if (view.IsMap()) {
      walked += (walked.empty() ? "" : ".") + seg;
      if (!view[seg].IsDefined()) {
        why = "'" + walked + "' is not in the base config";
        return YAML::Node(YAML::NodeType::Undefined);
      }
      node.reset(node[seg]);
    } else if (view.IsSequence()) {
      // An input's name may hold dots (base.A.radial): the longest run of segments that names
      // an element first.
      long k = -1;
      std::size_t used = 0;
      for (std::size_t j = segs.size(); j > i && k < 0; --j) {
        std::string joined;
        for (std::size_t t = i; t < j; ++t) joined += (t > i ? "." : "") + segs[t];
        k = sequence_index(view, joined);
        used = j - i;
      }
      if (k < 0) {
        why = "'" + walked + (walked.empty() ? "" : ".") + seg + "': no such element (an index, min/max, x/y/z, or an input's name)";
        return YAML::Node(YAML::NodeType::Undefined);
      }
      for (std::size_t t = i; t < i + used; ++t) walked += (walked.empty() ? "" : ".") + segs[t];
      i += used - 1;
      node.reset(node[static_cast<std::size_t>(k)]);
    } else {
      why = "'" + walked + "' is a value, not a map or list";
      return YAML::Node(YAML::NodeType::Undefined);
    }
  }
  const YAML::Node& view = node;
  double v = 0.0;
  if (!view.IsScalar()) {
    why = "not a number in the base config (a " + std::string(view.IsMap() ? "map" : "list") + ")";
    return YAML::Node(YAML::NodeType::Undefined);
  }
  const std::string& s = view.Scalar();
  if (read_number(s, v) != NumberStatus::ok) {
    why = "not a number in the base config ('" + s + "')";
    return YAML::Node(YAML::NodeType::Undefined);
  }
  return node;
}

/// The virtual parameter `machine.stroke`: rod_length max = min + stroke.
bool is_stroke(const std::string& path) { return path == "machine.stroke"; }

double base_value(const YAML::Node& root, const std::string& path, std::string& why) {
  if (is_stroke(path)) {
    const YAML::Node m = root["machine"];
    const YAML::Node rl = m.IsDefined() ? m["rod_length"] : m;
    if (!rl.IsDefined() || !rl.IsSequence() || rl.size() != 2) {
      why = "machine.stroke needs machine.rod_length [min, max] in the base config";
      return 0.0;
    }
    return rl[1].as<double>() - rl[0].as<double>();
  }
  const YAML::Node n = locate(YAML::Clone(root), path, why);
  return n.IsDefined() ? n.as<double>() : 0.0;
}

/// The standard uncertainty of each input [its unit]: the diagonal of U_x.
std::vector<double> input_u(const Config& c) {
  std::vector<double> u;
  for (int i = 0; i < c.model.size(); ++i) u.push_back(std::sqrt(std::max(c.model.U_x(i, i), 0.0)));
  return u;
}

/// `base`: the config the designs vary (a file relative to the spec, or `paper`), read and parsed.
void read_base(const Reader& in, const YAML::Node& root, const std::string& folder, DesignSpec& spec) {
  const YAML::Node base = root["base"];
  if (!base.IsDefined() || !base.IsScalar()) in.fail(root, "base", "missing: a config file (relative to the spec) or 'paper'");
  if (base.Scalar() == "paper") {
    spec.base_source = "<built-in: data/tricept-paper.yaml>";
    spec.base_text = std::string(paper_config_text());
  } else {
    std::filesystem::path p(base.Scalar());
    if (p.is_relative() && !folder.empty()) p = std::filesystem::path(folder) / p;
    // As a config file is read: a regular file of at most 1 MiB (not /dev/zero, read forever).
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec)) in.fail(base, "base", "cannot read '" + p.string() + "': not a regular file");
    if (std::filesystem::file_size(p, ec) > kMaxConfigBytes)
      in.fail(base, "base", "'" + p.string() + "' is larger than " + std::to_string(kMaxConfigBytes) + " bytes");
    std::ifstream f(p, std::ios::binary);
    if (!f) in.fail(base, "base", "cannot read '" + p.string() + "'");
    std::ostringstream ss;
    ss << f.rdbuf();
    spec.base_source = p.string();
    spec.base_text = ss.str();
  }
  spec.base = parse_config(spec.base_text, spec.base_source);
  spec.base_u = input_u(spec.base);
}

/// `parameters`: each varied path of the base config and its range; the base design's point when
/// it lies within every range.
void read_parameters(const Reader& in, const YAML::Node& root, DesignSpec& spec) {
  const YAML::Node base_root = YAML::Load(spec.base_text);
  const YAML::Node params = root["parameters"];
  if (!params.IsDefined() || !params.IsMap() || params.size() == 0)
    in.fail(params.IsDefined() ? params : root, "parameters", "missing or empty: a map of 'path: [lower, upper]'");
  if (params.size() > kMaxParameters) in.fail(params, "parameters", format("at most %zu parameters", kMaxParameters));
  std::set<std::string> seen;
  bool in_range = true;
  std::vector<double> base_point;
  for (const auto& kv : params) {
    if (!kv.first.IsScalar()) in.fail(kv.first, "parameters", "a key must be a plain name");
    const std::string path = kv.first.Scalar();
    const std::string key = "parameters." + path;
    if (!seen.insert(path).second) in.fail(kv.first, key, "given twice");
    std::string why;
    const double b = base_value(base_root, path, why);
    if (!why.empty()) in.fail(kv.first, key, why);
    if (!kv.second.IsSequence() || kv.second.size() != 2) in.fail(kv.second, key, "wrong type: expected [lower, upper]");
    DesignParameter p;
    p.path = path;
    p.lower = in.number(kv.second[0], key + "[0]");
    p.upper = in.number(kv.second[1], key + "[1]");
    p.line = kv.first.Mark().line + 1;
    if (!(p.lower < p.upper)) in.fail(kv.second, key, format("empty range: lower %g must be below upper %g", p.lower, p.upper));
    in_range = in_range && b >= p.lower && b <= p.upper;
    base_point.push_back(b);
    spec.parameters.push_back(p);
  }
  if (in_range) spec.base_point = base_point;
}

/// A constraint's length [mm]: Lengths with a unit ("100 mm", "5 um") or bare in mm; an uncertainty limit bare
/// only below 0.1 (mm: 100 um and more is no plausible limit, and "5" meant 5 mm for a user
/// who thought in um).
double spec_length(const Reader& in, const YAML::Node& node, const std::string& key, bool uncertainty, bool may_be_zero) {
  double v = 0.0;
  const std::string text = node.IsScalar() ? node.Scalar() : std::string();
  const std::size_t space = text.find_last_of(" \t");
  const std::string unit = space == std::string::npos ? std::string() : text.substr(space + 1);
  if (!unit.empty() && (unit == "um" || unit == "mm" || unit == "µm")) {
    const std::string number = text.substr(0, text.find_first_of(" \t"));
    if (read_number(number, v) != NumberStatus::ok || !std::isfinite(v))
      in.fail(node, key, "expected a number and a unit (e.g. 5 um), got " + text);
    v *= unit == "mm" ? 1.0 : 1e-3;
  } else if (!unit.empty()) {
    in.fail(node, key, "unknown unit '" + unit + "' (um or mm)");
  } else {
    v = in.number(node, key);
    if (uncertainty && !(v < 0.1))
      in.fail(node, key, format("%g without a unit is ambiguous: write it with one (%g um, or %g mm)", v, v, v));
  }
  if (may_be_zero ? v < 0.0 : !(v > 0.0)) in.fail(node, key, may_be_zero ? "must not be negative, got " + text : "must be positive, got " + text);
  return v;
}

/// `constraints`: the cube a design must hold, and its limits.
void read_constraints(const Reader& in, const YAML::Node& root, DesignSpec& spec) {
  const YAML::Node cons = root["constraints"];
  if (cons.IsDefined() && !cons.IsNull()) {
    in.only_keys(cons, "constraints.", {"cube", "min_side", "max_sqrt_lambda_max", "max_u_z", "min_stroke_margin", "min_stiffness"});
    if (cons["min_stiffness"].IsDefined()) spec.min_stiffness = in.positive(cons["min_stiffness"], "constraints.min_stiffness");
    if (const YAML::Node c = cons["cube"]; c.IsDefined()) spec.required_cube = read_cube(in, c, "constraints.cube");
    if (cons["min_side"].IsDefined()) spec.min_side = spec_length(in, cons["min_side"], "constraints.min_side", false, false);
    if (cons["max_sqrt_lambda_max"].IsDefined())
      spec.max_sqrt_lambda_max = spec_length(in, cons["max_sqrt_lambda_max"], "constraints.max_sqrt_lambda_max", true, false);
    if (cons["max_u_z"].IsDefined()) spec.max_u_z = spec_length(in, cons["max_u_z"], "constraints.max_u_z", true, false);
    if (cons["min_stroke_margin"].IsDefined()) {
      spec.min_stroke_margin = spec_length(in, cons["min_stroke_margin"], "constraints.min_stroke_margin", false, true);
    }
  }
}

/// `objectives`: 2 or 3 of the objectives, each once.
void read_objectives(const Reader& in, const YAML::Node& root, DesignSpec& spec) {
  const YAML::Node objs = root["objectives"];
  if (!objs.IsDefined() || !objs.IsSequence() || objs.size() < 2 || objs.size() > 3)
    in.fail(objs.IsDefined() ? objs : root, "objectives",
            "expected a list of 2 or 3 of: side, sqrt_lambda_max, u_z, stroke, tolerance_cost, cost, min_stiffness");
  for (const auto& o : objs) {
    const std::string name = o.IsScalar() ? o.Scalar() : "";
    std::optional<Objective> ob;
    for (Objective c : {Objective::side, Objective::sqrt_lambda_max, Objective::u_z, Objective::stroke, Objective::tolerance_cost,
                        Objective::cost, Objective::min_stiffness})
      if (name == objective_name(c)) ob = c;
    if (!ob)
      in.fail(o, "objectives", "unknown objective '" + name + "' (expected side, sqrt_lambda_max, u_z, stroke, tolerance_cost, cost or min_stiffness)");
    for (Objective e : spec.objectives)
      if (e == *ob) in.fail(o, "objectives", "'" + name + "' given twice");
    spec.objectives.push_back(*ob);
  }
}

/// `costs`: per unit of a parameter (the objective `cost`), or a price by grade (a tolerance's).
void read_costs(const Reader& in, const YAML::Node& root, DesignSpec& spec) {
  if (const YAML::Node costs = root["costs"]; costs.IsDefined() && !costs.IsNull()) {
    if (!costs.IsMap()) in.fail(costs, "costs", "wrong type: expected a map of 'parameter: cost per unit'");
    bool per_unit = false, graded = false;
    for (const auto& kv : costs) {
      const std::string path = kv.first.IsScalar() ? kv.first.Scalar() : "";
      auto it = std::find_if(spec.parameters.begin(), spec.parameters.end(), [&](const DesignParameter& p) { return p.path == path; });
      if (it == spec.parameters.end()) in.fail(kv.first, "costs." + path, "not a parameter of this spec (a cost is per unit of a varied parameter)");
      const std::string key = "costs." + path;
      const bool tolerance = path.rfind("inputs", 0) == 0;
      if (kv.second.IsMap()) {
        // A price by grade: value -> price, interpolated; the grades cover the parameter's range.
        for (const auto& g : kv.second) {
          const double value = in.number(g.first, key + " (a grade's value)");
          const double price = in.non_negative(g.second, key + "." + g.first.Scalar());
          it->grades.emplace_back(value, price);
        }
        std::sort(it->grades.begin(), it->grades.end());
        if (it->grades.size() < 2) in.fail(kv.second, key, "a price by grade needs at least two grades ({value: price, ...})");
        for (std::size_t k = 1; k < it->grades.size(); ++k)
          if (it->grades[k].first == it->grades[k - 1].first) in.fail(kv.second, key, "a grade given twice");
        if (it->lower < it->grades.front().first || it->upper > it->grades.back().first)
          in.fail(kv.second, key, format("the grades %g .. %g must cover the parameter's range [%g, %g]: no price is extrapolated",
                                         it->grades.front().first, it->grades.back().first, it->lower, it->upper));
        graded = true;
      } else {
        it->cost_per_unit = in.non_negative(kv.second, key);
        if (tolerance && it->cost_per_unit > 0.0)
          in.fail(kv.second, key, "a cost per unit of a tolerance makes a tighter tolerance cheaper: give its price by grade "
                                  "({0.002: 40, 0.005: 10, 0.010: 4})");
        per_unit = true;
      }
    }
    const bool uses_cost = std::find(spec.objectives.begin(), spec.objectives.end(), Objective::cost) != spec.objectives.end();
    const bool uses_tolerance = std::find(spec.objectives.begin(), spec.objectives.end(), Objective::tolerance_cost) != spec.objectives.end();
    if (per_unit && !uses_cost)
      in.fail(costs, "costs", "given, but no objective uses them: list 'cost' (the tolerance cost plus these) in objectives");
    if (graded && !per_unit && !uses_cost && !uses_tolerance)
      in.fail(costs, "costs", "prices by grade given, but no objective uses them: list 'tolerance_cost' or 'cost' in objectives");
  }
}

/// `search` and `evaluation`: the screening, NSGA-II's settings and the grid.
void read_search(const Reader& in, const YAML::Node& root, DesignSpec& spec) {
  if (const YAML::Node s = root["search"]; s.IsDefined() && !s.IsNull()) {
    in.only_keys(s, "search.", {"screening", "sampling", "population", "generations", "seed"});
    if (s["screening"].IsDefined()) spec.screening = in.integer(s["screening"], "search.screening", 1, 1000000);
    if (s["sampling"].IsDefined()) {
      spec.sampling = s["sampling"].IsScalar() ? s["sampling"].Scalar() : "";
      if (spec.sampling != "sobol" && spec.sampling != "lhs") in.fail(s["sampling"], "search.sampling", "expected sobol or lhs");
    }
    if (s["population"].IsDefined()) {
      spec.population = static_cast<int>(in.integer(s["population"], "search.population", 8, 10000));
      if (spec.population % 4 != 0) in.fail(s["population"], "search.population", "must be a multiple of 4 (NSGA-II)");
    }
    if (s["generations"].IsDefined()) spec.generations = static_cast<int>(in.integer(s["generations"], "search.generations", 0, 100000));
    if (s["seed"].IsDefined()) spec.seed = static_cast<unsigned>(in.integer(s["seed"], "search.seed", 0, 4294967295L));
  }
  if (spec.generations > 0 && spec.screening + (spec.base_point ? 1 : 0) < spec.population)
    in.fail(root["search"].IsDefined() ? root["search"] : root, "search.screening",
            format("%ld screening designs cannot fill a population of %d (give at least as many)", spec.screening, spec.population));
  if (const YAML::Node e = root["evaluation"]; e.IsDefined() && !e.IsNull()) {
    in.only_keys(e, "evaluation.", {"grid"});
    if (e["grid"].IsDefined()) spec.grid = static_cast<int>(in.integer(e["grid"], "evaluation.grid", 2, 65));
  }
}

/// The base design checked at its own values, and the inputs a graded parameter sets: those whose
/// u moves when it goes from its lower to its upper value (the others at their range's middle).
void find_priced_inputs(DesignSpec& spec) {
  // The base design must itself make a valid config at its own values.
  if (spec.base_point) (void)design_config(spec, *spec.base_point, spec.base_source);
  spec.priced_inputs.assign(spec.base_u.size(), false);
  for (std::size_t p = 0; p < spec.parameters.size(); ++p) {
    if (spec.parameters[p].grades.empty()) continue;
    std::vector<double> x;
    for (const DesignParameter& q : spec.parameters) x.push_back(0.5 * (q.lower + q.upper));
    x[p] = spec.parameters[p].lower;
    const std::vector<double> a = input_u(design_config(spec, x, spec.source));
    x[p] = spec.parameters[p].upper;
    const std::vector<double> b = input_u(design_config(spec, x, spec.source));
    for (std::size_t i = 0; i < a.size() && i < b.size() && i < spec.priced_inputs.size(); ++i)
      if (a[i] != b[i]) spec.priced_inputs[i] = true;
  }
}

}  // namespace

const char* objective_name(Objective o) {
  switch (o) {
    case Objective::side: return "side";
    case Objective::sqrt_lambda_max: return "sqrt_lambda_max";
    case Objective::u_z: return "u_z";
    case Objective::stroke: return "stroke";
    case Objective::tolerance_cost: return "tolerance_cost";
    case Objective::cost: return "cost";
    case Objective::min_stiffness: return "min_stiffness";
  }
  return "?";
}
bool objective_maximised(Objective o) { return o == Objective::side || o == Objective::min_stiffness; }
const char* objective_unit(Objective o) {
  if (o == Objective::min_stiffness) return "N/um";
  return o == Objective::tolerance_cost || o == Objective::cost ? "1" : "mm";
}

bool DesignSpec::needs_stiffness() const {
  return min_stiffness.has_value() || std::find(objectives.begin(), objectives.end(), Objective::min_stiffness) != objectives.end();
}

DesignSpec parse_design_spec(std::string_view text, const std::string& source, const std::string& folder) {
  if (text.size() > kMaxSpecBytes) throw ConfigError(source + ": the spec is larger than 1 MiB");
  const Reader in(source);
  YAML::Node root;
  try {
    root = load_yaml(std::string(text), source);
  } catch (const YAML::Exception& e) {
    throw ConfigError(yaml_error_message(e.msg, e.mark.line + 1, std::string(text), source));
  }
  if (!root.IsMap()) in.fail(root, "(top level)", "a design spec is a map of keys (docs/design.md)");
  in.only_keys(root, "", {"base", "parameters", "costs", "constraints", "objectives", "search", "evaluation"});
  DesignSpec spec;
  spec.source = source;
  spec.text = std::string(text);

  read_base(in, root, folder, spec);
  read_parameters(in, root, spec);
  read_constraints(in, root, spec);
  read_objectives(in, root, spec);
  if (spec.needs_stiffness() && !spec.base.stiffness)
    in.fail(root["constraints"]["min_stiffness"].IsDefined() ? root["constraints"]["min_stiffness"] : root["objectives"], "min_stiffness",
            "needs the base config's springs: add a stiffness section to it (docs/config.md, \"Stiffness and loads\")");
  read_costs(in, root, spec);
  read_search(in, root, spec);
  find_priced_inputs(spec);
  return spec;
}

DesignSpec load_design_spec(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ConfigError(path + ": is a folder, not a design spec");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ConfigError(path + ": cannot read the design spec");
  std::ostringstream ss;
  ss << f.rdbuf();
  const std::string folder = std::filesystem::path(path).parent_path().string();
  return parse_design_spec(ss.str(), path, folder);
}

std::string design_config_text(const DesignSpec& spec, const std::vector<double>& x, const std::string& comment) {
  YAML::Node root = YAML::Load(spec.base_text);
  const DesignParameter* stroke = nullptr;
  double stroke_value = 0.0;
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
    const DesignParameter& p = spec.parameters[i];
    if (is_stroke(p.path)) {
      stroke = &p;
      stroke_value = x[i];
      continue;
    }
    std::string why;
    YAML::Node n = locate(root, p.path, why);
    if (!n.IsDefined()) throw ConfigError(spec.source + ":" + std::to_string(p.line) + ": parameters." + p.path + ": " + why);
    n = exact_number(x[i]);
  }
  if (stroke) {
    YAML::Node rl = root["machine"]["rod_length"];
    rl[1] = exact_number(rl[0].as<double>() + stroke_value);
  }
  YAML::Emitter out;
  out << root;
  std::string text;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) text += "# " + line + "\n";
  return text + out.c_str() + "\n";
}

Config design_config(const DesignSpec& spec, const std::vector<double>& x, const std::string& name) {
  return parse_config(design_config_text(spec, x), name);
}

double tolerance_cost(const DesignSpec& spec, const Config& config) {
  const std::vector<double> u = input_u(config);
  double cost = 0.0;
  for (std::size_t i = 0; i < u.size() && i < spec.base_u.size(); ++i) {
    if (i < spec.priced_inputs.size() && spec.priced_inputs[i]) continue;  // priced by grade instead
    if (spec.base_u[i] > 0.0) cost += u[i] > 0.0 ? spec.base_u[i] / u[i] : 1e12;
  }
  return cost;
}

double grade_cost(const DesignSpec& spec, const std::vector<double>& x) {
  double cost = 0.0;
  for (std::size_t k = 0; k < spec.parameters.size() && k < x.size(); ++k) {
    const auto& g = spec.parameters[k].grades;
    if (g.empty()) continue;
    const double v = std::clamp(x[k], g.front().first, g.back().first);
    std::size_t j = 1;
    while (j + 1 < g.size() && g[j].first < v) ++j;
    const double t = (v - g[j - 1].first) / (g[j].first - g[j - 1].first);
    cost += g[j - 1].second + t * (g[j].second - g[j - 1].second);
  }
  return cost;
}

}  // namespace tricept::app

namespace tricept::app {

double geometry_cost(const DesignSpec& spec, const std::vector<double>& x) {
  double cost = 0.0;
  for (std::size_t k = 0; k < spec.parameters.size() && k < x.size(); ++k) cost += spec.parameters[k].cost_per_unit * x[k];
  return cost;
}

}  // namespace tricept::app
