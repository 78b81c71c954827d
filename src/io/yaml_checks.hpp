#pragma once
// What every reader of YAML input shares (the config, the design spec): the error reporting bound
// to one source and the checked reading of maps and numbers (`Reader`), and the rejection of
// duplicate keys (yaml-cpp keeps a map's duplicate keys and a lookup returns the first, so a key
// given twice would be read without a word).
#include <cmath>
#include <initializer_list>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>
#include <algorithm>

#include <Eigen/Core>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "io/config.hpp"
#include "io/text.hpp"
#include "tricept/workspace/cube.hpp"

namespace tricept::app {

/// Error reporting bound to one source: every message is "SOURCE:LINE: KEY: REASON" (a
/// ConfigError, exit 2 on the command line).
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& reason) const {
    std::ostringstream os;
    os << source_;
    if (node.IsDefined() && node.Mark().line >= 0) os << ':' << node.Mark().line + 1;
    os << ": " << key << ": " << reason;
    throw ConfigError(os.str());
  }

  /// The child `name` of a map; missing is an error when `required`.
  YAML::Node child(const YAML::Node& map, const std::string& path, const char* name, bool required) const {
    const YAML::Node c = map[name];
    if (!c.IsDefined() || c.IsNull()) {
      if (required) fail(map, path + name, "missing key");
      return YAML::Node(YAML::NodeType::Undefined);
    }
    return c;
  }

  // A node that a const lookup did not find is invalid: every query but IsDefined() throws on it
  // (yaml-cpp's InvalidNode), so each check below asks IsDefined() first.

  void require_map(const YAML::Node& node, const std::string& key) const {
    if (!node.IsDefined()) fail(node, key, "missing key");
    if (!node.IsMap()) fail(node, key, "wrong type: expected a map of keys");
  }

  /// Fails unless `map` is a map whose keys are all in `allowed` (another is a likely typo).
  /// `path` is the map's own key with a trailing dot ("" at the top level).
  void only_keys(const YAML::Node& map, const std::string& path, std::initializer_list<const char*> allowed) const {
    const std::string here = path.empty() ? "(top level)" : path.substr(0, path.size() - 1);
    require_map(map, here);
    for (const auto& kv : map) {
      // A key that is a list or a map (`{[1, 2]: 3}`) is not a name: yaml-cpp would throw.
      if (!kv.first.IsScalar()) fail(kv.first, here, "a key must be a plain name");
      const std::string k = kv.first.Scalar();
      bool ok = false;
      for (const char* a : allowed) ok = ok || k == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(kv.first, path + k, "unknown key (expected one of: " + list + ")");
      }
    }
  }

  /// A finite number of magnitude at most kMaxConfigMagnitude (1e9): not a quoted string, not
  /// YAML's .inf or .nan, not a number that overflows.
  double number(const YAML::Node& node, const std::string& key) const {
    const double v = finite_number(node, key);
    if (std::abs(v) > kMaxConfigMagnitude) fail(node, key, "out of range: |value| must be at most 1e9, got " + node.Scalar());
    return v;
  }

  double positive(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (!(v > 0.0)) fail(node, key, "must be positive, got " + node.Scalar());
    return v;
  }

  double non_negative(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (v < 0.0) fail(node, key, "must not be negative, got " + node.Scalar());
    return v;
  }

  /// A whole number in [lo, hi] (these bounds, not 1e9: a seed may be up to 2^32 - 1).
  long integer(const YAML::Node& node, const std::string& key, long lo, long hi) const {
    const double v = finite_number(node, key);
    if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
      fail(node, key, "must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + node.Scalar());
    return static_cast<long>(v);
  }

  template <int N>
  Eigen::Matrix<double, N, 1> vector(const YAML::Node& node, const std::string& key) const {
    if (!node.IsDefined() || !node.IsSequence() || node.size() != N)
      fail(node, key, "wrong type: expected a list of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = number(node[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

 private:
  double finite_number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsDefined()) fail(node, key, "missing key");
    if (!node.IsScalar()) fail(node, key, "wrong type: expected a number");
    if (node.Tag() == "!") fail(node, key, "wrong type: expected a number, got the quoted string \"" + node.Scalar() + "\"");
    const std::string& s = node.Scalar();
    if (s == ".inf" || s == ".Inf" || s == ".INF" || s == "+.inf" || s == "-.inf" || s == "-.Inf" || s == "-.INF" ||
        s == ".nan" || s == ".NaN" || s == ".NAN")
      fail(node, key, "not a finite number: " + s);
    double v = 0.0;
    const NumberStatus st = read_number(s, v);  // the one rule (io/text.hpp)
    if (st == NumberStatus::not_finite || st == NumberStatus::out_of_range) fail(node, key, "not a finite number: " + s);
    if (st != NumberStatus::ok) fail(node, key, "wrong type: expected a number, got \"" + s + "\"");
    return v;
  }

  std::string source_;
};

