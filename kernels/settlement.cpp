// Static rail–support–deck model of support settlement (docs/settlement.md).
//
// Unknowns: rail deflection w_a and slope θ_a = dw/dx at every mesh node a (w downward).
// Energy: Σ_elements ½ uᵀ K_e u + Σ_sleepers ½ k_i (w_i − b_i)² − Σ P w(x_P), so
//   K u = f,  K = Σ K_e + Σ k_i e_{w_i} e_{w_i}ᵀ,  f = Σ k_i b_i e_{w_i} + Σ P N(x_P),
// with the Hermite beam element K_e = EI/h³ [12 6h −12 6h; 6h 4h² −6h 2h²; −12 −6h 12 −6h;
// 6h 2h² −6h 4h²]. K is symmetric positive definite (springs hold every rigid mode), banded
// (half-bandwidth 3); SimplicialLDLT factorises it in O(n).
#include "kernels/settlement.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "kernels/bridge_modes.hpp"
#include "kernels/input_error.hpp"
#include "kernels/model.hpp"
#include "kernels/track.hpp"

namespace ttb::irregularity {
namespace {

// Points closer than this to a span end or abutment count as on it, m. Far below any
// physical length (sleeper spacing 0.6 m) and far above the round-off of k·s (~1e-13 m).
constexpr double kGeometryTolerance = 1e-9;

// Hermite cubic shape functions on an element of length h at local ξ = (x − x_a)/h ∈ [0, 1],
// dofs (w_a, θ_a, w_b, θ_b).
struct Hermite {
  double n[4];
};
Hermite shape(double xi, double h) {
  const double xi2 = xi * xi, xi3 = xi2 * xi;
  return {{1.0 - 3.0 * xi2 + 2.0 * xi3, h * (xi - 2.0 * xi2 + xi3), 3.0 * xi2 - 2.0 * xi3,
           h * (xi3 - xi2)}};
}
Hermite shape_dx(double xi, double h) {
  const double xi2 = xi * xi;
  return {{(-6.0 * xi + 6.0 * xi2) / h, 1.0 - 4.0 * xi + 3.0 * xi2, (6.0 * xi - 6.0 * xi2) / h,
           3.0 * xi2 - 2.0 * xi}};
}
Hermite shape_dxx(double xi, double h) {
  return {{(-6.0 + 12.0 * xi) / (h * h), (-4.0 + 6.0 * xi) / h, (6.0 - 12.0 * xi) / (h * h),
           (-2.0 + 6.0 * xi) / h}};
}

void require_positive(double v, const std::string& key, const std::string& unit) {
  require(std::isfinite(v) && v > 0.0, key, v, unit, "must be a finite number > 0");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
RailSolution::RailSolution(double bending_stiffness, std::vector<double> node_x,
                           std::vector<double> w, std::vector<double> theta)
    : bending_stiffness_(bending_stiffness),
      node_x_(std::move(node_x)),
      w_(std::move(w)),
      theta_(std::move(theta)) {}

std::size_t RailSolution::element_of(double x_m) const {
  const auto it = std::upper_bound(node_x_.begin(), node_x_.end(), x_m);
  const std::size_t i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - node_x_.begin(), 1));
  return std::min(i - 1, node_x_.size() - 2);
}

namespace {
template <class Shape>
double evaluate(const std::vector<double>& x, const std::vector<double>& w,
                const std::vector<double>& theta, std::size_t e, double x_m, Shape shape_fn) {
  const double h = x[e + 1] - x[e];
  const Hermite s = shape_fn((x_m - x[e]) / h, h);
  return s.n[0] * w[e] + s.n[1] * theta[e] + s.n[2] * w[e + 1] + s.n[3] * theta[e + 1];
}
}  // namespace

double RailSolution::deflection(double x_m) const {
  if (node_x_.size() < 2 || x_m < x_min() || x_m > x_max()) return 0.0;
  return evaluate(node_x_, w_, theta_, element_of(x_m), x_m, shape);
}

double RailSolution::slope(double x_m) const {
  if (node_x_.size() < 2 || x_m < x_min() || x_m > x_max()) return 0.0;
  return evaluate(node_x_, w_, theta_, element_of(x_m), x_m, shape_dx);
}

double RailSolution::moment(double x_m) const {
  if (node_x_.size() < 2 || x_m < x_min() || x_m > x_max()) return 0.0;
  return -bending_stiffness_ * evaluate(node_x_, w_, theta_, element_of(x_m), x_m, shape_dxx);
}

// ---------------------------------------------------------------------------------------------
namespace {

// Mesh of the rail: each bay split into m equal elements; sleeper i sits on node i·m.
std::vector<double> rail_mesh(const std::vector<double>& sleeper_x, std::size_t m) {
  const std::size_t n_sleepers = sleeper_x.size();
  std::vector<double> node_x((n_sleepers - 1) * m + 1);
  for (std::size_t i = 0; i + 1 < n_sleepers; ++i) {
    const double a = sleeper_x[i], b = sleeper_x[i + 1];
    for (std::size_t j = 0; j < m; ++j)
      node_x[i * m + j] = a + (b - a) * static_cast<double>(j) / static_cast<double>(m);
  }
  node_x.back() = sleeper_x.back();
  return node_x;
}

// Assembles and solves K u = f: Hermite elements, springs k[i] >= 0 (to a fixed base) at the
// sleepers, nodal forces f_w[i] on the sleepers' w, a uniform load q (N/m, consistent load
// vector q h [1/2, h/12, 1/2, −h/12] per element) and point loads. Clamped ends hold
// w = clamp_w[0] (first node) and clamp_w[1] (last), w' = 0. Inputs are validated.
RailSolution solve_mesh(double EI, const std::vector<double>& sleeper_x, std::span<const double> k,
                        std::span<const double> f_w, double q, std::span<const PointLoad> loads,
                        const SettlementOptions& options,
                        std::array<double, 2> clamp_w = {0.0, 0.0}) {
  const std::size_t n_sleepers = sleeper_x.size();
  const std::size_t m = static_cast<std::size_t>(options.elements_per_sleeper_bay);
  std::vector<double> node_x = rail_mesh(sleeper_x, m);
  const std::size_t n_nodes = node_x.size();

  const Eigen::Index n_dof = static_cast<Eigen::Index>(2 * n_nodes);
  // Clamped ends: w = clamp_w, θ = 0 at the first and last node. The constrained rows become
  // identity rows with the prescribed value; their columns move to the right-hand side.
  auto constrained = [&](Eigen::Index dof) {
    return options.clamp_ends && (dof < 2 || dof >= n_dof - 2);
  };
  auto prescribed = [&](Eigen::Index dof) {
    return dof == 0 ? clamp_w[0] : dof == n_dof - 2 ? clamp_w[1] : 0.0;
  };

  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(16 * (n_nodes - 1) + n_sleepers + 4);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(n_dof);
  for (std::size_t e = 0; e + 1 < n_nodes; ++e) {
    const double h = node_x[e + 1] - node_x[e];
    if (q != 0.0) {
      const double fe[4] = {q * h / 2.0, q * h * h / 12.0, q * h / 2.0, -q * h * h / 12.0};
      for (int r = 0; r < 4; ++r) {
        const Eigen::Index d = static_cast<Eigen::Index>(2 * e) + r;
        if (!constrained(d)) f[d] += fe[r];
      }
    }
    const double c = EI / (h * h * h);
    const double ke[4][4] = {{12.0 * c, 6.0 * h * c, -12.0 * c, 6.0 * h * c},
                             {6.0 * h * c, 4.0 * h * h * c, -6.0 * h * c, 2.0 * h * h * c},
                             {-12.0 * c, -6.0 * h * c, 12.0 * c, -6.0 * h * c},
                             {6.0 * h * c, 2.0 * h * h * c, -6.0 * h * c, 4.0 * h * h * c}};
    const Eigen::Index d0 = static_cast<Eigen::Index>(2 * e);
    for (int r = 0; r < 4; ++r) {
      if (constrained(d0 + r)) continue;
      for (int s = 0; s < 4; ++s) {
        if (constrained(d0 + s)) {
          if (prescribed(d0 + s) != 0.0) f[d0 + r] -= ke[r][s] * prescribed(d0 + s);
          continue;
        }
        triplets.emplace_back(d0 + r, d0 + s, ke[r][s]);
      }
    }
  }
  for (std::size_t i = 0; i < n_sleepers; ++i) {
    const Eigen::Index d = static_cast<Eigen::Index>(2 * i * m);
    if (constrained(d)) continue;
    if (k[i] != 0.0) triplets.emplace_back(d, d, k[i]);
    f[d] += f_w[i];
  }
  for (const PointLoad& load : loads) {
    const auto it = std::upper_bound(node_x.begin(), node_x.end(), load.x);
    const std::size_t e = std::min<std::size_t>(
        static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - node_x.begin(), 1)) - 1,
        n_nodes - 2);
    const double h = node_x[e + 1] - node_x[e];
    const Hermite s = shape((load.x - node_x[e]) / h, h);
    for (int r = 0; r < 4; ++r) {
      const Eigen::Index d = static_cast<Eigen::Index>(2 * e) + r;
      if (!constrained(d)) f[d] += load.force * s.n[r];
    }
  }
  for (Eigen::Index d = 0; d < n_dof; ++d)
    if (constrained(d)) {
      triplets.emplace_back(d, d, 1.0);
      f[d] = prescribed(d);
    }

