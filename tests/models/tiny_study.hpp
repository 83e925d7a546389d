#pragma once
// The tiny study of the ensemble, resume and MPI tests: 2 speeds x 2 settlements of a 2-car train
// over 2 x 20 m spans with short lead-in and run-out, so a passage takes a fraction of a second.
// Only the realisation count differs between users (it sets how many batches a run has).
#include <string>

namespace ttb_test {

inline std::string tiny_study_toml(int realisations) {
  return "name = \"tiny\"\nspeeds_kmh = [200, 250]\nrealisations = " +
         std::to_string(realisations) + "\nseed = 7\n" + R"(
[train]
consist = ["pioneer-motor", "pioneer-trailer"]

[bridge]
spans = { count = 2, length_m = 20.0 }
approach_length_m = 20.0
modes_per_span = 3
elements_per_span = 10

[solver]
lead_in_m = 15.0
irregularity_ramp_m = 10.0
run_out_m = 5.0
track_end_buffer_m = 15.0

[irregularity]
lambda_max_m = 40.0

[settlement]
supports = [1]
values_mm = [0, 10]

[output]
plots = false
)";
}

}  // namespace ttb_test
