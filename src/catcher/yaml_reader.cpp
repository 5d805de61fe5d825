#include "yaml_reader.hpp"

#include "imacatch/catcher/scenario.hpp"

#include <cmath>
#include <sstream>

namespace imacatch::catcher {

namespace {
std::string describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar: return "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Null: return "nothing";
    default: return "an undefined value";
  }
}

std::string location(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.line < 0) return "";
  return " (line " + std::to_string(m.line + 1) + ", column " + std::to_string(m.column + 1) + ")";
}

bool parse_double(const YAML::Node& n, double& out) {
  if (!n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  if (s.empty()) return false;
  std::istringstream is(s);
  is >> out;
  return !is.fail() && is.eof() && std::isfinite(out);
}
}  // namespace

YamlReader::YamlReader(YAML::Node node, std::string source, std::string path)
    : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw ScenarioError(source_ + ": " + (path_.empty() ? std::string("top level") : path_) +
                        ": expected a mapping, got " + describe(node_) + location(node_));
  }
}

std::string YamlReader::full(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void YamlReader::fail(const std::string& key, const std::string& what) const {
  throw ScenarioError(source_ + ": " + full(key) + ": " + what);
}

bool YamlReader::has(const std::string& key) const {
  if (!node_ || !node_.IsMap()) return false;
  const YAML::Node& map = node_;
  return static_cast<bool>(map[key]);
}

YAML::Node YamlReader::get(const std::string& key) {
  used_.insert(key);
  if (!node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& map = node_;  // const access: never inserts the key
  return map[key];
}

double YamlReader::number(const std::string& key, double fallback, double lo, double hi) {
  const YAML::Node n = get(key);
  if (!n) return fallback;
  double v = 0.0;
  if (!parse_double(n, v)) fail(key, "expected a number, got " + describe(n) + location(n));
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << n.Scalar() << " is out of range [" << lo << ", " << hi << "]" << location(n);
    fail(key, os.str());
  }
  return v;
}

std::int64_t YamlReader::integer(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) {
  const YAML::Node n = get(key);
  if (!n) return fallback;
  double v = 0.0;
  if (!parse_double(n, v) || std::floor(v) != v) fail(key, "expected an integer, got " + describe(n) + location(n));
  if (v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
    fail(key, n.Scalar() + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]" + location(n));
  }
  return static_cast<std::int64_t>(v);
}

bool YamlReader::boolean(const std::string& key, bool fallback) {
  const YAML::Node n = get(key);
  if (!n) return fallback;
  if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "False" || s == "no" || s == "off") return false;
  }
  fail(key, "expected true or false, got " + describe(n) + location(n));
}

std::string YamlReader::text(const std::string& key, const std::string& fallback) {
  const YAML::Node n = get(key);
  if (!n) return fallback;
  if (!n.IsScalar()) fail(key, "expected a string, got " + describe(n) + location(n));
  return n.Scalar();
}

std::string YamlReader::choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& allowed) {
  const std::string v = text(key, fallback);
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "'" + v + "' is not one of: " + list);
}

Eigen::VectorXd YamlReader::vector(const std::string& key, const Eigen::VectorXd& fallback, double lo, double hi) {
  const YAML::Node n = get(key);
  if (!n) return fallback;
  if (!n.IsSequence()) fail(key, "expected a list of " + std::to_string(fallback.size()) + " numbers, got " + describe(n) + location(n));
  if (static_cast<Eigen::Index>(n.size()) != fallback.size()) {
    fail(key, "expected " + std::to_string(fallback.size()) + " numbers, got " + std::to_string(n.size()) + location(n));
  }
  Eigen::VectorXd out(fallback.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0.0;
    if (!parse_double(n[i], v)) fail(key + "[" + std::to_string(i) + "]", "expected a number, got " + describe(n[i]) + location(n[i]));
    if (v < lo || v > hi) {
      std::ostringstream os;
      os << v << " is out of range [" << lo << ", " << hi << "]" << location(n[i]);
      fail(key + "[" + std::to_string(i) + "]", os.str());
    }
    out[static_cast<Eigen::Index>(i)] = v;
  }
  return out;
}

YamlReader YamlReader::child(const std::string& key) {
  YAML::Node n = get(key);
  return YamlReader(n, source_, full(key));
}

void YamlReader::finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    if (used_.count(k) == 0) {
      std::string known;
      for (const auto& u : used_) known += (known.empty() ? "" : ", ") + u;
      throw ScenarioError(source_ + ": " + full(k) + ": unknown key" + location(kv.first) +
                          " (known here: " + known + ")");
    }
  }
}

}  // namespace imacatch::catcher