  Eigen::SparseMatrix<double> K(n_dof, n_dof);
  K.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(K);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("settlement model: factorisation of the rail stiffness failed");
  const Eigen::VectorXd u = solver.solve(f);
  if (solver.info() != Eigen::Success || !u.allFinite())
    throw std::runtime_error("settlement model: solve failed");

  std::vector<double> w(n_nodes), theta(n_nodes);
  for (std::size_t a = 0; a < n_nodes; ++a) {
    w[a] = u[static_cast<Eigen::Index>(2 * a)];
    theta[a] = u[static_cast<Eigen::Index>(2 * a + 1)];
  }
  return RailSolution(EI, std::move(node_x), std::move(w), std::move(theta));
}

std::string indexed(const char* name, std::size_t i) {
  return std::string(name) + '[' + std::to_string(i) + ']';
}

void validate_loads(std::span<const PointLoad> loads, const std::vector<double>& x) {
  for (std::size_t p = 0; p < loads.size(); ++p) {
    require(loads[p].x >= x.front() && loads[p].x <= x.back(), indexed("load", p) + ".x",
            loads[p].x, "m", "must lie inside the supported rail");
    require(std::isfinite(loads[p].force), indexed("load", p) + ".force", loads[p].force, "N",
            "must be finite");
  }
}

}  // namespace

