#include "solvers/bvp_statistics.h"

#include <cmath>
#include <cstring>
#include <tuple>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace geo {

namespace {

/// A field of a group: its key in `statistics` (none for a nested group, whose fields are
/// written side by side with its parent's) and its member.
template <class Group, class T>
struct Field {
  const char* key;
  T Group::*member;
};

template <class Group, class T>
constexpr Field<Group, T> field(const char* key, T Group::*member) {
  return {key, member};
}

// The one table of the keys: every field of every group, by group. statistics_json() writes
// them and operator+= sums them, both from here.
template <class Group>
struct Fields;

template <>
struct Fields<ShootingStatistics> {
  using S = ShootingStatistics;
  static constexpr auto table = std::make_tuple(
      field("segments", &S::segments), field("max_continuity_defect", &S::max_continuity_defect),
      field("integrations", &S::integrations), field("integrator_steps", &S::integrator_steps),
      field("jacobian_evaluations", &S::jacobian_evaluations),
      field("error_test_failures", &S::error_test_failures),
      field("nonlinear_solver_failures", &S::nonlinear_solver_failures));
};

template <>
struct Fields<NoSlipCollocationStatistics> {
  using S = NoSlipCollocationStatistics;
  static constexpr auto table = std::make_tuple(
      field("energy", &S::energy), field("objective_evaluations", &S::objective_evaluations),
      field("gradient_evaluations", &S::gradient_evaluations),
      field("nonfinite_evaluations", &S::nonfinite_evaluations));
};

template <>
struct Fields<CollocationStatistics> {
  using S = CollocationStatistics;
  static constexpr auto table = std::make_tuple(
      field("nodes", &S::nodes), field("variables", &S::variables),
      field("constraints", &S::constraints), field("jacobian_nonzeros", &S::jacobian_nonzeros),
      field("hessian_nonzeros", &S::hessian_nonzeros), field("max_defect", &S::max_defect),
      field("objective", &S::objective), field("ipopt_iterations", &S::ipopt_iterations),
      field("ipopt_status", &S::ipopt_status),
      field("constraint_evaluations", &S::constraint_evaluations),
      field("jacobian_evaluations", &S::jacobian_evaluations),
      field("hessian_evaluations", &S::hessian_evaluations), field("speed_drift", &S::speed_drift),
      field("singular_evaluations", &S::singular_evaluations),
      field("refinements", &S::refinements), field(nullptr, &S::no_slip));
};

template <>
struct Fields<ContinuationStatistics> {
  using S = ContinuationStatistics;
  static constexpr auto table =
      std::make_tuple(field("continuation_steps", &S::continuation_steps),
                      field("rejected_steps", &S::rejected_steps), field("final_s", &S::final_s));
};

template <>
struct Fields<PaperSplitStatistics> {
  using S = PaperSplitStatistics;
  static constexpr auto table = std::make_tuple(
      field("real_end_error", &S::real_end_error),
      field("real_heading_error", &S::real_heading_error),
      field("planned_platform_slip", &S::planned_platform_slip),
      field("wheel_iterations", &S::wheel_iterations), field("arm_iterations", &S::arm_iterations));
};

template <>
struct Fields<BvpStatistics> {
  using S = BvpStatistics;
  static constexpr auto table = std::make_tuple(
      field(nullptr, &S::shooting), field(nullptr, &S::collocation),
      field(nullptr, &S::continuation), field(nullptr, &S::paper_split),
      field("error_estimate", &S::error_estimate), field("auto_attempt", &S::auto_attempt));
};

template <class T>
concept Group = requires {
  Fields<T>::table;
};

// Writing: write(key, value) for every value present, the nested groups' fields in place.
template <Group G, class Write>
void each_value(const G& group, Write& write);

template <class T, class Write>
void put(const char* key, const T& value, Write& write) {
  if constexpr (Group<T>) {
    each_value(value, write);
  } else {
    write(key, static_cast<double>(value));
  }
}

template <class T, class Write>
void put(const char* key, const std::optional<T>& value, Write& write) {
  if (value) put(key, *value, write);
}

template <Group G, class Write>
void each_value(const G& group, Write& write) {
  std::apply([&](const auto&... f) { (put(f.key, group.*f.member, write), ...); },
             Fields<G>::table);
}

// Summing: total += leg for every field; a missing optional counts as zero (T{}).
template <Group G>
void add_group(G& total, const G& leg);

template <class T>
void add(T& total, const T& leg) {
  if constexpr (Group<T>) {
    add_group(total, leg);
  } else {
    total += leg;
  }
}

template <class T>
void add(std::optional<T>& total, const std::optional<T>& leg) {
  if (!leg) return;
  if (!total) total.emplace();
  add(*total, *leg);
}

template <Group G>
void add_group(G& total, const G& leg) {
  std::apply([&](const auto&... f) { (add(total.*f.member, leg.*f.member), ...); },
             Fields<G>::table);
}

}  // namespace

BvpStatistics& BvpStatistics::operator+=(const BvpStatistics& leg) {
  add_group(*this, leg);
  return *this;
}

nlohmann::json statistics_json(const BvpStatistics& statistics) {
  // In the order of the table; a key met twice (see the header) holds the sum.
  std::vector<std::pair<const char*, double>> values;
  const auto write = [&values](const char* key, double value) {
    for (auto& [k, v] : values) {
      if (std::strcmp(k, key) == 0) {
        v += value;
        return;
      }
    }
    values.emplace_back(key, value);
  };
  each_value(statistics, write);
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [key, value] : values)
    out[key] = std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
  return out;
}

}  // namespace geo
