// The whole command line of tricept-unc as a function: main() and the CLI fuzzer call it.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <type_traits>

#include <CLI/CLI.hpp>

#include "cli/commands.hpp"
#include "io/config.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "app/analyses.hpp"
#include "report/report.hpp"
#include "app/option_fields.hpp"
#include "app/options.hpp"
#include "io/output.hpp"
#include "io/text.hpp"
#include "tricept/support/batch_isa.hpp"
#include "tricept/version.hpp"

namespace tricept::cli {
using namespace tricept::app;  // the analyses, their errors and exit codes
namespace {

using app::Config;
using app::Result;

/// A subcommand's command line: the config it names, the analysis' options, and the positional
/// numbers as typed (converted with the analysis' words by `point_of`).
template <class Options>
struct Command {
  std::string config_path;  ///< empty: the built-in paper machine
  Options options;
  std::vector<std::string> coordinates;
  bool no_document = false;  ///< --json of simulate and report, whose output is a file: accepted, no effect
};

/// CLI::Range with the enforced bounds in the message as they are (app::range_violation, the
/// analyses' own words): CLI11 prints them with %f, so a bound of 1e-9 read "0.000000". A value
/// that is not a number passes here and fails in the option's own conversion, with its message.
CLI::Validator in_range(app::Bounds b) {
  return CLI::Validator(
      [b](std::string& text) -> std::string {
        double v = 0.0;
        if (app::read_number(text, v) != app::NumberStatus::ok) return {};  // number_rule() words it
        return app::range_violation(text, v, b);
      },
      "in [" + app::exact_number(b.lo) + ", " + app::exact_number(b.hi) + "]");
}

/// The project's one number rule (app::read_number) for a FLOAT option, and for an INT option
/// decimal digits with an optional sign: CLI11's own conversion would take hex (0x10, 0x1p3),
/// octal and binary prefixes, inf and nan, and a leading space.
CLI::Validator number_rule(bool integer) {
  return CLI::Validator(
      [integer](std::string& text) -> std::string {
        double v = 0.0;
        const app::NumberStatus st = app::read_number(text, v);
        if (st != app::NumberStatus::ok) return "'" + text + "' is " + app::number_problem(st);
        if (integer) {
          const std::size_t digits = text[0] == '+' || text[0] == '-' ? 1 : 0;
          if (digits == text.size() || text.find_first_not_of("0123456789", digits) != std::string::npos)
            return "'" + text + "' is not a whole number";
        }
        return {};
      },
      "");
}

/// Adds number_rule to every FLOAT and INT option of `app`'s subcommands.
void apply_number_rule(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands({}))
    for (CLI::Option* opt : sub->get_options()) {
      const std::string type = opt->get_type_name();
      if (type.rfind("FLOAT", 0) == 0) opt->check(number_rule(false));
      if (type.rfind("INT", 0) == 0 || type.rfind("UINT", 0) == 0) opt->check(number_rule(true));
    }
}

/// An option whose typed value (app/option_text.hpp) the command line reads from its text:
/// `convert` makes the member's value of the text, or throws UsageError in the option's words
/// ("COMMAND: FLAG: expected X,Y,Z [mm], got 'TEXT'"), which run_cli prints as a usage error.
template <class T>
CLI::Option* add_typed_option(CLI::App& sub, const std::string& flags, T& member, const std::string& help,
                              std::type_identity_t<std::function<T(const std::string&)>> convert) {
  return sub.add_option_function<std::string>(flags, [&member, convert](const std::string& text) { member = convert(text); }, help);
}

/// A point "X,Y,Z" [mm] into an optional vector.
CLI::Option* add_point_option(CLI::App& sub, const std::string& flag, std::optional<Eigen::Vector3d>& member, const std::string& help) {
  const std::string command = sub.get_name();
  return add_typed_option(sub, flag, member, help, [command, flag](const std::string& text) {
    return std::optional<Eigen::Vector3d>(app::numbers_from_text<3>(text, {"X", "Y", "Z"}, "mm", command, flag.c_str()));
  });
}

/// An instrument's registration "wx,wy,wz,tx,ty,tz" [rad, mm].
CLI::Option* add_registration_option(CLI::App& sub, std::optional<app::Registration>& member, const std::string& help) {
  const std::string command = sub.get_name();
  return add_typed_option(sub, "--registration", member, help, [command](const std::string& text) {
    return std::optional<app::Registration>(
        app::numbers_from_text<6>(text, {"wx", "wy", "wz", "tx", "ty", "tz"}, "rad, mm", command, "--registration"));
  });
}

/// A pair "A,B" of `unit` into an optional 2-vector.
CLI::Option* add_pair_option(CLI::App& sub, const std::string& flag, std::optional<Eigen::Vector2d>& member,
                             std::array<const char*, 2> names, const char* unit, const std::string& help) {
  const std::string command = sub.get_name();
  return add_typed_option(sub, flag, member, help, [command, flag, names, unit](const std::string& text) {
    return std::optional<Eigen::Vector2d>(app::numbers_from_text<2>(text, names, unit, command, flag.c_str()));
  });
}

/// --frame machine|instrument.
CLI::Option* add_frame_option(CLI::App& sub, MeasurementFrame& member, const std::string& help) {
  return add_typed_option(sub, "--frame", member, help, [](const std::string& text) { return app::frame_from_text(text, "--frame"); })
      ->check(CLI::IsMember(app::members::frames))
      ->default_str(app::name_of(member));
}

/// A length unit mm|m|in|um.
CLI::Option* add_unit_option(CLI::App& sub, const std::string& flag, app::LengthUnit& member, const std::string& help) {
  return add_typed_option(sub, flag, member, help, [flag](const std::string& text) { return app::length_unit_from_text(text, flag.c_str()); })
      ->check(CLI::IsMember(app::members::points_units))
      ->default_str(app::name_of(member));
}

/// The action chosen on the command line, run after parsing with the command line as typed.
using Action = std::function<int(const std::string& command_line)>;

/// Adds --config and --json to a subcommand.
template <class Options>
void add_common_options(CLI::App& sub, Command<Options>& c) {
  sub.add_option("--config,-c", c.config_path,
                 "YAML config of the machine and its inputs (default: the paper's machine, built in)");
  if constexpr (requires { c.options.json; })
    sub.add_flag("--json", c.options.json, "print one JSON object instead of a table");
  else
    sub.add_flag("--json", c.no_document, "print one JSON object instead of a table");
}

/// The config that --config names, or the built-in paper machine.
Config load(const std::string& path) { return path.empty() ? app::paper_config() : app::load_config_file(path); }

/// X Y Z (or A0 A1 A-1) as typed, strictly (app::parse_numbers' words).
Eigen::Vector3d point_of(const std::vector<std::string>& args, const std::array<const char*, 3>& names, const std::string& command) {
  const auto v = app::parse_numbers<3>(args, names, command);
  return {v[0], v[1], v[2]};
}

/// Prints an analysis' result (its document or its table on stdout, its log and warnings on
/// stderr) and returns its exit code.
int print(const Result& r) {
  if (!r.document.is_null()) app::write_document(r.document);
  if (!r.text.empty()) app::write_stdout(r.text);
  if (!r.log.empty()) std::fputs(r.log.c_str(), stderr);
  for (const std::string& w : r.warnings) std::fprintf(stderr, "tricept-unc: %s\n", w.c_str());
  return r.exit_code;
}

// Each subcommand's run: its config, its positional arguments, the analysis, the output.
int run_ik(Command<app::IkOptions>& c) {
  const Config config = load(c.config_path);
  c.options.point = point_of(c.coordinates, {"X", "Y", "Z"}, "ik");
  return print(app::ik(config, c.options));
}
int run_fk(Command<app::FkOptions>& c) {
  const Config config = load(c.config_path);
  c.options.rods = point_of(c.coordinates, {"A0", "A1", "A-1"}, "fk");
  return print(app::fk(config, c.options));
}
int run_point(Command<app::PointOptions>& c) {
  const Config config = load(c.config_path);
  c.options.point = point_of(c.coordinates, {"X", "Y", "Z"}, "point");
  return print(app::point(config, c.options));
}
int run_budget(Command<app::BudgetOptions>& c) {
  const Config config = load(c.config_path);
  if (!c.coordinates.empty() || !c.options.cube) c.options.point = point_of(c.coordinates, {"X", "Y", "Z"}, "budget");
  return print(app::budget(config, c.options));
}
int run_mc(Command<app::McOptions>& c) {
  const Config config = load(c.config_path);
  if (!c.coordinates.empty() || !c.options.cube) c.options.point = point_of(c.coordinates, {"X", "Y", "Z"}, "mc");
  return print(app::mc(config, c.options));
}
int run_stiffness(Command<app::StiffnessOptions>& c) {
  const Config config = load(c.config_path);
  if (!c.coordinates.empty() || !c.options.cube) c.options.point = point_of(c.coordinates, {"X", "Y", "Z"}, "stiffness");
  return print(app::stiffness(config, c.options));
}
int run_sweep(Command<app::SweepAnalysisOptions>& c) { return print(app::sweep(load(c.config_path), c.options)); }
int run_maps(Command<app::MapsOptions>& c) { return print(app::maps(load(c.config_path), c.options)); }
int run_cube(Command<app::CubeOptions>& c) { return print(app::cube(load(c.config_path), c.options)); }
int run_certify(Command<app::CertifyAnalysisOptions>& c) { return print(app::certify(load(c.config_path), c.options)); }
int run_calibrate(Command<app::CalibrateOptions>& c) { return print(app::calibrate(load(c.config_path), c.options)); }
int run_simulate(Command<app::SimulateOptions>& c) { return print(app::simulate(load(c.config_path), c.options)); }
int run_plan(Command<app::PlanAnalysisOptions>& c) { return print(app::plan(load(c.config_path), c.options)); }
int run_path(Command<app::PathOptions>& c) {
  // The rows and the summary would both go to stdout (the analysis streams the rows to a sink).
  if (c.options.json && (c.options.out.empty() || c.options.out == "-"))
    throw UsageError("path: --json prints the summary on stdout: give the rows a file with --out");
  return print(app::path(load(c.config_path), c.options, [](const std::string& rows) { app::write_stdout(rows); }));
}
int run_report(Command<app::ReportOptions>& c, const std::string& command_line) {
  c.options.invocation = command_line;
  return print(app::report(load(c.config_path), c.options));
}
int run_design(Command<app::DesignOptions>& c) { return print(app::design(c.options)); }
int run_compensate(Command<app::CompensateOptions>& c) { return print(app::compensate(c.options)); }
int run_validate(Command<app::ValidateOptions>& c) { return print(app::validate(c.options)); }
int run_iso9283(Command<app::Iso9283Options>& c) { return print(app::iso9283(load(c.config_path), c.options)); }
int run_iso230_2(Command<app::Iso230Options>& c) { return print(app::iso230_2(load(c.config_path), c.options)); }
int run_iso230_4(Command<app::Iso230_4Options>& c) { return print(app::iso230_4(load(c.config_path), c.options)); }

// The subcommands: each one's options bound from its field list (app/option_fields.hpp), its
// run function chosen as the action.

/// A field as the binder needs it, whatever its struct: one type for all of them, so that the
/// binding below is compiled once a member type, not once a field (cli.cpp's compile time).
struct FieldInfo {
  std::string flag;
  std::string help;
  const app::FieldTraits* traits;
};

/// The traits' checks (bounds, choices, required, the default shown) on an option.
CLI::Option* finish_option(CLI::Option* opt, const app::FieldTraits& t, bool text, bool typed) {
  if (t.bounds) opt->check(in_range(*t.bounds));
  if (t.choices && text) opt->check(CLI::IsMember(*t.choices));
  if (t.show_default && !typed) opt->capture_default_str();
  if (t.required) opt->required();
  return opt;
}

/// An option whose typed value is read from its text by `convert` (app/option_text.hpp).
template <class T>
CLI::Option* typed_option(CLI::App& sub, T& member, const FieldInfo& f, std::type_identity_t<std::function<T(const std::string&)>> convert) {
  return finish_option(add_typed_option(sub, f.flag, member, f.help, std::move(convert)), *f.traits, false, true);
}

/// A member of type `T`: a flag for a bool, a typed value read from its text, CLI11's own
/// reading for a number or a text; the tracker's four options for its struct.
template <class T>
CLI::Option* bind_member(CLI::App& sub, T& member, const FieldInfo& f) {
  const app::FieldTraits& t = *f.traits;
  const std::string command = sub.get_name();
  const std::string flag = f.flag;
  if constexpr (std::is_same_v<T, bool>) {
    return finish_option(sub.add_flag(flag, member, f.help), t, false, false);
  } else if constexpr (std::is_same_v<T, MeasurementFrame>) {
    return finish_option(add_frame_option(sub, member, f.help), t, false, true);
  } else if constexpr (std::is_same_v<T, app::LengthUnit>) {
    return finish_option(add_unit_option(sub, flag, member, f.help), t, false, true);
  } else if constexpr (std::is_same_v<T, std::optional<Eigen::Vector3d>>) {
    return finish_option(add_point_option(sub, flag, member, f.help), t, false, true);
  } else if constexpr (std::is_same_v<T, std::optional<Eigen::Vector2d>>) {
    return finish_option(add_pair_option(sub, flag, member, t.parts, t.unit, f.help), t, false, true);
  } else if constexpr (std::is_same_v<T, std::optional<app::Registration>>) {
    return finish_option(add_registration_option(sub, member, f.help), t, false, true);
  } else if constexpr (std::is_same_v<T, std::optional<InstrumentModel>>) {
    return typed_option<T>(sub, member, f, [command, flag, parts = t.parts, unit = t.unit](const std::string& text) {
      const Eigen::Vector2d v = app::numbers_from_text<2>(text, parts, unit, command, flag.c_str());
      return std::optional<InstrumentModel>(InstrumentModel{v[0], v[1]});
    });
  } else if constexpr (std::is_same_v<T, app::NumberList>) {
    return typed_option<T>(sub, member, f, [command, flag](const std::string& text) {
      return app::number_list_from_text(text, command, flag.c_str());
    });
  } else if constexpr (std::is_same_v<T, app::NamedNumbers>) {
    return typed_option<T>(sub, member, f, [command, flag, example = t.example](const std::string& text) {
      return app::named_numbers_from_text(text, command, flag.c_str(), example);
    });
  } else if constexpr (std::is_same_v<T, app::NamedTexts>) {
    return typed_option<T>(sub, member, f, [command, flag, example = t.example](const std::string& text) {
      return app::named_texts_from_text(text, command, flag.c_str(), example);
    });
  } else if constexpr (std::is_same_v<T, app::TrackerOptions>) {
    // The tracker's own fields; its station's help says what the tracker is for here.
    app::for_each_field<app::TrackerOptions>([&](const auto& tf) {
      const std::string help = std::string(tf.help) + (std::string(tf.name) == "station" ? " (" + f.help + ")" : std::string());
      bind_member(sub, member.*(tf.member), FieldInfo{tf.flag, help, &tf.traits});
    });
    return nullptr;
  } else {
    return finish_option(sub.add_option(flag, member, f.help), t, std::is_same_v<T, std::string>, false);
  }
}

/// True when `name` is among `only` (a null list: every field).
bool selected(const std::vector<std::string>* only, const char* name) {
  return !only || std::find(only->begin(), only->end(), name) != only->end();
}

/// Binds every field of `O` (or those in `only`) to `sub`, and the exclusions between them.
template <class O>
void bind_fields(CLI::App& sub, O& o, const std::vector<std::string>* only = nullptr) {
  std::vector<std::pair<std::string, CLI::Option*>> bound;
  std::vector<std::pair<CLI::Option*, std::string>> excludes;
  app::for_each_field<O>([&](const auto& f) {
    if (!selected(only, f.name)) return;
    CLI::Option* opt = bind_member(sub, o.*(f.member), FieldInfo{f.flag, f.help, &f.traits});
    bound.emplace_back(f.name, opt);
    if (f.traits.excludes) excludes.emplace_back(opt, f.traits.excludes);
  });
  for (const auto& [opt, other] : excludes)
    for (const auto& [name, target] : bound)
      if (name == other) opt->excludes(target);
}

/// What a subcommand has besides its fields.
struct CommandSpec {
  bool config = false;                ///< --config/-c and --json (the table's default help)
  const char* json_help = nullptr;    ///< without `config`: its own --json, with this help
  const char* positional = nullptr;   ///< the three numbers X Y Z (or A0 A1 A-1) as typed
  const char* positional_help = nullptr;
  bool positional_required = false;
  const std::vector<std::string>* fields = nullptr;  ///< only these of the options' fields (history's subcommands); null: all
  const char* doc_name = nullptr;                    ///< docs/options.md's heading ("history add"); null: the name
};

// ---- docs/options.md: the option tables, from the same field lists ----

/// A field's default as the table shows it: a number in its shortest exact form, a frame or a
/// unit by name, "" for none (an empty text, an unset optional value, a flag off).
template <class T>
std::string default_text(const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "on" : "";
  } else if constexpr (std::is_same_v<T, MeasurementFrame> || std::is_same_v<T, app::LengthUnit>) {
    return app::name_of(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return v;
  } else if constexpr (std::is_arithmetic_v<T>) {
    return app::exact_number(static_cast<double>(v));
  } else {
    return "";  // an optional value, unset by default
  }
}

/// What a field's value may be: its bounds, its choices, the numbers of a typed value.
template <class T>
std::string values_text(const app::FieldTraits& traits) {
  const app::FieldTraits* const f = &traits;
  if (f->bounds) return "[" + app::exact_number(f->bounds->lo) + ", " + app::exact_number(f->bounds->hi) + "]";
  if (f->choices) {
    std::string s;
    for (const std::string& c : *f->choices) s += (s.empty() ? "" : ", ") + c;
    return s;
  }
  if constexpr (std::is_same_v<T, bool>) return "flag";
  if constexpr (std::is_same_v<T, std::optional<Eigen::Vector3d>>) return "X,Y,Z [mm]";
  if constexpr (std::is_same_v<T, std::optional<app::Registration>>) return "wx,wy,wz,tx,ty,tz [rad, mm]";
  if constexpr (std::is_same_v<T, std::optional<Eigen::Vector2d>> || std::is_same_v<T, std::optional<InstrumentModel>>)
    return std::string(f->parts[0]) + "," + f->parts[1] + " [" + f->unit + "]";
  if constexpr (std::is_same_v<T, app::NumberList>) return std::string("N1,N2,... [") + (f->unit ? f->unit : "") + "]";
  if constexpr (std::is_same_v<T, app::NamedNumbers>) return "KEY=NUMBER[,...]";
  if constexpr (std::is_same_v<T, app::NamedTexts>) return "KEY=TEXT[,...]";
  if constexpr (std::is_integral_v<T>) return "integer";
  if constexpr (std::is_arithmetic_v<T>) return "number";
  return "text";
}

/// A Markdown table cell: `|` escaped.
std::string cell(const std::string& text) {
  std::string s;
  for (char ch : text) s += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return s;
}

/// The rows of `O`'s fields (the tracker's four in its place).
template <class O>
void option_rows(std::string& doc, const O& defaults, const std::string& prefix = "", const std::vector<std::string>* only = nullptr) {
  app::for_each_field<O>([&](const auto& f) {
    if (!selected(only, f.name)) return;
    using T = typename std::decay_t<decltype(f)>::Type;
    if constexpr (std::is_same_v<T, app::TrackerOptions>) {
      option_rows(doc, defaults.*(f.member), std::string(f.name) + ".");
    } else {
      const std::string flag = f.flag;
      const std::string shown = flag[0] == '-' ? "`" + flag + "`" : "`" + flag + "` (positional)";
      doc += "| " + shown + " | `" + prefix + f.name + "` | " + cell(default_text(defaults.*(f.member))) + " | " + cell(values_text<typename std::decay_t<decltype(f)>::Type>(f.traits)) + " | " +
             cell(f.help) + (f.traits.required ? " (required)" : "") + " |\n";
    }
  });
}

/// A subcommand of `O`'s options: `run` is its action once parsed. With `doc`, its section of
/// docs/options.md is appended there.
template <class O, class Run>
void add_command(CLI::App& app, Action& action, const char* name, const char* description, const CommandSpec& spec, Run run,
                 std::string* doc) {
  if (doc) {
    *doc += std::string("\n## `") + (spec.doc_name ? spec.doc_name : name) + "`\n\n" + description + ".\n\n";
    if (std::tuple_size_v<decltype(app::option_fields<O>())> == 0 || (spec.fields && spec.fields->empty())) {
      *doc += "No options but the common ones.\n";
    } else {
      *doc += "| option | Python | default | values | what it does |\n| --- | --- | --- | --- | --- |\n";
      option_rows(*doc, O{}, "", spec.fields);
    }
  }
  auto c = std::make_shared<Command<O>>();
  CLI::App* sub = app.add_subcommand(name, description);
  if (spec.config) add_common_options(*sub, *c);
  if (spec.positional) {
    CLI::Option* p = sub->add_option(spec.positional, c->coordinates, spec.positional_help)->expected(3);
    if (spec.positional_required) p->required();
  }
  bind_fields(*sub, c->options, spec.fields);
  if constexpr (requires { c->options.json; })
    if (spec.json_help) sub->add_flag("--json", c->options.json, spec.json_help);
  sub->callback([c, &action, run] { action = [c, run](const std::string& command_line) { return run(*c, command_line); }; });
}

/// `history` and its subcommands, each with its share of HistoryOptions' fields.
void add_history_commands(CLI::App& app, Action& action, std::string* doc) {
  CLI::App* history = app.add_subcommand("history", "The machine's history: calibrations and acceptance tests kept in a database (SQLite or PostgreSQL), "
                                                    "the changes between calibrations judged with their uncertainty, drift rates, the next calibration's date (docs/history.md)");
  history->require_subcommand(1);
  using H = app::HistoryOptions;
  using A = app::HistoryAction;
  struct Sub {
    const char* name;
    const char* doc_name;
    const char* description;
    A action;
    std::vector<std::string> fields;
  };
  static const std::vector<Sub> subs = {
      {"add", "history add", "Store a record: a calibrated config, or an evaluated test's --json; the same file twice is refused", A::add, {"file", "machine", "date", "db"}},
      {"list", "history list", "The records, in date order", A::list, {"machine", "db", "removed"}},
      {"show", "history show", "One record, whole", A::show, {"record", "db"}},
      {"remove", "history remove", "Mark a record removed (kept in the database, left out of trends)", A::remove, {"record", "db"}},
      {"export", "history export", "A machine's records as CSV (one row a deviation or figure) or JSON", A::export_records, {"machine", "db", "format", "removed"}},
      {"trend", "history trend", "A machine's deviations over time, the changes between consecutive calibrations (chi-square against the "
                                 "difference's covariance), drift rates, and with --spec-um the date it leaves the spec", A::trend, {"machine", "db", "alpha", "spec_um", "spec_ap_um"}},
  };
  for (const Sub& sub : subs) {
    const A a = sub.action;
    add_command<H>(*history, action, sub.name, sub.description,
                   {.json_help = a == A::export_records ? nullptr : "print one JSON object instead of a table", .fields = &sub.fields, .doc_name = sub.doc_name},
                   [a](Command<H>& c, const std::string&) {
                     c.options.action = a;
                     return print(app::history(c.options));
                   },
                   doc);
  }
}

/// Every subcommand of tricept-unc, bound to `action` once parsed (and, with `doc`, the option
/// tables of docs/options.md).
void setup_app(CLI::App& app, Action& action, std::string* doc = nullptr) {
  app.set_version_flag("--version", std::string("tricept-unc ") + tricept::kVersion);
  app.require_subcommand(1);
  add_command<app::IkOptions>(app, action, "ik",
                  "Inverse kinematics: end point Q -> pose (alpha, beta, z) and rod lengths",
                  {.config = true, .positional = "coordinates", .positional_help = "X Y Z of the end point in the fixed frame [mm]", .positional_required = true},
                  [](Command<app::IkOptions>& c, const std::string&) { return run_ik(c); }, doc);
  add_command<app::FkOptions>(app, action, "fk",
                  "Forward kinematics: rod lengths A0 A1 A-1 -> pose and end point Q",
                  {.config = true, .positional = "rods", .positional_help = "A0 A1 A-1, the commanded rod lengths [mm] (joint to joint unless the config has a rod calibration)", .positional_required = true},
                  [](Command<app::FkOptions>& c, const std::string&) { return run_fk(c); }, doc);
  add_command<app::PointOptions>(app, action, "point",
                  "Uncertainty at an end point: sensitivity A, U_y = A U_x A^T, standard and expanded uncertainties",
                  {.config = true, .positional = "coordinates", .positional_help = "X Y Z of the end point in the fixed frame [mm]", .positional_required = true},
                  [](Command<app::PointOptions>& c, const std::string&) { return run_point(c); }, doc);
  add_command<app::SweepAnalysisOptions>(app, action, "sweep",
                  "Extrema of U_y over the config's cube (rays of fixed alpha, beta; the paper's eq. 24 and the true range)",
                  {.config = true},
                  [](Command<app::SweepAnalysisOptions>& c, const std::string&) { return run_sweep(c); }, doc);
  add_command<app::MapsOptions>(app, action, "maps",
                  "Influence maps over (alpha, beta) (the paper's Figures 3-10) as CSV and PNG, and the largest standard uncertainty on the cube's faces",
                  {.config = true},
                  [](Command<app::MapsOptions>& c, const std::string&) { return run_maps(c); }, doc);
  add_command<app::CubeOptions>(app, action, "cube",
                  "The largest axis-aligned cube inside the stroke-limited workspace, with the rod lengths over it",
                  {.config = true},
                  [](Command<app::CubeOptions>& c, const std::string&) { return run_cube(c); }, doc);
  add_command<app::McOptions>(app, action, "mc",
                  "Monte Carlo (JCGM 101) at a point or over the cube, and the validation of the GUM result",
                  {.config = true, .positional = "coordinates", .positional_help = "X Y Z of the end point [mm] (or --cube)", .positional_required = false},
                  [](Command<app::McOptions>& c, const std::string&) { return run_mc(c); }, doc);
  add_command<app::BudgetOptions>(app, action, "budget",
                  "Uncertainty budget at a point (contributions and shares of each input), or over the cube",
                  {.config = true, .positional = "coordinates", .positional_help = "X Y Z of the end point [mm] (or --cube)", .positional_required = false},
                  [](Command<app::BudgetOptions>& c, const std::string&) { return run_budget(c); }, doc);
  add_command<app::StiffnessOptions>(app, action, "stiffness",
                  "Stiffness at a point (the tool point's 6x6, compliance, smallest and largest translational stiffness), the deflection under the config's loads and its uncertainty; or over the cube (docs/stiffness.md)",
                  {.config = true, .positional = "coordinates", .positional_help = "X Y Z of the end point [mm] (or --cube)", .positional_required = false},
                  [](Command<app::StiffnessOptions>& c, const std::string&) { return run_stiffness(c); }, doc);
  add_command<app::CertifyAnalysisOptions>(app, action, "certify",
                  "Certified bounds of every element of U_y and of sqrt(lambda_max) over the config's cube (interval branch and bound)",
                  {.config = true},
                  [](Command<app::CertifyAnalysisOptions>& c, const std::string&) { return run_certify(c); }, doc);
  add_command<app::CalibrateOptions>(app, action, "calibrate",
                  "Identify the machine's deviations from tool-point measurements (CSV); their covariance becomes U_x",
                  {.config = true},
                  [](Command<app::CalibrateOptions>& c, const std::string&) { return run_calibrate(c); }, doc);
  add_command<app::ValidateOptions>(app, action, "validate",
                  "A calibration checked on measurements it was not fitted to: residuals against its stated uncertainty (docs/calibration.md)",
                  {.json_help = "print one JSON object instead of a summary"},
                  [](Command<app::ValidateOptions>& c, const std::string&) { return run_validate(c); }, doc);
  add_command<app::SimulateOptions>(app, action, "simulate",
                  "Synthetic measurements (CSV) of a true machine at commanded lengths from the nominal config's cube or a plan",
                  {.config = true},
                  [](Command<app::SimulateOptions>& c, const std::string&) { return run_simulate(c); }, doc);
  add_command<app::PathOptions>(app, action, "path",
                  "The uncertainty at every point of a toolpath (CSV x,y,z or G-code), streamed: one CSV row a point",
                  {.config = true},
                  [](Command<app::PathOptions>& c, const std::string&) { return run_path(c); }, doc);
  add_command<app::PlanAnalysisOptions>(app, action, "plan",
                  "Choose the poses to measure for a calibration (greedy, then DETMAX exchanges)",
                  {.config = true},
                  [](Command<app::PlanAnalysisOptions>& c, const std::string&) { return run_plan(c); }, doc);
  add_command<app::ReportOptions>(app, action, "report",
                  "One self-contained HTML page of the whole analysis (machine, points, workspace, sweep, maps, budget, Monte Carlo, certified bounds, calibration, provenance)",
                  {.config = true},
                  [](Command<app::ReportOptions>& c, const std::string& command_line) { return run_report(c, command_line); }, doc);
  add_command<app::DesignOptions>(app, action, "design",
                  "The best machines for a workspace and an accuracy: screening (a space-filling sample: Sobol or Latin hypercube), then NSGA-II over the spec's parameter ranges, the Pareto front with a config for each of its designs (docs/design.md)",
                  {.json_help = "print one JSON object (front.json's, with timings) instead of a table"},
                  [](Command<app::DesignOptions>& c, const std::string&) { return run_design(c); }, doc);
  add_command<app::CompensateOptions>(app, action, "compensate",
                  "A program (G-code or CSV of points) corrected for a calibrated machine whose controller keeps its nominal kinematics (docs/controller.md)",
                  {.json_help = "print one JSON object instead of a summary"},
                  [](Command<app::CompensateOptions>& c, const std::string&) { return run_compensate(c); }, doc);
  add_command<app::Iso9283Options>(app, action, "iso9283",
                  "ISO 9283 pose accuracy AP and repeatability RP at the test cube's five poses: predicted for machines built to the config, or evaluated from measured cycles (docs/acceptance.md)",
                  {.config = true},
                  [](Command<app::Iso9283Options>& c, const std::string&) { return run_iso9283(c); }, doc);
  add_command<app::Iso230Options>(app, action, "iso230-2",
                  "ISO 230-2 positioning accuracy and repeatability along a line (E, M, R, A, B): predicted for machines built to the config, or evaluated from measured deviations (docs/acceptance.md)",
                  {.config = true},
                  [](Command<app::Iso230Options>& c, const std::string&) { return run_iso230_2(c); }, doc);
  add_command<app::Iso230_4Options>(app, action, "iso230-4",
                  "ISO 230-4 circular test (double ballbar: G, G(b), H, F): predicted for machines built to the config, or evaluated from a measured test (docs/acceptance.md)",
                  {.config = true},
                  [](Command<app::Iso230_4Options>& c, const std::string&) { return run_iso230_4(c); }, doc);
  add_history_commands(app, action, doc);
  apply_number_rule(app);
}

const char* const kAppDescription =
    "tricept-unc: kinematics and positioning uncertainty (GUM) of Tricept-type parallel kinematic machines";

}  // namespace

