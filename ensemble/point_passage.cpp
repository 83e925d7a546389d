#include "ensemble/point_passage.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "kernels/input_error.hpp"
#include "kernels/ops.hpp"
#include "kernels/passage.hpp"

namespace ttb {

std::size_t point_dimension(const CaseSetup& setup) {
  const std::size_t xi = setup.generator() ? setup.generator()->normal_dimension() : 0;
  return xi + setup.random_parameter_count();
}

std::size_t point_block_size(const CaseSetup& setup) {
  return setup.has_random_parameters() ? 1 : kLanes<Batch>;
}

std::vector<MetricColumn> point_metric_columns(const CaseSetup& setup) {
  return metric_table(setup.model(0));
}

namespace {

// Value type V runs kLanes<V> points per passage.
template <class V>
void run_points(const CaseSetup& setup, std::size_t i, std::size_t j,
                std::span<const double> points, std::span<double> metrics,
                std::span<unsigned char> failed) {
  constexpr std::size_t L = kLanes<V>;
  const std::size_t dim = point_dimension(setup);
  const std::size_t n_z = setup.random_parameter_count();
  const std::size_t n_xi = dim - n_z;
  const std::size_t n = failed.size();
  const std::size_t np = setup.eta_points();
  const irregularity::SampleGenerator* gen = setup.generator();
  const auto table = point_metric_columns(setup);
  const std::size_t nm = table.size();
  std::vector<double> eta(np * L), sample(np, 0.0), x(n_z);
  irregularity::SampleGenerator::Workspace ws_sample;
  std::vector<PassageMetrics> out(L);
  const std::span<const double> base = setup.measured_base_on_grid();
  for (std::size_t first = 0; first < n; first += L) {
    const std::size_t count = std::min(L, n - first);
    CaseSetup::RealisationModel own;
    std::span<const double> settle = setup.settlement_on_grid(j);
    if (n_z > 0) {
      const auto z = points.subspan(first * dim + n_xi, n_z);
      for (std::size_t q = 0; q < n_z; ++q)
        x[q] = random_parameter_value(setup.study().random[q], z[q]);
      own = setup.realisation_model(i, j, x);
      settle = own.settlement_eta;
    }
    for (std::size_t l = 0; l < L; ++l) {
      const std::size_t p = first + (l < count ? l : 0);
      if (gen != nullptr)
        gen->sample_from_normals(points.subspan(p * dim, n_xi), sample, ws_sample);
      // (random + measured base) + settlement: CaseSetup::fill_eta's order.
      for (std::size_t k = 0; k < np; ++k)
        eta[k * L + l] = (base.empty() ? sample[k] : sample[k] + base[k]) + settle[k];
    }
    const CoupledModel& model = own.model ? *own.model : setup.model(i);
    PassageWorkspace<V> ws(model);
    simulate_passage<V>(model, eta, setup.eta_x0(), setup.eta_dx(), ws, out);
    for (std::size_t l = 0; l < count; ++l) {
      const bool bad = out[l].status != LaneStatus::kOk;
      failed[first + l] = bad ? 1 : 0;
      for (std::size_t m = 0; m < nm; ++m) {
        metrics[(first + l) * nm + m] =
            bad ? std::numeric_limits<double>::quiet_NaN() : table[m].value(out[l]);
      }
    }
  }
}

}  // namespace

void evaluate_points(const CaseSetup& setup, std::size_t i, std::size_t j,
                     std::span<const double> points, std::span<double> metrics,
                     std::span<unsigned char> failed) {
  const std::size_t n = failed.size();
  if (setup.rail_count() == RailCount::kTwo)  // the points are the vertical sample's normals
    throw InputError("model.rails", "2",
                     "the point evaluation of the rare-event and sensitivity methods drives the "
                     "one-rail model only; use model.rails = 1 there");
  if (points.size() != n * point_dimension(setup) ||
      metrics.size() != n * point_metric_columns(setup).size())
    throw std::invalid_argument("evaluate_points: sizes of points, metrics and failed disagree");
  if (setup.has_random_parameters())
    run_points<double>(setup, i, j, points, metrics, failed);
  else
    run_points<Batch>(setup, i, j, points, metrics, failed);
}

}  // namespace ttb
