#pragma once
// The one exception type of the learning block: bad files, bad JSON fields, degenerate arm
// configurations, impossible fits. Messages name the file, line/column or JSON field.
#include <stdexcept>
#include <string>

namespace imacatch::learning {

class LearningError : public std::runtime_error {
public:
  explicit LearningError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace imacatch::learning
