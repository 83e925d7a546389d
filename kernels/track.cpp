// Track parameter checks, shared by the coupled model and the settlement model. Keys are the
// study file's (docs/config.md), so a message names what the user wrote.
#include "kernels/track.hpp"

#include <cmath>
#include <initializer_list>
#include <string>

#include "kernels/input_error.hpp"

namespace ttb {
namespace {

// One checked value: its key below `track.` and its unit.
struct TrackField {
  double value;
  const char* key;
  const char* unit;
};

void require_all(std::initializer_list<TrackField> fields, bool strictly_positive) {
  for (const TrackField& f : fields) {
    const bool ok = std::isfinite(f.value) && (strictly_positive ? f.value > 0.0 : f.value >= 0.0);
    require(ok, std::string("track.") + f.key, f.value, f.unit,
            strictly_positive ? "must be a finite number > 0" : "must be a finite number >= 0");
  }
}

}  // namespace

void validate_track_statics(const TrackParams& t) {
  require_all({{t.rail.youngs_modulus, "rail.youngs_modulus_pa", "Pa"},
               {t.rail.second_moment, "rail.second_moment_m4", "m^4"},
               {t.sleeper_spacing, "sleeper_spacing_m", "m"},
               {t.pad_stiffness, "pad_stiffness_n_per_m", "N/m"},
               {t.ballast_stiffness, "ballast_stiffness_n_per_m", "N/m"},
               {t.subgrade_stiffness, "subgrade_stiffness_n_per_m", "N/m"}},
              true);
}

void validate_transition(const BridgeParams& b) {
  require(std::isfinite(b.transition_length) && b.transition_length >= 0.0 &&
              b.transition_length < b.approach_length,
          "bridge.transition_length_m", b.transition_length, "m",
          "must be >= 0 and < bridge.approach_length_m = " + with_unit(b.approach_length, "m") +
              " (the graded zone lies on the modelled embankment)");
  require(std::isfinite(b.transition_stiffness_factor) && b.transition_stiffness_factor > 0.0,
          "bridge.transition_stiffness_factor", b.transition_stiffness_factor, "",
          "must be a finite number > 0 (the foundation stiffness at the abutment over the "
          "embankment's; 1 = no grading)");
}

void validate_track_dynamics(const TrackParams& t) {
  validate_track_statics(t);
  require_all({{t.rail.mass_per_length, "rail.mass_per_length_kg_per_m", "kg/m"},
               {t.half_sleeper_mass, "half_sleeper_mass_kg", "kg"},
               {t.ballast_mass, "ballast_mass_kg", "kg"}},
              true);
  require_all({{t.pad_damping, "pad_damping_ns_per_m", "N s/m"},
               {t.ballast_damping, "ballast_damping_ns_per_m", "N s/m"},
               {t.subgrade_damping, "subgrade_damping_ns_per_m", "N s/m"}},
              false);
}

}  // namespace ttb