RailSolution solve_rail_on_supports(double bending_stiffness, const RailSupports& supports,
                                    std::span<const PointLoad> loads,
                                    const SettlementOptions& options) {
  require_positive(bending_stiffness, "rail bending stiffness EI", "N m^2");
  const std::size_t n_sleepers = supports.x.size();
  require(n_sleepers >= 2, "number of sleepers", static_cast<double>(n_sleepers), "",
          "must be >= 2");
  require(supports.stiffness.size() == n_sleepers && supports.base.size() == n_sleepers,
          "support stiffness/base count", static_cast<double>(supports.stiffness.size()), "",
          "must equal the number of sleepers");
  require(options.elements_per_sleeper_bay >= 1, "elements_per_sleeper_bay",
          options.elements_per_sleeper_bay, "", "must be >= 1");
  // Keys are only built for the entry that fails (this loop runs over every sleeper).
  for (std::size_t i = 0; i < n_sleepers; ++i) {
    if (!(std::isfinite(supports.x[i]) && (i == 0 || supports.x[i] > supports.x[i - 1])))
      require(false, indexed("sleeper x", i), supports.x[i], "m",
              "must be finite and strictly increasing");
    if (!(std::isfinite(supports.stiffness[i]) && supports.stiffness[i] > 0.0))
      require_positive(supports.stiffness[i], indexed("support stiffness", i), "N/m");
    if (!std::isfinite(supports.base[i]))
      require(false, indexed("support base displacement", i), supports.base[i], "m",
              "must be finite");
  }
  validate_loads(loads, supports.x);

  std::vector<double> k(supports.stiffness), f_w(n_sleepers);
  for (std::size_t i = 0; i < n_sleepers; ++i) f_w[i] = supports.stiffness[i] * supports.base[i];
  return solve_mesh(bending_stiffness, supports.x, k, f_w, 0.0, loads, options);
}

