#pragma once
// The small coupled model of the kernel tests: a motor and a trailer car over 2 × 40 m spans
// with 20 m approaches and a 30 m lead-in (each passage ≈ 0.5 s in Release). Tests change what
// they study on a copy.
#include <vector>

#include "kernels/params.hpp"

namespace ttb_test {

inline ttb::ModelParams small_params() {
  ttb::ModelParams p;
  p.train.cars = {ttb::CarParams{}, ttb::pioneer_trailer()};
  p.bridge.spans = std::vector<ttb::SpanParams>(2);
  p.bridge.approach_length = 20.0;
  p.solver.lead_in_m = 30.0;
  return p;
}

}  // namespace ttb_test
