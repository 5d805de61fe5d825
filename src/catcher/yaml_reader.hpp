#pragma once
// Typed, path-aware access to a YAML mapping: every read names the full dotted key in its error,
// and finish() rejects keys that nobody read (typos never pass silently).
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>

#include <set>
#include <string>
#include <vector>

namespace imacatch::catcher {

class YamlReader {
public:
  YamlReader(YAML::Node node, std::string source, std::string path);

  double number(const std::string& key, double fallback, double lo, double hi);
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi);
  bool boolean(const std::string& key, bool fallback);
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed);
  std::string text(const std::string& key, const std::string& fallback);
  bool has(const std::string& key) const;
  // A fixed-size list of numbers, each within [lo, hi].
  Eigen::VectorXd vector(const std::string& key, const Eigen::VectorXd& fallback, double lo, double hi);
  YamlReader child(const std::string& key);
  // Throws if the mapping holds keys that were never read.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

private:
  YAML::Node node_;
  std::string source_;
  std::string path_;
  std::set<std::string> used_;

  std::string full(const std::string& key) const;
  YAML::Node get(const std::string& key);
};

}  // namespace imacatch::catcher