// ---------------------------------------------------------------------------------------------
// Unilateral seats. With the sleeper eliminated, seat i acts on the rail at its node as
//   contact: a spring k_s = k_p k_f/(k_p + k_f) to b_i plus the load W k_p/(k_p + k_f), with
//            z = (k_p w + k_f b + W)/(k_p + k_f) and F = k_f (z − b);
//   open:    the load W alone (the sleeper hangs on its pad), z = w + W/k_p, F = 0,
// so each active-set iteration is one SPD solve of the same banded structure.
SeatSolution solve_rail_on_seats(double bending_stiffness, const SeatSupports& seats,
                                 double rail_weight_n_m, std::span<const PointLoad> loads,
                                 bool unilateral, const SettlementOptions& options) {
  require_positive(bending_stiffness, "rail bending stiffness EI", "N m^2");
  const std::size_t n = seats.x.size();
  require(n >= 2, "number of sleepers", static_cast<double>(n), "", "must be >= 2");
  require(seats.pad_stiffness.size() == n && seats.foundation_stiffness.size() == n &&
              seats.base.size() == n && seats.sleeper_weight.size() == n,
          "seat table sizes", static_cast<double>(seats.pad_stiffness.size()), "",
          "must all equal the number of sleepers");
  require(options.elements_per_sleeper_bay >= 1, "elements_per_sleeper_bay",
          options.elements_per_sleeper_bay, "", "must be >= 1");
  require(options.max_active_set_iterations >= 1, "max_active_set_iterations",
          options.max_active_set_iterations, "", "must be >= 1");
  require(std::isfinite(rail_weight_n_m), "rail weight", rail_weight_n_m, "N/m", "must be finite");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(std::isfinite(seats.x[i]) && (i == 0 || seats.x[i] > seats.x[i - 1])))
      require(false, indexed("sleeper x", i), seats.x[i], "m",
              "must be finite and strictly increasing");
    if (!(std::isfinite(seats.pad_stiffness[i]) && seats.pad_stiffness[i] > 0.0))
      require_positive(seats.pad_stiffness[i], indexed("pad stiffness", i), "N/m");
    if (!(std::isfinite(seats.foundation_stiffness[i]) && seats.foundation_stiffness[i] > 0.0))
      require_positive(seats.foundation_stiffness[i], indexed("foundation stiffness", i), "N/m");
    if (!std::isfinite(seats.base[i]))
      require(false, indexed("foundation base", i), seats.base[i], "m", "must be finite");
    if (!(std::isfinite(seats.sleeper_weight[i]) && seats.sleeper_weight[i] >= 0.0))
      require(false, indexed("sleeper weight", i), seats.sleeper_weight[i], "N",
              "must be finite and >= 0");
  }
  validate_loads(loads, seats.x);

  const std::size_t m = static_cast<std::size_t>(options.elements_per_sleeper_bay);
  // Clamped ends rest at the sag of uniform track in contact, so that the clamp neither lifts
  // nor presses the rail: the pad of an end seat carries the rail weight of its bay,
  // k_s (w − b) = q s + W k_p/(k_p + k_f).
  auto end_sag = [&](std::size_t i, std::size_t j) {
    const double kp = seats.pad_stiffness[i], kf = seats.foundation_stiffness[i];
    const double ks = kp * kf / (kp + kf);
    const double bay = std::abs(seats.x[j] - seats.x[i]);
    return seats.base[i] + (rail_weight_n_m * bay + seats.sleeper_weight[i] * kp / (kp + kf)) / ks;
  };
  const std::array<double, 2> clamp_w = {end_sag(0, 1), end_sag(n - 1, n - 2)};
  std::vector<char> contact(n, 1);
  std::vector<double> k(n), f_w(n), z(n);
  SeatSolution out;
  for (int it = 1; it <= options.max_active_set_iterations; ++it) {
    for (std::size_t i = 0; i < n; ++i) {
      const double kp = seats.pad_stiffness[i], kf = seats.foundation_stiffness[i];
      const double W = seats.sleeper_weight[i], b = seats.base[i];
      k[i] = contact[i] ? kp * kf / (kp + kf) : 0.0;
      f_w[i] = contact[i] ? k[i] * b + W * kp / (kp + kf) : W;
    }
    out.rail =
        solve_mesh(bending_stiffness, seats.x, k, f_w, rail_weight_n_m, loads, options, clamp_w);
    const std::vector<double>& w = out.rail.node_w();
    std::size_t changes = 0;
    std::vector<char> next(contact);
    for (std::size_t i = 0; i < n; ++i) {
      const double kp = seats.pad_stiffness[i], kf = seats.foundation_stiffness[i];
      const double W = seats.sleeper_weight[i], b = seats.base[i], wi = w[i * m];
      z[i] = contact[i] ? (kp * wi + kf * b + W) / (kp + kf) : wi + W / kp;
      // Contact stays while F = k_f (z − b) >= 0; a gap closes when z > b (penetration).
      if (unilateral) next[i] = contact[i] ? (z[i] >= b ? 1 : 0) : (z[i] > b ? 1 : 0);
      if (next[i] != contact[i]) ++changes;
    }
    if (changes == 0) {
      // The certificate: contact ⇒ z >= b (F >= 0), open ⇒ z <= b (gap >= 0), checked above.
      SeatState& st = out.seats;
      st.iterations = it;
      st.contact = contact;
      st.seat_force.resize(n);
      st.gap.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        const double d = z[i] - seats.base[i];
        st.seat_force[i] = contact[i] ? seats.foundation_stiffness[i] * d : 0.0;
        st.gap[i] = contact[i] ? 0.0 : -d;
      }
      return out;
    }
    contact = std::move(next);
  }
  throw std::runtime_error(
      "settlement model: the unilateral (compression-only) supports did not reach a consistent "
      "contact set within " +
      std::to_string(options.max_active_set_iterations) +
      " active-set iterations; settlement.model = \"linear\" or \"deck\" avoids this solve");
}