std::string options_markdown() {
  CLI::App app{kAppDescription};
  Action action;
  std::string doc =
      "# The options of every command\n\n"
      "Generated from the options' declarations (src/app/option_fields.hpp), which the command line and the Python "
      "module are built from too; the test `docs/options.md is what the field lists make` fails when this file differs "
      "(regenerate: `build/tests/tricept_tests \"docs/options.md*\"` writes `build/tests/options.md`). Every command that "
      "reads a config takes `--config/-c FILE` (default: the paper's machine) and `--json`; the `Python` column is the "
      "attribute of the options class (`tricept._tricept.SweepOptions().grid`), which the package's keyword arguments "
      "set. [cli.md](cli.md) says what each command prints; a default left empty is none (an empty text, a flag off, a "
      "value not given).\n";
  setup_app(app, action, &doc);
  return doc;
}

int run_cli(int argc, const char* const* argv, bool run_actions) {
  CLI::App app{kAppDescription};
  Action action;
  setup_app(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::fprintf(stderr, "tricept-unc: usage error: %s (see --help)\n", e.what());
    return kExitUsage;
  } catch (const UsageError& e) {  // an option's text that is not its typed value (add_typed_option)
    std::fprintf(stderr, "tricept-unc: usage error: %s\n", e.what());
    return kExitUsage;
  }
  if (!run_actions) return kExitOk;
  // The batch kernels' cap: a misspelt value would silently be no cap.
  if (const std::string isa = tricept::detail::batch_isa_environment_error(); !isa.empty()) {
    std::fprintf(stderr, "tricept-unc: usage error: %s\n", isa.c_str());
    return kExitUsage;
  }
  std::string command_line;
  for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);
  try {
    return action ? action(command_line) : kExitUsage;
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "tricept-unc: %s; no partial output was left\n", e.what());
    return 128 + e.signal;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "tricept-unc: config error: %s\n", e.what());
    return kExitUsage;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "tricept-unc: usage error: %s\n", e.what());
    return kExitUsage;
  } catch (const KinematicsError& e) {
    std::fprintf(stderr, "tricept-unc: %s\n", e.what());
    return kExitKinematics;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "tricept-unc: output error: %s\n", e.what());
    return kExitOutput;
  } catch (const BrokenPipe&) {
    return kExitBrokenPipe;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tricept-unc: error: %s\n", e.what());
    return kExitInternal;
  }
}

}  // namespace tricept::cli