/// A cube `{center: [x, y, z], side: s}` [mm] at `key`: the config's `workspace.cube` and the
/// design spec's `constraints.cube`. A missing `center` or `side` is "missing key".
/// One input's type-B description (a map: tolerance with distribution and, for a normal one,
/// coverage_factor; or standard_uncertainty); `element` >= 0 reads element `element` of a list of
/// tolerances or standard uncertainties (the paper's per-rod form `rods: {tolerance: [a, b, c]}`).
InputTolerance read_input(const Reader& in, const YAML::Node& node, const std::string& key, int element = -1);

/// The `stiffness` and `loads` sections of `root` into c.stiffness (io/stiffness_config.cpp).
void read_stiffness_sections(const Reader& in, const YAML::Node& root, Config& c);

inline Cube read_cube(const Reader& in, const YAML::Node& node, const std::string& key) {
  in.only_keys(node, key + ".", {"center", "side"});
  Cube cube;
  cube.center = in.vector<3>(in.child(node, key + ".", "center", true), key + ".center");
  cube.side = in.positive(in.child(node, key + ".", "side", true), key + ".side");
  return cube;
}

/// The most nodes a YAML input may hold with its aliases expanded (the paper's config has about 120;
/// a config of 7 levels of 10 nested aliases would hold 10^7).
inline constexpr long long kMaxYamlNodes = 100000;