// ---------------------------------------------------------------------------------------------
std::vector<double> support_positions(const ttb::BridgeParams& bridge) {
  return ttb::span_positions(bridge).support_m;
}

void validate_settlements(const ttb::BridgeParams& bridge,
                          std::span<const ttb::SupportSettlement> settlements) {
  require(!bridge.spans.empty(), "bridge.spans", 0.0, "spans", "must hold at least one span");
  for (std::size_t i = 0; i < bridge.spans.size(); ++i)
    require_positive(bridge.spans[i].length, "bridge.spans[" + std::to_string(i) + "].length_m",
                     "m");
  require(std::isfinite(bridge.joint_gap) && bridge.joint_gap >= 0.0, "bridge.joint_gap_m",
          bridge.joint_gap, "m", "must be a finite number >= 0");
  require_positive(bridge.approach_length, "bridge.approach_length_m", "m");
  require(
      std::isfinite(bridge.approach_slab_length) && bridge.approach_slab_length >= 0.0 &&
          bridge.approach_slab_length < bridge.approach_length,
      "bridge.approach_slab_length_m", bridge.approach_slab_length, "m",
      "must be >= 0 and < bridge.approach_length_m = " + with_unit(bridge.approach_length, "m") +
          " (the slab lies on the modelled embankment)");
  ttb::validate_transition(bridge);

  const int n = static_cast<int>(bridge.spans.size());
  const std::string range = "must be a support index 0.." + std::to_string(n) + " (0 and " +
                            std::to_string(n) + " are the abutments of " + std::to_string(n) +
                            " spans)";
  std::vector<bool> seen(static_cast<std::size_t>(n) + 1, false);
  for (std::size_t i = 0; i < settlements.size(); ++i) {
    const std::string key = "settlements[" + std::to_string(i) + "]";
    const int j = settlements[i].support;
    if (j < 0 || j > n) throw InputError(key + ".support", std::to_string(j), range);
    if (seen[static_cast<std::size_t>(j)])
      throw InputError(key + ".support", std::to_string(j),
                       "each support may be settled once (sum the settlements)");
    seen[static_cast<std::size_t>(j)] = true;
    require(std::isfinite(settlements[i].settlement), key + ".settlement",
            settlements[i].settlement, "m", "must be finite");
  }
}

// ---------------------------------------------------------------------------------------------
SettlementProfile::SettlementProfile(RailSolution rail, std::vector<double> sleeper_x,
                                     std::vector<double> span_start, std::vector<double> span_end,
                                     std::vector<double> end_settlement_left,
                                     std::vector<double> end_settlement_right,
                                     double approach_slab_m)
    : rail_(std::move(rail)),
      sleeper_x_(std::move(sleeper_x)),
      span_start_(std::move(span_start)),
      span_end_(std::move(span_end)),
      end_left_(std::move(end_settlement_left)),
      end_right_(std::move(end_settlement_right)),
      slab_(approach_slab_m) {}

