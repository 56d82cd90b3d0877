#include "experiments/reference.h"

#include <algorithm>
#include <cstddef>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "metrics/metric.h"
#include "robots/robot_model.h"
#include "solvers/bvp_solver.h"
#include "solvers/integrator.h"

namespace geo {

// The tables. Every row is {name, meaning, default} (results: {name, meaning}); a meaning is
// Markdown inline text (`code`), and a `|` in it is escaped where Markdown needs it.

const std::vector<ParamDoc>& experiment_fields() {
  static const std::vector<ParamDoc> fields{
      {"name", "experiment name, also the default result file name (a plain file name)",
       "required"},
      {"description", "why the experiment exists", "\"\""},
      {"robot", "a robot object, `{\"model\": \"<name>\", ...}`: its other keys are the model's",
       "required"},
      {"metric",
       "a metric object, `{\"type\": \"<name>\", ...}`: the experiment's metric (the default of "
       "every run, and the reference's); its other keys are the metric's",
       "required"},
      {"measure_metrics",
       "`[{\"type\": ...}, ...]`: every run is also measured under each of these "
       "(`\"<type>.length\"`, `\"<type>.energy\"`, `\"<type>.speed_variation\"`)",
       "none"},
      {"start, goal",
       "`{\"joints\": [...]}`; `{\"position\": [...], \"frame\": \"<name>\", \"seed\": [...], <IK "
       "branch>}`; or `{\"pose\": {\"position\": [...], \"rpy\": [r, p, y]}, \"frame\", "
       "\"seed\"}` (R = Rz Ry Rx, as URDF; or `\"quaternion\": [x, y, z, w]` for `rpy`). "
       "Closed-form models solve IK on their branch (the robot's `start.<branch>` keys); "
       "multibody robots by damped least squares within the joint limits from `seed` (the "
       "start: from the neutral configuration; the goal: from the start), and a failure names "
       "the residual. An IK goal's revolute angles are moved by multiples of 2π to the "
       "equivalent nearest the start (within the limits); joint goals are used as given",
       "required"},
      {"samples",
       "evenly spaced points of t ∈ [0, 1] in the result, 2 to 100001; samples × stored runs × "
       "values per sample at most 3·10⁶ (README, Bounds)",
       "201"},
      {"on_no_geodesic",
       "`\"skip\"`: a run of a pair with no smooth geodesic (docs/theory.md §13) ends "
       "`no_geodesic` unsolved; `\"solve\"`: it is solved and still ends `no_geodesic`, with the "
       "solver's verdict in the message",
       "\"skip\""},
      {"problems",
       "`geodesic batch` only, instead of `start` and `goal`: random pairs or a file of them "
       "(docs/batch.md)",
       ""},
      {"via",
       "`[{\"joints\": [...]} | {\"position\": [...], ...} | {\"pose\": ...}, ...]` (at most 100; "
       "IK seeded from the previous point): every run passes these in order, each leg its own "
       "BVP, the legs timed in proportion to their lengths (docs/theory.md eq T15: constant "
       "speed, least total energy of the chain); a via point that repeats its neighbour, is out "
       "of reach, outside the limits or where the metric is singular is refused",
       "none"},
      {"join",
       "`\"C0\"`; `\"C1\"` is refused: geodesic legs through given via points cannot join with a "
       "continuous velocity (docs/theory.md §10)",
       "\"C0\""},
      {"timing",
       "`{\"duration\": T}` or `{\"max_velocity\": [n], \"max_acceleration\": [n]}` (null: no "
       "limit; max_velocity defaults to the model's velocity limits): every plan also in "
       "seconds, scaled to the tightest limit (eq T16)",
       "none"},
      {"runs", "the runs, at least one, each an object with the keys `runs[i].…` below",
       "required"},
      {"runs[i].label", "unique name of the run", "required"},
      {"runs[i].metric", "the metric object this run plans with, instead of the experiment's",
       "the experiment's `metric`"},
      {"runs[i].bvp",
       "a BVP strategy object, `{\"type\": \"<name>\", ...}`: its other keys are the strategy's",
       "required, unless `baseline`"},
      {"runs[i].bvp.initial_guess",
       "shooting and collocation: the first guess (docs/theory.md §11): `\"joint_line\"`, "
       "`\"task_line\"` (the tip's straight line through IK, q̇ = J⁺Δp; for the arc-length "
       "metric of a square arm the geodesic itself), or a vector, q̇(0)",
       "\"joint_line\""},
      {"runs[i].integrator",
       "an integrator object, `{\"type\": \"<name>\", ...}`: its other keys are the "
       "integrator's (collocation takes none)",
       "{\"type\": \"rk4\"}"},
      {"runs[i].baseline.kind",
       "instead of `bvp` and `integrator`: a baseline planner, `\"joint_linear\"` (q0 + t Δq), "
       "`\"quintic\"` (q0 + Δq (10t³ − 15t⁴ + 6t⁵): zero boundary velocity and acceleration), "
       "`\"cartesian_line\"` (IK along the straight segment of the tip's position, on the "
       "start's IK branch; as many joints as position coordinates), `\"pose_line\"` (IK along "
       "the position segment with the slerp of the orientation; 6 joints) or `\"paper_split\"` "
       "(`paper_mobile_manipulator` only: the paper's way — platform by eq 14, arm by eq 19, "
       "planned apart, the wheel plan then driven through a real drive; endpoints must satisfy "
       "eq 14's tie X cos Φ + Y sin Φ = 0; status `misses_goal` when the real drive ends "
       "elsewhere); measured like a solve",
       "none"},
      {"runs[i].baseline.wheel_metric",
       "`paper_split` only: the platform's metric, `\"paper_wheel\"` (eq 16) or "
       "`\"wheel_arc_length\"`",
       "\"paper_wheel\""},
      {"runs[i].constraint",
       "on a robot with a differential-drive base (`mobile`, `paper_mobile_manipulator`): "
       "`\"no_slip\"` plans the least-energy motion that never moves sideways (docs/theory.md §9; "
       "shooting on the normal extremals, or collocation), `\"none\"` a base that may slide (the "
       "plain geodesic). Baselines interpolate and take `\"none\"`; a robot without a drive base "
       "only `\"none\"`",
       "`\"no_slip\"` on a drive base, else `\"none\"`"},
      {"runs[i].repeat",
       "times the solve is run and timed (same inputs; the results must be identical), 1 to "
       "1000: `runtime_s` is the median",
       "1"},
      {"runs[i].trajectory",
       "whether the result stores the run's trajectory (its measures are always written); "
       "refused in `geodesic batch`, which has its own `trajectories`",
       "true; false for runs expanded from a sweep"},
      {"runs[i].sweep",
       "`{\"<path>\": [values], ...}`, paths into the run starting `bvp.` or `integrator.` "
       "(`\"integrator.steps\": [25, 50, 100]`); lists of equal length are zipped into one run "
       "per value, labelled `\"<label> steps=25\"` (several: `\"<label> atol=1e-12, "
       "rtol=1e-10\"`); at most 1000 values per list and 10000 runs after expansion; the "
       "recorded config lists the expanded runs",
       "none"},
  };
  return fields;
}

const std::vector<FieldDoc>& result_fields() {
  static const std::vector<FieldDoc> fields{
      {"name", "the experiment's name"},
      {"config", "the config as read, every default filled in, sweeps expanded"},
      {"code_version, machine, created",
       "`git describe` of the build; OS, CPU and cores; the ISO 8601 UTC time of the run"},
      {"joint_names, q_start, q_goal", "the robot's joints and the resolved endpoints"},
      {"reference",
       "when the experiment's metric has straight task-line geodesics (arc length with as many "
       "joints as position coordinates, unregularised) the cartesian line through IK is the "
       "exact geodesic, and for the pose metric of a 6-joint arm the pose line (docs/theory.md "
       "eq T8): its name; otherwise `\"none: <reason>\"`"},
      {"runs[i].label, runs[i].metric", "the run's label and the metric it planned with"},
      {"runs[i].status",
       "how the run ended, one of the statuses below; every value core/status.cc names"},
      {"runs[i].message",
       "what happened, in one line (`Ipopt: Solve_Succeeded after 3 iterations, max defect "
       "1e-16`)"},
      {"runs[i].runtime_s, runs[i].runtime_samples_s",
       "the wall time of the solve: the median of the repeats, and each repeat's"},
      {"runs[i].iterations", "Newton's or Ipopt's iterations"},
      {"runs[i].rhs_evaluations",
       "the geodesic right-hand sides (collocation: metric evaluations); the final sampling pass "
       "is not counted"},
      {"runs[i].initial_velocity", "q̇(0) of the solution"},
      {"runs[i].statistics",
       "the strategy's and integrator's counters. Shooting: `integrations`, `integrator_steps`, "
       "`jacobian_evaluations`, `error_test_failures`, `nonlinear_solver_failures` (CVODE's "
       "counters, summed over the solve), `segments`, `max_continuity_defect`. Collocation: "
       "`nodes`, `variables`, `constraints`, `jacobian_nonzeros`, `max_defect`, `objective`, "
       "`ipopt_iterations`, …; `auto`: `auto_attempt`; `paper_split`: `real_end_error`, "
       "`planned_platform_slip` (its eq-14 plan's own sideways motion)"},
      {"runs[i].measures",
       "docs/theory.md §8, the rows `measures.…` below; `null` (with `trajectory`) when the run "
       "could not be sampled: no NaN is ever written"},
      {"runs[i].measures.boundary_error",
       "max |q(1) − q_goal| (0 by construction for collocation, whose end nodes are fixed)"},
      {"runs[i].measures.reference_error, runs[i].measures.reference_qd_error",
       "with a `reference`: the max over samples and joints of |q − q_ref| and the same for q̇; "
       "a run planned with another metric (`runs[i].metric`) reports them as "
       "`reference_distance` and `reference_qd_distance`, its distance from that geodesic"},
      {"runs[i].measures.straightness",
       "the max distance of the task path from the segment joining its ends"},
      {"runs[i].measures.length, runs[i].measures.energy",
       "∫ √(q̇ᵀGq̇) dt and ∫ q̇ᵀGq̇ dt by composite Simpson over the samples, under the run's "
       "metric"},
      {"runs[i].measures.speed_variation", "(max − min)/mean of q̇ᵀGq̇"},
      {"runs[i].measures.max_jerk", "max |d³q/dt³|"},
      {"runs[i].measures.<type>.length, <type>.energy, <type>.speed_variation",
       "the same under each metric of `measure_metrics`"},
      {"runs[i].measures.nonholonomic_end_error, runs[i].measures.nonholonomic_max_deviation",
       "`differential_drive`: the distance between where the real drive goes (integrating Ẋ = "
       "−(r/2)(ωr + ωl) sin Φ, …) and eq 14's platform point, at t = 1 and at worst"},
      {"runs[i].measures.slip, max_slip_speed, base_travel, slip_per_travel",
       "on a robot with a drive base (experiments/drive_measures.h): ∫|a(q)q̇| dt, its largest "
       "rate, ∫|(Ẋ, Ẏ)| dt, and their ratio"},
      {"runs[i].measures.base_energy, arm_energy, coupling_energy",
       "on a robot with a drive base: the platform block, the arm block and the cross terms of "
       "∫ q̇ᵀGq̇ under the run's metric"},
      {"runs[i].measures.max_wheel_speed, drive_end_error, drive_max_deviation",
       "on a robot with a drive base: the largest wheel rate, and where a real unicycle given "
       "the plan's forward speed and turn rate goes, against the plan's X, Y (at the end and "
       "at worst)"},
      {"runs[i].constraint", "on a robot with a drive base: `\"no_slip\"` or `\"none\"`"},
      {"runs[i].baseline",
       "baseline runs: the `kind`; they have 0 iterations and 0 right-hand sides, and "
       "`runtime_s` is the time to compute the plan at the samples"},
      {"runs[i].legs",
       "with `via`, one per leg: `status`, `message`, `iterations`, `boundary_error`, `length`, "
       "`t_start`, `t_end`, `velocity_jump` (max |Δq̇| at its end, the C0 corner)"},
      {"runs[i].timing",
       "with `timing`: `{\"duration_s\", \"limiting\", \"max_velocity_ratio\", "
       "\"max_acceleration_ratio\"}`"},
      {"runs[i].sweep_of, runs[i].sweep",
       "runs expanded from a sweep: the label swept and the values (`{\"steps\": 25}`)"},
      {"runs[i].trajectory",
       "row i of each matrix is the value at `t[i]`: `t`, `q`, `qd`, `qdd`, `qddd`, `task` (the "
       "task point: the end effector, or the platform's (X, Y)). Shooting: `q`, `qd` are the "
       "ODE state (between RK4 steps, the cubic Hermite interpolant of the step ends; CVODE's "
       "own interpolant), `qdd` the geodesic acceleration there, and `qddd` the exact "
       "derivative of the acceleration along the flow, ∂a/∂q q̇ + ∂a/∂q̇ a, not a finite "
       "difference. Collocation: the scheme's own interpolant (Hermite–Simpson: q the cubic "
       "Hermite of (q, q̇) at the nodes, q̇ the cubic Hermite of (q̇, q̈), q̈ and q⃛ its "
       "derivatives)"},
      {"runs[i].trajectory.wheels", "on a robot with a drive base: the wheel angles (θr, θl)"},
      {"runs[i].trajectory.timed",
       "with `timing`: `{\"time_s\", \"qd\", \"qdd\", \"qddd\"}` per second (q is unchanged)"},
  };
  return fields;
}

namespace {

/// The meaning of each status, by its name in core/status.cc. A status without a row here is
/// listed with an empty meaning, and tests/test_reference.cc fails.
const std::vector<std::pair<std::string_view, std::string_view>>& status_meanings() {
  static const std::vector<std::pair<std::string_view, std::string_view>> meanings{
      {"not_run", "the solver has not been called"},
      {"converged", "the boundary conditions are met within `tol` and every check passed"},
      {"max_iterations", "the iteration cap (`max_iterations`, `max_steps`) was reached first"},
      {"integration_failed",
       "a step failed or overflowed; CVODE's flag is named, e.g. `CV_TOO_MUCH_WORK`"},
      {"singular_metric", "G became singular (below `singular_rcond`) along the trajectory"},
      {"singular_jacobian", "the shooting Jacobian lost rank: a conjugate point"},
      {"stalled",
       "no decrease: the line search found no step that lowers the residual, or Ipopt's "
       "restoration failed or its steps became too small (with joint limits the message says "
       "when they may be the cause)"},
      {"invalid_input", "the problem or the options break a stated rule"},
      {"inaccurate",
       "the boundary conditions are met, but the speed q̇ᵀGq̇, constant on an exact geodesic, "
       "drifted by more than `speed_tol` — for collocation, over the nodes, which also catches a "
       "grid straddling the singular set — or Ipopt stopped at an acceptable level"},
      {"joint_limits_violated",
       "a plan by a strategy that cannot impose the robot's joint limits leaves them; the "
       "message says which joint, by how much and when"},
      {"misses_goal", "the paper's split plan, executed by a real drive, ends away from q_goal"},
      {"no_geodesic",
       "no smooth geodesic joins the endpoints, proved by the closed form's absence: for "
       "arc-length metrics on robots with as many joints as position coordinates and "
       "closed-form IK, the straight task segment leaves the workspace, crosses the singular set "
       "or ends on another IK branch (docs/theory.md §13); not solved unless `on_no_geodesic` "
       "is `\"solve\"`"},
      {"time_limit", "the run's wall-time limit (`max_time_s`) ran out first"},
      {"infeasible",
       "the optimiser found no point meeting the constraints (collocation: joint limits that cut "
       "the collocated geodesic; the message says so)"},
  };
  return meanings;
}

// ---------------------------------------------------------------------------------------------
// Text layout.

/// Columns a UTF-8 string takes on a terminal: one per code point, none for continuation bytes
/// and combining marks (U+0300 … U+036F: the dots of q̇, q̈).
std::size_t display_width(std::string_view s) {
  std::size_t width = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if ((c & 0xC0) == 0x80) continue;
    if (c == 0xCC ||
        (c == 0xCD && i + 1 < s.size() && static_cast<unsigned char>(s[i + 1]) <= 0xAF)) {
      continue;
    }
    ++width;
  }
  return width;
}

/// `text` broken at spaces into lines of at most `width` columns (a longer word stands alone).
std::vector<std::string> wrap(const std::string& text, std::size_t width) {
  std::vector<std::string> lines;
  std::istringstream words(text);
  std::string word, line;
  std::size_t line_width = 0;
  while (words >> word) {
    const std::size_t w = display_width(word);
    if (!line.empty() && line_width + 1 + w > width) {
      lines.push_back(line);
      line.clear();
      line_width = 0;
    }
    if (!line.empty()) {
      line += ' ';
      ++line_width;
    }
    line += word;
    line_width += w;
  }
  if (!line.empty() || lines.empty()) lines.push_back(line);
  return lines;
}

/// One row: `name` at `indent`, `text` wrapped from column `column` to `width` (on the next line
/// when the name reaches the column).
void text_row(std::ostream& out, std::size_t indent, const std::string& name, std::size_t column,
              const std::string& text, std::size_t width) {
  const std::size_t name_end = indent + display_width(name);
  const std::vector<std::string> lines = wrap(text, width > column + 20 ? width - column : 20);
  out << std::string(indent, ' ') << name;
  std::size_t first = 0;
  if (name_end + 2 <= column) {
    out << std::string(column - name_end, ' ') << lines[0];
    first = 1;
  }
  out << '\n';
  for (std::size_t i = first; i < lines.size(); ++i) {
    out << std::string(column, ' ') << lines[i] << '\n';
  }
}

std::string with_default(const std::string& meaning, const std::string& default_value) {
  if (default_value.empty()) return meaning;
  if (default_value == "required") return meaning + " (required)";
  return meaning + " (default: " + default_value + ")";
}

template <class RegistryT>
std::size_t longest_name(const RegistryT& registry) {
  std::size_t longest = 0;
  for (const auto& entry : registry.entries())
    longest = std::max(longest, display_width(entry.name));
  return longest;
}

template <class RegistryT>
void text_registry(std::ostream& out, const RegistryT& registry, const char* heading,
                   std::size_t column, std::size_t width) {
  out << heading << ":\n";
  for (const auto& entry : registry.entries()) {
    text_row(out, 2, entry.name, column, entry.description, width);
    for (const ParamDoc& p : entry.params) {
      text_row(out, 6, p.name, column, with_default(p.meaning, p.default_value), width);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Markdown.

/// A table cell: `|` escaped, as GitHub's tables need (inside code spans too).
std::string cell(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

/// A name column: each of the comma-separated keys in code, words (`any key of the file`) as
/// they are.
std::string name_cell(const std::string& names) {
  std::string out;
  std::size_t from = 0;
  while (from <= names.size()) {
    std::size_t to = names.find(", ", from);
    if (to == std::string::npos) to = names.size();
    const std::string key = names.substr(from, to - from);
    if (!out.empty()) out += ", ";
    out += key.find(' ') == std::string::npos ? "`" + key + "`" : key;
    from = to + 2;
  }
  return cell(out);
}

/// A default: JSON literals in code, words as they are.
std::string default_cell(const std::string& value) {
  if (value.empty()) return "";
  const nlohmann::json parsed = nlohmann::json::parse(value, nullptr, /*allow_exceptions=*/false);
  return cell(parsed.is_discarded() ? value : "`" + value + "`");
}

void markdown_params(std::ostream& out, const std::vector<ParamDoc>& params, const char* key) {
  out << "| " << key << " | meaning | default |\n|---|---|---|\n";
  for (const ParamDoc& p : params) {
    out << "| " << name_cell(p.name) << " | " << cell(p.meaning) << " | "
        << default_cell(p.default_value) << " |\n";
  }
}

template <class RegistryT>
void markdown_registry(std::ostream& out, const RegistryT& registry, const char* heading,
                       const char* intro) {
  out << "\n## " << heading << "\n\n" << intro << "\n";
  for (const auto& entry : registry.entries()) {
    out << "\n### `" << entry.name << "`\n\n" << entry.description << ".\n";
    if (entry.params.empty()) {
      out << "\nNo parameters.\n";
    } else {
      out << '\n';
      markdown_params(out, entry.params, "key");
    }
  }
}

constexpr const char* kResultSkeleton = R"json({
  "name": "paper_3r",
  "config": {"...": "the config as read, every default filled in, sweeps expanded"},
  "code_version": "git describe of the build", "machine": "OS, CPU, cores", "created": "ISO 8601 UTC",
  "joint_names": [], "q_start": [], "q_goal": [],
  "reference": "cartesian_line (closed form IK along the task segment)",
                     "runs"
    : [ {
      "label" : "rk4-shooting",
      "metric" : "arc_length",
      "status" : "converged",
      "message" : "...",
      "runtime_s" : 0.0,
      "runtime_samples_s" : [0.0],
      "iterations" : 0,
      "rhs_evaluations" : 0,
      "initial_velocity" : [],
      "statistics" : {"integrator_steps" : 0, "error_test_failures" : 0, "..." : 0},
      "measures" : {
        "boundary_error" : 0,
        "reference_error" : 0,
        "reference_qd_error" : 0,
        "straightness" : 0,
        "length" : 0,
        "energy" : 0,
        "speed_variation" : 0,
        "max_jerk" : 0
      },
      "trajectory" : {"t" : [], "q" : [[]], "qd" : [[]], "qdd" : [[]], "qddd" : [[]], "task" : [[]]}
    } ]
}
)json";

}  // namespace

std::vector<StatusDoc> status_docs() {
  std::vector<StatusDoc> docs;
  // The enum's values are consecutive from 0; ToString names each and "unknown" past the last.
  for (int i = 0;; ++i) {
    const auto status = static_cast<SolveStatus>(i);
    const std::string_view name = ToString(status);
    if (name == "unknown") break;
    StatusDoc doc{status, std::string(name), ""};
    for (const auto& [key, meaning] : status_meanings()) {
      if (key == name) doc.meaning = meaning;
    }
    docs.push_back(std::move(doc));
  }
  return docs;
}

std::string reference_markdown() {
  std::ostringstream out;
  out << "# Config and result reference\n\n"
         "<!-- Generated by `geodesic list --markdown` from the registrations "
         "(robots/registry.cc, metrics/registry.cc, solvers/registry.cc) and "
         "experiments/reference.cc. Do not edit: change a table there and run "
         "`build/geodesic list --markdown > docs/reference.md`; tests/test_cli_reference.cc "
         "checks that this file is that output. -->\n\n"
         "An experiment is one JSON object (the keys below); its robot, metrics, integrators and "
         "BVP strategies are objects naming a registered part (`{\"type\": \"cvode\", \"rtol\": "
         "1e-8}`) whose other keys are that part's. Every key is checked: unknown or repeated "
         "keys, wrong types, out-of-range or non-finite values are refused with one line, "
         "`error: <field path>: <what is wrong and what is expected>`. `geodesic list` prints "
         "these tables as text; docs/extending.md shows how to add a part.\n";
  out << "\n## Experiment config\n\n";
  markdown_params(out, experiment_fields(), "field");
  markdown_registry(out, robot_registry(), "Robot models",
                    "`robot: {\"model\": \"<name>\", ...}`; every metric, integrator and strategy "
                    "works on every multibody robot.");
  markdown_registry(out, metric_registry(), "Metrics",
                    "`metric`, `runs[i].metric` and `measure_metrics[j]`: `{\"type\": \"<name>\", "
                    "...}`. A metric refuses a robot it does not fit.");
  markdown_registry(out, integrator_registry(), "Integrators",
                    "`runs[i].integrator: {\"type\": \"<name>\", ...}`, for the strategies that "
                    "integrate (not collocation).");
  markdown_registry(out, bvp_registry(), "BVP strategies",
                    "`runs[i].bvp: {\"type\": \"<name>\", ...}`. Every `tol` and `speed_tol` and "
                    "every `max_time_s` is range-checked.");
  out << "\n## Result\n\n"
         "`geodesic run` writes one JSON document, indented one space per level with each array of "
         "numbers or strings on one line (a trajectory's sample per line). Abridged:\n\n```json\n"
      << kResultSkeleton << "```\n\n| field | meaning |\n|---|---|\n";
  for (const FieldDoc& f : result_fields()) {
    out << "| " << name_cell(f.name) << " | " << cell(f.meaning) << " |\n";
  }
  out << "\nThe same config gives the same numbers (everything is deterministic, and `repeat` "
         "checks it); only `created`, the runtimes and `machine` change between runs.\n";
  out << "\n### Statuses\n\n| status | meaning |\n|---|---|\n";
  for (const StatusDoc& s : status_docs()) {
    out << "| `" << s.name << "` | " << cell(s.meaning) << " |\n";
  }
  return out.str();
}

std::string reference_text(int width) {
  const std::size_t w = static_cast<std::size_t>(std::max(width, 60));
  const std::size_t column =
      4 + std::max({longest_name(robot_registry()), longest_name(metric_registry()),
                    longest_name(integrator_registry()), longest_name(bvp_registry())});
  std::ostringstream out;
  text_registry(out, robot_registry(), "robot models", column, w);
  text_registry(out, metric_registry(), "metrics", column, w);
  text_registry(out, integrator_registry(), "integrators", column, w);
  text_registry(out, bvp_registry(), "BVP strategies", column, w);
  out << "experiment config:\n";
  for (const ParamDoc& p : experiment_fields())
    text_row(out, 2, p.name, column, with_default(p.meaning, p.default_value), w);
  out << "result fields:\n";
  for (const FieldDoc& f : result_fields()) text_row(out, 2, f.name, column, f.meaning, w);
  out << "statuses:\n";
  for (const StatusDoc& s : status_docs()) text_row(out, 2, s.name, column, s.meaning, w);
  return out.str();
}

}  // namespace geo
