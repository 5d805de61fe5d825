#include "support_flags.hpp"

#include "imacatch/experiment/scenario.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace imacatch::app {

namespace {

std::string brief(const std::string& s) { return s.size() <= 32 ? s : s.substr(0, 24) + "..."; }

std::string brief(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// "" if s is a finite number in [lo, hi] (and whole when whole is set), else the complaint.
std::string check(const std::string& s, double lo, double hi, bool whole, const std::string& why) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size()) return "expected a number, got '" + brief(s) + "'";
  if (!std::isfinite(v)) return "'" + brief(s) + "' is not a finite number";
  if (whole && std::floor(v) != v) return "expected an integer, got '" + brief(s) + "'";
  if (v < lo || v > hi) {
    std::string msg = brief(s) + " is out of range [" + brief(lo) + ", " + brief(hi) + "]";
    if (!why.empty()) msg += ": " + why;
    return msg;
  }
  return "";
}

}  // namespace

CLI::Validator number_in(double lo, double hi, const std::string& why) {
  return CLI::Validator([=](std::string& s) { return check(s, lo, hi, false, why); },
                        "NUMBER in [" + brief(lo) + ", " + brief(hi) + "]");
}

// Whole numbers written as 1e3 are rewritten as digits (CLI11 converts integers with strtoll).
static std::string as_digits(std::string& s, std::string complaint) {
  if (complaint.empty()) s = std::to_string(static_cast<long long>(std::strtod(s.c_str(), nullptr)));
  return complaint;
}

CLI::Validator integer_in(double lo, double hi, const std::string& why) {
  return CLI::Validator([=](std::string& s) { return as_digits(s, check(s, lo, hi, true, why)); },
                        "INTEGER in [" + brief(lo) + ", " + brief(hi) + "]");
}

CLI::Validator seed_value() {
  return CLI::Validator(
      [](std::string& s) {
        if (!s.empty() && s[0] == '-') return "'" + brief(s) + "' is negative: a seed is an integer in [0, 1e+12]";
        return as_digits(s, check(s, 0.0, static_cast<double>(experiment::kMaxSeed), true, "the scenario key seed's range"));
      },
      "SEED in [0, 1e+12]");
}

}  // namespace imacatch::app