double SettlementProfile::deck(double x_m) const {
  if (span_start_.empty()) return 0.0;
  // Embankment: the ground does not move, except an approach slab, which turns with the
  // abutment it is hinged on (a ramp from the abutment's settlement to 0 at its far end).
  if (x_m < span_start_.front() - kGeometryTolerance) {
    const double u = (span_start_.front() - x_m) / slab_;  // 0 at the abutment, 1 at the far end
    return slab_ > 0.0 && u <= 1.0 ? end_left_.front() * (1.0 - u) : 0.0;
  }
  if (x_m > span_end_.back() + kGeometryTolerance) {
    const double u = (x_m - span_end_.back()) / slab_;
    return slab_ > 0.0 && u <= 1.0 ? end_right_.back() * (1.0 - u) : 0.0;
  }
  // Last span whose start is at or before x (with tolerance).
  const auto it =
      std::upper_bound(span_start_.begin(), span_start_.end(), x_m + kGeometryTolerance);
  const std::size_t i =
      static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - span_start_.begin(), 1)) - 1;
  if (x_m > span_end_[i] + kGeometryTolerance) return end_right_[i];  // inside the joint gap
  // Rigid rotation: deck(x) = Δ_left + (Δ_right − Δ_left) (x − x_start)/L.
  const double xi = std::clamp((x_m - span_start_[i]) / (span_end_[i] - span_start_[i]), 0.0, 1.0);
  return end_left_[i] + (end_right_[i] - end_left_[i]) * xi;
}

void SettlementProfile::sample(double x0, double dx, std::span<double> out) const {
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = rail(x0 + static_cast<double>(i) * dx);
}

