#pragma once
// From the estimator's catch prediction to the planners' target.
#include "imacatch/estimation/catch_prediction.hpp"
#include "imacatch/planning/plan_types.hpp"

namespace imacatch::planning {

inline CatchTarget to_catch_target(const estimation::CatchPrediction& p) noexcept {
  return CatchTarget{p.t_c, p.position, p.velocity};
}

}  // namespace imacatch::planning