namespace detail {

/// One pass over the events of a YAML document, before any alias is expanded: rejects the first
/// key that a map holds twice, and counts the nodes the document would have with every alias
/// expanded, so that no later walk of the tree can take longer than kMaxYamlNodes visits.
class YamlEventCheck : public YAML::EventHandler {
 public:
  explicit YamlEventCheck(std::string source) : source_(std::move(source)) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor, nullptr, 1); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    const auto it = anchors_.find(anchor);
    const long long weight = it == anchors_.end() ? 1 : it->second.weight;
    const std::string* scalar = it != anchors_.end() && it->second.is_scalar ? &it->second.scalar : nullptr;
    leaf(mark, 0, scalar, weight);
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string& value) override {
    leaf(mark, anchor, &value, 1);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(mark, anchor, false);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(mark, anchor, true);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    bool is_map = false;
    YAML::anchor_t anchor = 0;
    long long weight = 1;        // this node and every node below it, aliases expanded
    std::string path;            // this node's own path with a trailing dot ("machine.", "" at the top)
    long index = 0;              // the sequence's next item, or the map's next entry (key, value)
    bool at_key = true;          // a map: the next node is a key
    std::string value_key;       // a map: the key of the value that comes next ("" if not a name)
    std::unordered_map<std::string, int> first_line;
  };
  struct Anchored {
    long long weight = 1;
    bool is_scalar = false;
    std::string scalar;
  };

  /// The path of the node that comes next in the innermost collection ("" at the top).
  std::string child_path() const {
    if (stack_.empty()) return "";
    const Frame& f = stack_.back();
    if (f.is_map) return f.path + f.value_key + ".";
    std::string p = f.path.empty() ? "" : f.path.substr(0, f.path.size() - 1);
    return p + "[" + std::to_string(f.index) + "].";
  }

  /// Adds a node of `weight` nodes (expanded) to the innermost collection.
  void add_weight(long long weight) {
    if (stack_.empty()) return;
    Frame& f = stack_.back();
    f.weight = std::min(f.weight + weight, kMaxYamlNodes + 1);
    if (f.weight > kMaxYamlNodes)
      throw ConfigError(source_ + ":" + std::to_string(line_) + ": the YAML's aliases expand it to more than " +
                        std::to_string(kMaxYamlNodes) + " nodes (refused: a config has a few hundred)");
  }

  /// A node has been read: a key or a value of the innermost map, or an item of a sequence.
  void advance(const YAML::Mark& mark, const std::string* scalar) {
    if (stack_.empty()) return;
    Frame& f = stack_.back();
    if (!f.is_map) {
      ++f.index;
      return;
    }
    if (f.at_key) {
      f.value_key.clear();
      if (scalar != nullptr) {
        const int line = mark.line + 1;
        const auto [it, inserted] = f.first_line.emplace(*scalar, line);
        if (!inserted)
          throw ConfigError(source_ + ":" + std::to_string(line) + ": " + f.path + *scalar + ": duplicate key (first on line " +
                            std::to_string(it->second) + ")");
        f.value_key = *scalar;
      }
    }
    f.at_key = !f.at_key;
  }

  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor, const std::string* scalar, long long weight) {
    line_ = mark.line + 1;
    add_weight(weight);
    if (anchor != 0) anchors_[anchor] = Anchored{weight, scalar != nullptr, scalar != nullptr ? *scalar : std::string()};
    advance(mark, scalar);
  }

  void open(const YAML::Mark& mark, YAML::anchor_t anchor, bool is_map) {
    line_ = mark.line + 1;
    Frame f;
    f.is_map = is_map;
    f.anchor = anchor;
    f.path = child_path();
    stack_.push_back(std::move(f));
  }

  void close() {
    Frame f = std::move(stack_.back());
    stack_.pop_back();
    if (f.anchor != 0) anchors_[f.anchor] = Anchored{f.weight, false, {}};
    add_weight(f.weight);
    advance(YAML::Mark(), nullptr);
  }

  std::string source_;
  std::vector<Frame> stack_;
  std::unordered_map<YAML::anchor_t, Anchored> anchors_;
  int line_ = 0;
};

}  // namespace detail

/// Parses the first document of `text`: throws ConfigError "SOURCE:LINE: PATH: duplicate key
/// (first on line L)" for the first key that a map at any depth holds twice, and refuses a
/// document whose aliases would expand it beyond kMaxYamlNodes nodes, both in one pass over the
/// parser's events before any alias is expanded, and flow nesting deeper than kMaxConfigNesting
/// "line indented A spaces, the key above B": the de-indented key's message.
inline std::string format_indent(std::size_t a, std::size_t b) {
  return "indented " + std::to_string(a) + " space" + (a == 1 ? "" : "s") + ", neither as the key above (" + std::to_string(b) +
         ") nor as a key it belongs to: indent it as the other keys of its map";
}