namespace {

// Deck kinematics of a settlement case: the profile without a rail (SettlementProfile::deck).
SettlementProfile deck_geometry(const ttb::BridgeParams& bridge,
                                std::span<const ttb::SupportSettlement> settlements) {
  validate_settlements(bridge, settlements);
  const std::size_t n = bridge.spans.size();
  std::vector<double> delta(n + 1, 0.0);  // settlement of each support, m
  for (const auto& s : settlements) delta[static_cast<std::size_t>(s.support)] = s.settlement;
  ttb::SpanPositions spans = ttb::span_positions(bridge);
  std::vector<double> left(n), right(n);
  for (std::size_t i = 0; i < n; ++i) {
    // A pier settlement lowers both span ends on it; an abutment's only the span's end.
    left[i] = delta[i];
    right[i] = delta[i + 1];
  }
  return SettlementProfile(RailSolution{}, {}, std::move(spans.start_m), std::move(spans.end_m),
                           std::move(left), std::move(right), bridge.approach_slab_length);
}

// The sleepers of the stand-alone model: the dynamic model's placement (ttb::sleeper_grid, the
// span joints mid-bay) over [-approach, bridge end + approach]; the grid is symmetric about
// every joint of identical spans, so symmetric bridges give symmetric meshes.
std::vector<SleeperSeat> uniform_sleepers(const ttb::BridgeParams& bridge,
                                          const ttb::TrackParams& track) {
  const double bridge_end = ttb::span_positions(bridge).end_m.back();
  const ttb::SleeperGrid grid = ttb::sleeper_grid(bridge, track.sleeper_spacing);
  const long k_min = grid.first_from(-bridge.approach_length);
  const long k_max = grid.last_to(bridge_end + bridge.approach_length);
  require(k_max - k_min >= 2, "track.sleeper_spacing_m", track.sleeper_spacing, "m",
          "must leave at least 3 sleepers in the model");
  std::vector<SleeperSeat> out;
  for (long k = k_min; k <= k_max; ++k) {
    const double x = grid.x(k);
    out.push_back({x, x >= -kGeometryTolerance && x <= bridge_end + kGeometryTolerance});
  }
  return out;
}

void validate_sleepers(std::span<const SleeperSeat> sleepers) {
  require(sleepers.size() >= 3, "number of sleepers", static_cast<double>(sleepers.size()), "",
          "must be >= 3");
  for (std::size_t i = 0; i < sleepers.size(); ++i)
    if (!(std::isfinite(sleepers[i].x) && (i == 0 || sleepers[i].x > sleepers[i - 1].x)))
      require(false, indexed("sleeper x", i), sleepers[i].x, "m",
              "must be finite and strictly increasing");
}

// The transition factor of an embankment sleeper at x (ttb::transition_factor; the dynamic
// model's element table uses the same function and abutment positions).
double embankment_factor(const ttb::BridgeParams& bridge, double x_m) {
  return ttb::transition_factor(bridge, ttb::span_positions(bridge).end_m.back(), x_m);
}

// The bonded supports (pad and foundation in series) of the linear model; embankment seats
// with the transition factor f on ballast and subgrade (f = 1: embankment_seat_stiffness).
RailSupports linear_supports(const SettlementProfile& geometry, const ttb::BridgeParams& bridge,
                             const ttb::TrackParams& track, std::span<const SleeperSeat> sleepers) {
  const double k_bridge = ttb::bridge_seat_stiffness(track);
  RailSupports sup;
  for (const SleeperSeat& seat : sleepers) {
    sup.x.push_back(seat.x);
    const double f = seat.on_bridge ? 1.0 : embankment_factor(bridge, seat.x);
    const double k_embankment =
        1.0 / (1.0 / track.pad_stiffness + 1.0 / (f * track.ballast_stiffness) +
               1.0 / (f * track.subgrade_stiffness));
    sup.stiffness.push_back(seat.on_bridge ? k_bridge : k_embankment);
    // Embankment: the ground (0) or an approach slab (deck() holds both).
    sup.base.push_back(geometry.deck(seat.x));
  }
  return sup;
}

// The unilateral seats; an embankment seat's ballast and subgrade carry its transition factor.
SeatSupports seats_on(const SettlementProfile& geometry, const ttb::BridgeParams& bridge,
                      const ttb::TrackParams& track, std::span<const SleeperSeat> sleepers) {
  const double g = ttb::CoupledModel::kGravity;
  SeatSupports out;
  for (const SleeperSeat& seat : sleepers) {
    const double f = seat.on_bridge ? 1.0 : embankment_factor(bridge, seat.x);
    const double kb = f * track.ballast_stiffness, ksg = f * track.subgrade_stiffness;
    const double k_embankment = 1.0 / (1.0 / kb + 1.0 / ksg);  // ballast and subgrade in series
    const double block_sag = track.ballast_mass * g / ksg;     // the block's weight on the subgrade
    out.x.push_back(seat.x);
    out.pad_stiffness.push_back(track.pad_stiffness);
    out.foundation_stiffness.push_back(seat.on_bridge ? kb : k_embankment);
    // Embankment: the block's rest position on the ground, plus an approach slab's tilt.
    out.base.push_back(seat.on_bridge ? geometry.deck(seat.x) : block_sag + geometry.deck(seat.x));
    out.sleeper_weight.push_back(track.half_sleeper_mass * g);
  }
  return out;
}

double rail_weight(const ttb::TrackParams& track) {
  return track.rail.mass_per_length * ttb::CoupledModel::kGravity;
}

}  // namespace

const char* support_model_name(SupportModel m) {
  switch (m) {
    case SupportModel::kUnilateral:
      return "unilateral";
    case SupportModel::kLinear:
      return "linear";
    case SupportModel::kDeck:
      return "deck";
  }
  return "unknown";
}

SupportModel support_model_from_name(const std::string& name, const std::string& key) {
  for (SupportModel m : {SupportModel::kUnilateral, SupportModel::kLinear, SupportModel::kDeck})
    if (name == support_model_name(m)) return m;
  throw InputError(key, "\"" + name + "\"", "must be one of \"unilateral\", \"linear\", \"deck\"");
}

RailSupports settlement_supports(const ttb::BridgeParams& bridge, const ttb::TrackParams& track,
                                 std::span<const ttb::SupportSettlement> settlements) {
  SettlementProfile geometry = deck_geometry(bridge, settlements);
  ttb::validate_track_statics(track);
  return linear_supports(geometry, bridge, track, uniform_sleepers(bridge, track));
}

std::vector<SleeperSeat> model_sleepers(const ttb::ModelTables& T) {
  std::vector<SleeperSeat> out;
  out.reserve(T.track.seats.size());
  for (const RailSeat& seat : T.track.seats)
    out.push_back(
        {T.rail_x0 + T.rail_h * static_cast<double>(seat.rail_node / ttb::kRailDofsPerNode),
         seat.ballast < 0});
  return out;
}

