#pragma once
// Validators of numeric flags: the same ranges as the scenario's YAML keys where a flag mirrors
// one, non-finite values (nan, inf) rejected, and short messages (CLI11's own range check prints
// its bounds with std::to_string: a 300-digit number for "any non-negative double").
#include <CLI/CLI.hpp>

#include <string>

namespace imacatch::app {

// A number in [lo, hi]; why (if given) is appended to the error: the reason for the bound.
CLI::Validator number_in(double lo, double hi, const std::string& why = "");
// An integer in [lo, hi] (written as digits or as a whole number such as 1e3).
CLI::Validator integer_in(double lo, double hi, const std::string& why = "");
// A random seed: an integer in 0 .. experiment::kMaxSeed (the YAML key seed's range).
CLI::Validator seed_value();

}  // namespace imacatch::app