/// yaml-cpp's syntax error in plain words, with the line where the fault is (not where the parser
/// noticed it): "SOURCE:LINE: WHAT (HOW TO FIX)". The config's and the spec's readers word the
/// same fault alike.
inline std::string yaml_error_message(const std::string& msg, int parser_line, const std::string& text, const std::string& source) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  const auto at = [&](int line, const std::string& what) { return source + ":" + std::to_string(line) + ": " + what; };
  const auto indent_of = [](const std::string& l) {
    std::size_t k = 0;
    while (k < l.size() && l[k] == ' ') ++k;
    return k;
  };
  const auto blank = [](const std::string& l) {
    for (char ch : l) {
      if (ch == '#') return true;
      if (ch != ' ' && ch != '\t' && ch != '\r') return false;
    }
    return true;
  };
  // A tab in the indentation, wherever yaml-cpp noticed it.
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    const std::size_t k = indent_of(l);
    if (k < l.size() && l[k] == '\t')
      return at(static_cast<int>(i) + 1, "a tab in the indentation: YAML indents with spaces only (replace the tab by spaces)");
  }
  // An unclosed '[' or '{': the line that opened it (outside quotes and comments).
  if (msg.find("flow not found") != std::string::npos || msg.find("end of sequence flow") != std::string::npos ||
      msg.find("end of map flow") != std::string::npos) {
    std::vector<std::pair<char, int>> open;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      char quote = 0;
      for (char ch : lines[i]) {
        if (quote) {
          if (ch == quote) quote = 0;
          continue;
        }
        if (ch == '"' || ch == '\'') quote = ch;
        else if (ch == '#') break;
        else if (ch == '[' || ch == '{') open.emplace_back(ch, static_cast<int>(i) + 1);
        else if ((ch == ']' || ch == '}') && !open.empty()) open.pop_back();
      }
    }
    if (!open.empty())
      return at(open.back().second, std::string("a '") + open.back().first + "' opened here is not closed: add the '" +
                                        (open.back().first == '[' ? ']' : '}') + "' at the end of its list");
  }
  // A key indented differently from the keys above it (yaml-cpp: "end of map not found").
  if (msg == "end of map not found" || msg == "illegal map value" || msg == "end of sequence not found") {
    const int n = static_cast<int>(lines.size());
    for (int i = std::min(parser_line, n) - 1; i >= 1; --i) {
      if (blank(lines[static_cast<std::size_t>(i)])) continue;
      int j = i - 1;
      while (j >= 0 && blank(lines[static_cast<std::size_t>(j)])) --j;
      if (j < 0) break;
      const std::size_t a = indent_of(lines[static_cast<std::size_t>(i)]), b = indent_of(lines[static_cast<std::size_t>(j)]);
      // Not deeper than the line above (a new map would be), but not a parent's level either.
      if (a < b) {
        bool parent = false;
        for (int p = j; p >= 0; --p)
          if (!blank(lines[static_cast<std::size_t>(p)]) && indent_of(lines[static_cast<std::size_t>(p)]) == a) parent = true;
        if (!parent)
          return at(i + 1, format_indent(a, b));
      }
      const auto item = [&](int l) {
        const std::string& t = lines[static_cast<std::size_t>(l)];
        const std::size_t k = indent_of(t);
        return k < t.size() && t[k] == '-';
      };
      if (a == b && item(i) != item(j))
        return at(i + 1, "a list item and a key at the same indentation (line " + std::to_string(j + 1) +
                             " and this one): a map's keys and a list's items cannot be mixed");
      if (a > b && msg == "illegal map value" && lines[static_cast<std::size_t>(j)].find(':') != std::string::npos &&
          lines[static_cast<std::size_t>(j)].back() != ':')
        return at(i + 1, "indented under a key that already has a value on line " + std::to_string(j + 1) +
                             ": align it with that key, or give that key no value on its line");
      break;
    }
  }
  if (msg == "illegal map value")
    return at(parser_line, "a ':' where no key can start (a value with ': ' in it must be quoted, or the line's indentation is off)");
  return at(parser_line, "YAML syntax error: " + msg);
}

/// (so that loading is bounded in time and memory whatever the input). A syntax error is yaml-cpp's YAML::Exception, for the caller to word.
inline YAML::Node load_yaml(const std::string& text, const std::string& source) {
  // yaml-cpp recurses once per nested flow collection: bound the depth before it parses.
  int depth = 0, line = 1;
  for (char ch : text) {
    if (ch == '\n') ++line;
    if (ch == '[' || ch == '{') ++depth;
    if (ch == ']' || ch == '}') --depth;
    if (depth > kMaxConfigNesting)
      throw ConfigError(source + ":" + std::to_string(line) + ": YAML nesting deeper than " +
                        std::to_string(kMaxConfigNesting) + " levels");
  }
  {
    std::istringstream in(text);
    YAML::Parser parser(in);
    detail::YamlEventCheck check(source);
    parser.HandleNextDocument(check);
  }
  return YAML::Load(text);
}

}  // namespace tricept::app