SeatSupports settlement_seats(const ttb::BridgeParams& bridge, const ttb::TrackParams& track,
                              std::span<const SleeperSeat> sleepers,
                              std::span<const ttb::SupportSettlement> settlements) {
  SettlementProfile geometry = deck_geometry(bridge, settlements);
  ttb::validate_track_statics(track);
  validate_sleepers(sleepers);
  return seats_on(geometry, bridge, track, sleepers);
}

SettlementProfile solve_settlement(const ttb::BridgeParams& bridge, const ttb::TrackParams& track,
                                   std::span<const SleeperSeat> sleepers,
                                   std::span<const ttb::SupportSettlement> settlements,
                                   const SettlementOptions& options) {
  SettlementProfile geometry = deck_geometry(bridge, settlements);
  ttb::validate_track_statics(track);
  validate_sleepers(sleepers);
  const double EI = track.rail.youngs_modulus * track.rail.second_moment;
  std::vector<double> xs;
  for (const SleeperSeat& seat : sleepers) xs.push_back(seat.x);

  switch (options.model) {
    case SupportModel::kDeck: {
      // No rail solve: a mesh of the sleepers only so that x_min()/x_max() bound the model.
      RailSolution extent(EI, xs, std::vector<double>(xs.size(), 0.0),
                          std::vector<double>(xs.size(), 0.0));
      return std::move(geometry).with_rail(std::move(extent), std::move(xs), SupportModel::kDeck);
    }
    case SupportModel::kLinear: {
      // The settlement-only solve (no dead weight: linear superposition makes it exact), and
      // the seat forces F = F_dead + k_s (w − b): the dead-load forces of the unsettled track
      // plus the settlement part of the bonded springs.
      const RailSupports sup = linear_supports(geometry, bridge, track, sleepers);
      RailSolution rail = solve_rail_on_supports(EI, sup, {}, options);
      const SettlementProfile flat = deck_geometry(bridge, {});
      SeatState st = solve_rail_on_seats(EI, seats_on(flat, bridge, track, sleepers),
                                         rail_weight(track), {}, false, options)
                         .seats;
      for (std::size_t i = 0; i < xs.size(); ++i)
        st.seat_force[i] += sup.stiffness[i] * (rail.deflection(xs[i]) - sup.base[i]);
      return std::move(geometry).with_rail(std::move(rail), std::move(xs), SupportModel::kLinear,
                                           std::move(st));
    }
    case SupportModel::kUnilateral:
      break;
  }
  // Settled and unsettled track under dead weight; the profile is their difference (the
  // reference line: the rail as laid on the unsettled structure, docs/model.md).
  const SettlementProfile flat = deck_geometry(bridge, {});
  const double q = rail_weight(track);
  SeatSolution settled =
      solve_rail_on_seats(EI, seats_on(geometry, bridge, track, sleepers), q, {}, true, options);
  const SeatSolution reference =
      solve_rail_on_seats(EI, seats_on(flat, bridge, track, sleepers), q, {}, true, options);
  const std::size_t nn = settled.rail.node_x().size();
  std::vector<double> w(nn), theta(nn);
  for (std::size_t a = 0; a < nn; ++a) {
    w[a] = settled.rail.node_w()[a] - reference.rail.node_w()[a];
    theta[a] = settled.rail.node_theta()[a] - reference.rail.node_theta()[a];
  }
  RailSolution rail(EI, settled.rail.node_x(), std::move(w), std::move(theta));
  return std::move(geometry).with_rail(std::move(rail), std::move(xs), SupportModel::kUnilateral,
                                       std::move(settled.seats));
}

SettlementProfile solve_settlement(const ttb::BridgeParams& bridge, const ttb::TrackParams& track,
                                   std::span<const ttb::SupportSettlement> settlements,
                                   const SettlementOptions& options) {
  validate_settlements(bridge, settlements);
  return solve_settlement(bridge, track, uniform_sleepers(bridge, track), settlements, options);
}

double SettlementProfile::rail_moment(double x_m) const {
  if (model_ == SupportModel::kDeck) return std::numeric_limits<double>::quiet_NaN();
  return rail_.moment(x_m);
}

}  // namespace ttb::irregularity
