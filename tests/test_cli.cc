// End-to-end tests of the `geodesic` command line, run as a user would run it: exit codes,
// the one-line error on stderr, and files written or not.
//
// Contract: `geodesic run CONFIG --out FILE` exits 0 when every run converged, 3 when the
// experiment completed but some run did not (the result is still written), 2 on invalid input
// with exactly one stderr line `error: <field path>: <what is wrong and what is expected>` and
// nothing written.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli_test_support.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kExitOk = 0;
constexpr int kExitInvalid = 2;
constexpr int kExitNotConverged = 3;

using geo::cli_test::CliRun;
using geo::cli_test::file_names;
using geo::cli_test::read_text;
using geo::cli_test::run_geodesic;
using geo::cli_test::shell_quote;
using geo::cli_test::TempDir;
using geo::cli_test::write_text;

/// A sandbox for one test: `work` holds configs and results, `io` the captured streams, so that
/// `work` can be checked for stray files.
class Sandbox {
 public:
  Sandbox() : dir_("geo_cli_test"), work_(dir_.path() / "work"), io_(dir_.path() / "io") {
    fs::create_directories(work_);
    fs::create_directories(io_);
  }

  const fs::path& work() const { return work_; }

  fs::path write_config(const std::string& name, const std::string& text) const {
    const fs::path path = work_ / name;
    write_text(path, text);
    return path;
  }
  fs::path write_config(const std::string& name, const json& config) const {
    return write_config(name, config.dump(2));
  }

  /// Runs the geodesic binary with `args`, capturing stdout, stderr and the exit status.
  CliRun run(const std::vector<std::string>& args) const { return run_geodesic(args, io_); }

  /// Names of the files in `work`, sorted.
  std::vector<std::string> work_files() const { return file_names(work_); }

 private:
  TempDir dir_;
  fs::path work_, io_;
};

fs::path shipped_config(const std::string& name) {
  return fs::path(SOURCE_DIR) / "experiments" / "configs" / name;
}

/// The shipped paper config cut down to its first run (RK4 shooting), the base that the
/// contract tests below vary.
const json& paper_3r_config() {
  static const json config = [] {
    json c = json::parse(read_text(shipped_config("paper_3r.json")));
    c["runs"] = json::array({c["runs"][0]});
    return c;
  }();
  return config;
}

/// Asserts the invalid-input contract: exit 2, exactly one stderr line, starting "error: ".
void expect_one_error_line(const CliRun& r) {
  EXPECT_EQ(r.exit_code, kExitInvalid) << "stderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr: " << r.err;
  EXPECT_TRUE(r.err.ends_with('\n')) << "stderr: " << r.err;
  EXPECT_TRUE(r.err.starts_with("error: ")) << "stderr: " << r.err;
}

size_t rows_of_width(const json& m, size_t width) {
  if (!m.is_array()) return 0;
  for (const json& row : m) {
    if (!row.is_array() || row.size() != width) return 0;
  }
  return m.size();
}

// ---------------------------------------------------------------------------------------------
// Invalid input: one mutation of the paper_3r config each.

using Mutation = std::function<void(json&)>;

/// A string that the test replaces, quotes included, by `BadInput::literal` in the config text:
/// how values JSON cannot hold (1e999, NaN) get into a config.
constexpr const char* kLiteralMarker = "@literal@";

struct BadInput {
  std::string name;
  Mutation mutate;
  std::vector<std::string> expected;  // substrings of the error line
  std::string literal = "";           // replaces the quoted kLiteralMarker when set
  std::function<std::string(std::string)> edit_text = nullptr;  // applied to the config text
};

void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

Mutation set(const std::string& pointer, json value) {
  return [pointer, value](json& c) { c[json::json_pointer(pointer)] = value; };
}

Mutation erase(const std::string& pointer) {
  return [pointer](json& c) {
    const json::json_pointer p(pointer);
    c.at(p.parent_pointer()).erase(p.back());
  };
}

Mutation both(Mutation first, Mutation second) {
  return [first, second](json& c) {
    first(c);
    second(c);
  };
}

Mutation add_second_run(json run) {
  return [run](json& c) { c["runs"].push_back(run); };
}

json run_labelled(const std::string& label) {
  json run = paper_3r_config()["runs"][0];
  run["label"] = label;
  return run;
}

const Mutation kNoChange = [](json&) {};

/// example-robot-data's Panda, as the built-in panda names it.
constexpr const char* kPandaUrdf =
    "package://example-robot-data/robots/panda_description/urdf/panda.urdf";

/// The paper config's endpoints as 3 joint values each (its own IK solution), for robots that
/// need joint endpoints of another length.
std::string to_joints(std::string text) {
  json c = json::parse(text);
  c["start"] = {{"joints", {0.036230, 0.509484, 0.787968}}};
  c["goal"] = {{"joints", {0.207950, 0.566151, 0.895163}}};
  return c.dump(2);
}

class RejectsInvalidInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(RejectsInvalidInput, ExitsTwoWithOneErrorLineAndWritesNothing) {
  const BadInput& c = GetParam();
  json config = paper_3r_config();
  c.mutate(config);
  std::string text = config.dump(2);
  if (!c.literal.empty()) {
    const std::string marker = std::string("\"") + kLiteralMarker + "\"";
    const size_t at = text.find(marker);
    ASSERT_NE(at, std::string::npos) << "the mutation must place the literal marker";
    text.replace(at, marker.size(), c.literal);
  }
  if (c.edit_text) text = c.edit_text(text);

  Sandbox box;
  const fs::path config_path = box.write_config("config.json", text);
  const fs::path out = box.work() / "result.json";
  const CliRun r = box.run({"run", config_path.string(), "--out", out.string()});

  expect_one_error_line(r);
  for (const std::string& s : c.expected) {
    EXPECT_NE(r.err.find(s), std::string::npos) << "expected \"" << s << "\" in: " << r.err;
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(box.work_files(), std::vector<std::string>{"config.json"})
      << "nothing but the config may be left in the result's directory";
}

const BadInput kBadInputs[] = {
    // Not JSON at all.
    {"truncated_json",
     kNoChange,
     {"malformed JSON"},
     "",
     [](std::string t) { return t.substr(0, t.size() / 2); }},
    {"nan_literal", set("/robot/d", kLiteralMarker), {"malformed JSON"}, "NaN"},
    {"root_not_object",
     [](json& c) { c = json::array(); },
     {"config.json: expected an object, got array"}},

    // Unknown names: the message lists the valid ones.
    {"unknown_robot_model",
     set("/robot/model", "puma"),
     {"robot.model: unknown robot model \"puma\"; expected \"urdf\", \"dh\", \"chain\", "
      "\"puma560\""}},
    {"unknown_metric",
     set("/metric/type", "riemann"),
     {"metric.type: unknown metric \"riemann\"; expected \"arc_length\""}},
    {"unknown_integrator",
     set("/runs/0/integrator/type", "euler"),
     {"runs[0].integrator.type: unknown integrator \"euler\"; expected \"rk4\""}},
    {"unknown_bvp_strategy",
     set("/runs/0/bvp/type", "multiple_shooting"),
     {"runs[0].bvp.type: unknown BVP strategy \"multiple_shooting\"; expected \"collocation\", "
      "\"shooting\", \"continuation\" or \"auto\""}},
    {"unknown_arkode_table",
     set("/runs/0/integrator", json{{"type", "arkode"}, {"table", "runge_kutta_9"}}),
     {"runs[0].integrator.table: unknown value \"runge_kutta_9\"", "verner_8_5_6"}},
    {"auto_given_an_option_it_does_not_take",
     set("/runs/0/bvp", json{{"type", "auto"}, {"segments", 4}}),
     {"runs[0].bvp.segments: unknown field; accepted here:", "max_time_s", "tol"}},
    {"unknown_jacobian",
     set("/runs/0/bvp/jacobian", "broyden"),
     {"runs[0].bvp.jacobian: unknown value \"broyden\"; expected \"variational\" or "
      "\"finite_difference\""}},
    {"unknown_elbow_branch",
     set("/start/elbow", "sideways"),
     {"start.elbow: unknown value \"sideways\"; expected \"up\" or \"down\""}},

    // Missing fields.
    {"missing_name", erase("/name"), {"name: required field is missing"}},
    {"missing_robot", erase("/robot"), {"robot: required field is missing"}},
    {"missing_robot_model", erase("/robot/model"), {"robot.model: required field is missing"}},
    {"missing_metric", erase("/metric"), {"metric: required field is missing"}},
    {"missing_metric_type", erase("/metric/type"), {"metric.type: required field is missing"}},
    {"missing_start", erase("/start"), {"start: required field is missing"}},
    {"missing_goal", erase("/goal"), {"goal: required field is missing"}},
    {"start_without_joints_or_position",
     set("/start", json::object()),
     {"start: expected joints (radians), position or pose"}},
    {"missing_runs", erase("/runs"), {"runs: required field is missing"}},
    {"missing_run_label", erase("/runs/0/label"), {"runs[0].label: required field is missing"}},
    {"missing_run_bvp", erase("/runs/0/bvp"), {"runs[0].bvp: required field is missing"}},
    {"missing_bvp_type",
     erase("/runs/0/bvp/type"),
     {"runs[0].bvp.type: required field is missing"}},
    {"missing_integrator_type",
     erase("/runs/0/integrator/type"),
     {"runs[0].integrator.type: required field is missing"}},

    // Empty or mistyped values.
    {"empty_runs", set("/runs", json::array()), {"runs: expected at least one run"}},
    {"runs_not_array", set("/runs", json::object()), {"runs: expected an array, got object"}},
    {"empty_name", set("/name", ""), {"name: expected letters, digits"}},
    {"name_is_a_path",
     set("/name", "../escaped"),
     {"name: expected letters, digits, '_', '-' or '.' (not first), got \"../escaped\""}},
    {"duplicate_key",
     set("/samples", kLiteralMarker),
     {"samples: appears twice"},
     "201, \"samples\": 3"},
    {"huge_unsigned_steps",
     set("/runs/0/integrator/steps", kLiteralMarker),
     {"runs[0].integrator.steps: expected an integer in [1, ", "got 18446744073709551615"},
     "18446744073709551615"},
    {"robot_not_object",
     set("/robot", "paper_mobile_3r"),
     {"robot: expected an object, got string"}},
    {"integrator_not_object",
     set("/runs/0/integrator", json::array()),
     {"runs[0].integrator: expected an object, got array"}},
    {"samples_not_integer", set("/samples", 100.5), {"samples: expected an integer"}},
    {"position_item_not_number",
     set("/start/position/1", "0.04"),
     {"start.position[1]: expected a number, got string"}},

    // Wrong vector sizes.
    {"start_joints_size",
     set("/start", {{"joints", {0.1, 0.2}}}),
     {"start.joints: expected 3 values, got 2"}},
    {"start_position_size",
     set("/start/position", {1.1, 0.0}),
     {"start.position: expected 3 values, got 2"}},
    {"goal_position_size",
     set("/goal/position", {0.9, 0.2, 1.5, 0.0}),
     {"goal.position: expected 3 values, got 4"}},
    {"initial_velocity_size",
     set("/runs/0/bvp/initial_velocity", {0.1, 0.2}),
     {"runs[0].bvp.initial_velocity: expected 3 values, got 2"}},

    // Non-finite numbers: 1e999 is valid JSON syntax that overflows a double; the error names
    // the field that holds it.
    {"non_finite_robot_d", set("/robot/d", kLiteralMarker), {"robot.d"}, "1e999"},
    {"non_finite_position",
     set("/start/position/0", kLiteralMarker),
     {"start.position[0]"},
     "-1e999"},

    // Non-positive steps and samples, and other out-of-range numbers.
    {"zero_steps",
     set("/runs/0/integrator/steps", 0),
     {"runs[0].integrator.steps: expected an integer in [1, ", "got 0"}},
    {"negative_steps",
     set("/runs/0/integrator/steps", -400),
     {"runs[0].integrator.steps: expected an integer in [1, ", "got -400"}},
    {"zero_samples", set("/samples", 0), {"samples: expected an integer in [2, ", "got 0"}},
    {"one_sample", set("/samples", 1), {"samples: expected an integer in [2, ", "got 1"}},
    {"zero_tol",
     set("/runs/0/bvp/tol", 0.0),
     {"runs[0].bvp.tol: expected a number in [1e-15, 0.01], got 0"}},
    {"negative_tol",
     set("/runs/0/bvp/tol", -1e-9),
     {"runs[0].bvp.tol: expected a number in [1e-15, 0.01], got -1e-09"}},
    {"huge_tol",
     set("/runs/0/bvp/tol", 1e300),
     {"runs[0].bvp.tol: expected a number in [1e-15, 0.01], got 1e+300"}},
    {"tiny_tol",
     set("/runs/0/bvp/tol", 1e-300),
     {"runs[0].bvp.tol: expected a number in [1e-15, 0.01], got 1e-300"}},
    {"collocation_tol_above_range",
     set("/runs/0", json{{"label", "c"}, {"bvp", {{"type", "collocation"}, {"tol", 1.0}}}}),
     {"runs[0].bvp.tol: expected a number in [1e-15, 0.01], got 1"}},
    {"auto_max_time_above_a_day",
     set("/runs/0/bvp", json{{"type", "auto"}, {"max_time_s", 1e6}}),
     {"runs[0].bvp.max_time_s: expected a number in [0.001, 86400], got 1e+06"}},
    {"negative_max_iterations",
     set("/runs/0/bvp/max_iterations", -1),
     {"runs[0].bvp.max_iterations: expected an integer in [0, "}},
    {"min_step_not_below_one",
     set("/runs/0/bvp/min_step", 1.0),
     {"runs[0].bvp.min_step: expected a value in (0, 1), got 1"}},
    {"zero_link_length", set("/robot/l2", 0.0), {"robot.l2: expected a positive number, got 0"}},
    {"negative_singular_rcond",
     set("/metric/singular_rcond", -1.0),
     {"metric.singular_rcond: expected a positive number"}},

    // Positions the arm cannot reach: the message gives distance and reach. The shoulder is at
    // the origin (d = h = 0), so (5, 0, 1) is √26 = 5.09902 away.
    {"start_beyond_reach",
     set("/start/position", {5.0, 0.0, 1.0}),
     {"start.position: (5, 0, 1) is 5.09902 from the shoulder at (0, 0, 0), beyond the reach "
      "l2 + l3 = 2: out of reach"}},
    {"goal_beyond_reach",
     set("/goal/position", {0.0, 3.0, 0.0}),
     {"goal.position: (0, 3, 0) is 3 from the shoulder", "beyond the reach l2 + l3 = 2"}},
    {"goal_at_full_reach_is_singular",
     set("/goal/position", {2.0, 0.0, 0.0}),
     {"goal: the metric is singular at q = (", "no geodesic can start or end there"}},
    {"start_joints_on_singular_set",
     set("/start", {{"joints", {0.1, 0.5, 0.0}}}),
     {"start: the metric is singular"}},
    {"start_inside_inner_reach",
     both(set("/robot/l3", 0.5), set("/start/position", {0.1, 0.0, 0.0})),
     {"start.position: (0.1, 0, 0) is 0.1 from the shoulder",
      "inside the inner reach |l2 - l3| = 0.5"}},
    {"start_on_waist_axis",
     set("/start/position", {0.0, 0.0, 1.5}),
     {"start.position: (0, 0, 1.5) lies on the waist axis"}},

    // Unknown keys anywhere.
    {"unknown_top_level_key", set("/sample", 5), {"sample: unknown field; accepted here: "}},
    {"unknown_robot_key", set("/robot/length", 1.0), {"robot.length: unknown field"}},
    {"unknown_metric_key", set("/metric/weight", 1.0), {"metric.weight: unknown field"}},
    {"unknown_start_key", set("/start/elbw", "up"), {"start.elbw: unknown field"}},
    {"unknown_goal_key", set("/goal/orientation", {0, 0, 0}), {"goal.orientation: unknown field"}},
    {"elbow_with_joints",
     set("/start", {{"joints", {0.1, 0.2, 0.3}}, {"elbow", "up"}}),
     {"start.elbow: unknown field"}},
    {"unknown_run_key", set("/runs/0/comment", "x"), {"runs[0].comment: unknown field"}},
    {"unknown_second_run_key",
     add_second_run([] {
       json run = run_labelled("second");
       run["bvp"]["tolerance"] = 1e-9;
       return run;
     }()),
     {"runs[1].bvp.tolerance: unknown field"}},
    {"unknown_bvp_key",
     set("/runs/0/bvp/tolerance", 1e-9),
     {"runs[0].bvp.tolerance: unknown field"}},
    {"unknown_integrator_key",
     set("/runs/0/integrator/step", 10),
     {"runs[0].integrator.step: unknown field"}},
    // The list of accepted keys must name every key that is accepted, defaulted or not.
    {"unknown_run_key_lists_integrator",
     both(erase("/runs/0/integrator"), set("/runs/0/comment", "x")),
     {"runs[0].comment: unknown field; accepted here: ", "\"integrator\""}},
    {"unknown_bvp_key_lists_initial_velocity",
     set("/runs/0/bvp/tolerance", 1e-9),
     {"runs[0].bvp.tolerance: unknown field; accepted here: ", "\"initial_velocity\""}},

    // Ambiguous or duplicated.
    {"duplicate_label",
     add_second_run(run_labelled("rk4-shooting")),
     {"runs[1].label: duplicate label \"rk4-shooting\""}},
    {"start_joints_and_position",
     set("/start/joints", {0.1, 0.2, 0.3}),
     {"start: give one of joints, position or pose"}},

    // Baselines, sweeps and repeats.
    {"baseline_and_bvp",
     set("/runs/0/baseline", {{"kind", "quintic"}}),
     {"runs[0]: give either bvp or baseline, not both"}},
    {"baseline_and_integrator",
     both(erase("/runs/0/bvp"), set("/runs/0/baseline", {{"kind", "joint_linear"}})),
     {"runs[0].integrator: a baseline does not use an integrator"}},
    {"unknown_baseline_kind",
     add_second_run({{"label", "b"}, {"baseline", {{"kind", "spline"}}}}),
     {"runs[1].baseline.kind: unknown baseline \"spline\"; expected \"joint_linear\""}},
    {"sweep_path_without_prefix",
     set("/runs/0/sweep", {{"steps", {4, 8}}}),
     {"runs[0].sweep.steps: expected a dotted path starting with bvp. or integrator."}},
    {"sweep_lists_of_unequal_length",
     set("/runs/0/sweep", {{"integrator.steps", {4, 8}}, {"bvp.tol", {1e-9}}}),
     {"runs[0].sweep.integrator.steps: expected as many values as bvp.tol (1), got 2"}},
    {"sweep_empty_list",
     set("/runs/0/sweep", {{"integrator.steps", json::array()}}),
     {"runs[0].sweep.integrator.steps: expected a non-empty array of values"}},
    {"sweep_bad_value",
     set("/runs/0/sweep", {{"integrator.steps", {8, -1}}}),
     {"runs[0].sweep.integrator.steps[1]: expected an integer in [1, "}},
    {"zero_repeat",
     set("/runs/0/repeat", 0),
     {"runs[0].repeat: expected an integer in [1, ", "got 0"}},

    // Multibody robots (Pinocchio), endpoints and metrics on them.
    {"urdf_missing_file",
     set("/robot", {{"model", "urdf"}, {"file", "no_such_robot.urdf"}, {"tip", "tool0"}}),
     {"robot.file: cannot open the URDF file ", "no_such_robot.urdf"}},
    {"urdf_unknown_tip",
     set("/robot", {{"model", "urdf"}, {"file", kPandaUrdf}, {"tip", "bogus"}}),
     {"robot.tip: ", "unknown frame \"bogus\"", "panda_link0"}},
    {"urdf_unknown_base",
     set("/robot",
         {{"model", "urdf"}, {"file", kPandaUrdf}, {"tip", "panda_hand"}, {"base", "bogus"}}),
     {"robot.base: ", "\"bogus\""}},
    {"dh_unknown_link_type",
     set("/robot", {{"model", "dh"}, {"links", {json::object(), {{"type", "spherical"}}}}}),
     {"robot.links[1].type: unknown value \"spherical\"; expected \"revolute\" or "
      "\"prismatic\""}},
    {"dh_prismatic_with_d",
     set("/robot", {{"model", "dh"}, {"links", {{{"type", "prismatic"}, {"d", 0.2}}}}}),
     {"robot.links[0].d: d is the joint variable of a prismatic link"}},
    {"dh_negative_mass",
     set("/robot", {{"model", "dh"}, {"links", {{{"mass", -1.0}}}}}),
     {"robot.links[0].mass: expected a number >= 0, got -1"}},
    {"dh_inertia_not_psd",
     set("/robot", {{"model", "dh"}, {"links", {{{"inertia", {1.0, 1.0, -1.0, 0, 0, 0}}}}}}),
     {"robot.links[0].inertia: expected a positive semi-definite inertia"}},
    {"panda_joints_wrong_length",
     both(set("/robot", {{"model", "panda"}}), set("/metric", {{"type", "kinetic_energy"}})),
     {"start.joints: expected 7 values, got 3"},
     "",
     [](std::string text) { return to_joints(text); }},
    {"panda_start_outside_limits",
     both(both(set("/robot", {{"model", "panda"}}), set("/metric", {{"type", "kinetic_energy"}})),
          both(set("/start", {{"joints", {0, 0, 0, 0, 0, 1, 0}}}),
               set("/goal", {{"joints", {0, 0, 0, -1, 0, 1, 0}}}))),
     {"start: joint 3 (panda_joint4) = 0 is outside the robot's limits"}},
    {"panda_arc_length_without_regularization",
     both(set("/robot", {{"model", "panda"}}),
          both(set("/start", {{"joints", {0, 0, 0, -1, 0, 1, 0}}}),
               set("/goal", {{"joints", {0.1, 0, 0, -1, 0, 1, 0}}}))),
     {"metric.type: arc_length on panda (7 joints) is rank-deficient everywhere",
      "\"regularization\""}},
    {"panda_ik_does_not_converge",
     both(set("/robot", {{"model", "panda"}}),
          both(set("/metric", {{"type", "kinetic_energy"}}),
               both(set("/start", {{"joints", {0, 0, 0, -1, 0, 1, 0}}}),
                    set("/goal", {{"position", {3.0, 0.0, 0.5}}})))),
     {"goal.position: IK did not converge: residual "}},
    {"paper_arm_singular_start",
     both(set("/robot", {{"model", "paper_arm"}}),
          both(set("/start", {{"joints", {0.1, 0.5, 0.0}}}),
               set("/goal", {{"joints", {0.2, 0.5, 0.9}}}))),
     {"start: the metric is singular at q = "}},
    {"pose_target_on_closed_form_robot",
     set("/start", {{"pose", {{"position", {1.0, 0.0, 1.0}}, {"rpy", {0, 0, 0}}}}}),
     {"start.pose: paper_mobile_3r has no frame orientations"}},
    {"unknown_target_frame",
     set("/start/frame", "wrist"),
     {"start.frame: unknown frame \"wrist\" of paper_mobile_3r; expected \"end_effector\""}},
    {"pose_metric_on_closed_form_robot",
     set("/metric", {{"type", "pose"}}),
     {"metric.type: pose needs a multibody robot model"}},
    // Whole-body runs, via points and timing (docs/theory.md §9, §10).
    {"no_slip_without_drive_base",
     set("/runs/0/constraint", "no_slip"),
     {"runs[0].constraint: no_slip needs a robot with a differential-drive base"}},
    {"unknown_constraint",
     set("/runs/0/constraint", "holonomic"),
     {"runs[0].constraint: unknown value \"holonomic\""}},
    {"penalty_not_positive",
     both(set("/robot", {{"model", "paper_mobile_manipulator"}}),
          both(set("/metric", {{"type", "penalty"}, {"penalty", -1.0}}),
               both(set("/start", {{"joints", {0, 0.5, 0, 0.1, 0.5, 0.8}}}),
                    set("/goal", {{"joints", {0.3, 0.5, 0, 0.1, 0.5, 0.8}}})))),
     {"metric.penalty: expected a positive weight, got -1"}},
    {"penalty_without_drive_base",
     set("/metric", {{"type", "penalty"}, {"penalty", 10.0}}),
     {"metric.type: the penalty metric needs a robot with a differential-drive base"}},
    {"mobile_arm_not_multibody",
     set("/robot", {{"model", "mobile"}, {"arm", {{"model", "paper_mobile_3r"}}}}),
     {"robot.arm"}},
    {"via_repeated",
     set("/via", {{{"joints", {0.3, 0.6, 0.7}}}, {{"joints", {0.3, 0.6, 0.7}}}}),
     {"via[1]: repeats via[0]"}},
    {"via_out_of_reach",
     set("/via", {{{"position", {5.0, 0.0, 0.0}}}}),
     {"via[0].position: ", "out of reach"}},
    {"via_c1_join",
     both(set("/via", {{{"joints", {0.3, 0.6, 0.7}}}}), set("/join", "C1")),
     {"join: C1 joins of geodesic legs are over-determined"}},
    {"timing_limit_not_positive",
     set("/timing", {{"max_velocity", {1.0, 0.0, 1.0}}}),
     {"timing.max_velocity[1]: expected a positive number"}},
    {"timing_limits_wrong_length",
     set("/timing", {{"max_acceleration", {1.0, 1.0}}}),
     {"timing.max_acceleration: expected 3 values"}},
};

INSTANTIATE_TEST_SUITE_P(Cli, RejectsInvalidInput, ::testing::ValuesIn(kBadInputs),
                         [](const ::testing::TestParamInfo<BadInput>& test) {
                           return test.param.name;
                         });

TEST(CliRun, EndlessOrOversizedConfigIsRefused) {
  // /dev/zero never ends: the read stops at the size limit.
  Sandbox box;
  const CliRun endless = box.run({"run", "/dev/zero", "--out", (box.work() / "r.json").string()});
  expect_one_error_line(endless);
  EXPECT_NE(endless.err.find("/dev/zero: larger than the limit of 16 MB"), std::string::npos)
      << endless.err;
  // Nested a thousand levels deep: refused at the parse, with the file named.
  const std::string deep =
      "{\"name\": \"x\", \"robot\": " + std::string(1000, '[') + std::string(1000, ']') + "}";
  const fs::path path = box.write_config("deep.json", deep);
  const CliRun nested = box.run({"run", path.string(), "--out", (box.work() / "r.json").string()});
  expect_one_error_line(nested);
  EXPECT_NE(nested.err.find("deep.json: nested deeper than 64 levels"), std::string::npos)
      << nested.err;
  EXPECT_FALSE(fs::exists(box.work() / "r.json"));
}

TEST(CliRun, UnwritableStandardOutputSaysWhatFailed) {
  Sandbox box;
  const fs::path config = box.write_config("c.json", paper_3r_config());
  const std::string command = shell_quote(GEODESIC_BIN) + " run " + shell_quote(config.string()) +
                              " --out - --quiet > /dev/full 2> " +
                              shell_quote((box.work() / "err").string());
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = read_text(box.work() / "err");
  EXPECT_NE(err.find("error: cannot write the result to standard output"), std::string::npos)
      << err;
}

TEST(CliRun, EchoedInputIsOneShortPrintableLine) {
  // A 100 KB label with newlines and bytes that are not UTF-8, in a field that is echoed.
  json config = paper_3r_config();
  const std::string huge = std::string(100000, 'x');
  config["robot"]["model"] = huge;
  std::string text = config.dump();
  Sandbox box;
  const fs::path path = box.write_config("c.json", text);
  const CliRun r = box.run({"run", path.string(), "--out", (box.work() / "r.json").string()});
  expect_one_error_line(r);
  EXPECT_LT(r.err.size(), 1200u);
  EXPECT_NE(r.err.find("more bytes)"), std::string::npos) << r.err.substr(0, 200);
  // Raw control and invalid bytes in a name, written as JSON escapes the parser accepts
  // (a newline) or as raw bytes JSON allows inside strings (0xFF is invalid UTF-8: the parser
  // refuses it, and its message is escaped).
  std::string bad = paper_3r_config().dump();
  bad.replace(bad.find("paper_mobile_3r"), 15, "pa\\nper\xff");
  const fs::path bad_path = box.write_config("bad.json", bad);
  const CliRun b = box.run({"run", bad_path.string(), "--out", (box.work() / "r.json").string()});
  expect_one_error_line(b);
  for (const char ch : b.err.substr(0, b.err.size() - 1)) {
    EXPECT_FALSE(static_cast<unsigned char>(ch) < 0x20) << b.err;
  }
  EXPECT_EQ(b.err.find('\xff'), std::string::npos) << b.err;
}

TEST(CliRun, MissingConfigFileIsInvalidInput) {
  Sandbox box;
  const fs::path out = box.work() / "result.json";
  const CliRun r =
      box.run({"run", (box.work() / "no_such_config.json").string(), "--out", out.string()});
  expect_one_error_line(r);
  EXPECT_NE(r.err.find("no_such_config.json: cannot open"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(box.work_files().empty());
}

// The paper's endpoints with the arm base as printed lie 2.18947 from the shoulder.
TEST(CliRun, RefusesThePaperConfigAsWritten) {
  Sandbox box;
  const fs::path out = box.work() / "result.json";
  const CliRun r =
      box.run({"run", shipped_config("paper_3r_as_written.json").string(), "--out", out.string()});
  expect_one_error_line(r);
  EXPECT_TRUE(r.err.starts_with("error: start.position: ")) << r.err;
  EXPECT_NE(r.err.find("is 2.18947 from the shoulder at (-1, 0, 1)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("beyond the reach l2 + l3 = 2: out of reach"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(box.work_files().empty());
}

// ---------------------------------------------------------------------------------------------
// Usage errors.

class RejectsBadUsage : public ::testing::TestWithParam<std::vector<std::string>> {};

TEST_P(RejectsBadUsage, ExitsTwoWithOneErrorLine) {
  Sandbox box;
  const fs::path out = box.work() / "result.json";
  std::vector<std::string> args = GetParam();
  for (std::string& a : args) {
    if (a == "CONFIG") a = shipped_config("paper_3r.json").string();
    if (a == "OUT") a = out.string();
  }
  const CliRun r = box.run(args);
  expect_one_error_line(r);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(box.work_files().empty());
}

INSTANTIATE_TEST_SUITE_P(Cli, RejectsBadUsage,
                         ::testing::Values(std::vector<std::string>{"run", "CONFIG", "--out", "OUT",
                                                                    "--bogus"},
                                           std::vector<std::string>{"run", "--out", "OUT"},
                                           std::vector<std::string>{"run", "CONFIG", "--out"},
                                           std::vector<std::string>{"frobnicate", "CONFIG"},
                                           std::vector<std::string>{}));

// ---------------------------------------------------------------------------------------------
// `geodesic list`.

TEST(CliList, DescribesEveryRegisteredPart) {
  Sandbox box;
  const CliRun r = box.run({"list"});
  EXPECT_EQ(r.exit_code, kExitOk) << r.err;
  EXPECT_EQ(r.err, "");
  for (const char* heading : {"robot models:", "metrics:", "integrators:", "BVP strategies:"}) {
    EXPECT_NE(r.out.find(std::string(heading) + "\n"), std::string::npos) << heading;
  }
  // Each entry is one line: two spaces, the name, padding, a description.
  for (const std::string name :
       {"paper_mobile_3r", "urdf", "dh", "chain", "puma560", "panda", "ur5", "paper_arm",
        "arc_length", "pose", "kinetic_energy", "rk4", "shooting"}) {
    const size_t at = r.out.find("\n  " + name + " ");
    ASSERT_NE(at, std::string::npos) << name << " not listed in:\n" << r.out;
    const size_t end = r.out.find('\n', at + 1);
    std::string description = r.out.substr(at + 3 + name.size(), end - (at + 3 + name.size()));
    description.erase(0, description.find_first_not_of(' '));
    EXPECT_GE(description.size(), 10u) << name << " has no description";
  }
}

TEST(CliInspect, PrintsTheMetricAtAState) {
  // The paper's arm (arc length, unit links) at θ = (0.3, 0.5, 0.9): G of eq (19) and the spray,
  // which keeps the end effector on a straight line (J a + J̇ q̇ = 0 is checked in the metric
  // tests; here the numbers are the CLI's own).
  Sandbox box;
  const json config = {{"robot", {{"model", "paper_mobile_3r"}, {"d", 0.0}, {"h", 0.0}}},
                       {"metric", {{"type", "arc_length"}}}};
  const fs::path path = box.write_config("config.json", config);
  const CliRun r = box.run(
      {"inspect", path.string(), "--joints", "0.3,0.5,0.9", "--velocity", "0.1, -0.2, 0.3"});
  ASSERT_EQ(r.exit_code, kExitOk) << r.err;
  const json out = json::parse(r.out);
  const double c2 = std::cos(0.5), c23 = std::cos(1.4), c3 = std::cos(0.9);
  const double expected[3][3] = {
      {(c2 + c23) * (c2 + c23), 0, 0}, {0, 2 + 2 * c3, 1 + c3}, {0, 1 + c3, 1}};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(out["G"][i][j].get<double>(), expected[i][j], 1e-14) << i << j;
    }
  }
  EXPECT_EQ(out["frame"]["name"], "end_effector");
  EXPECT_EQ(out["acceleration"].size(), 3u);
  EXPECT_GT(out["condition_number"].get<double>(), 1.0);
  const double speed = out["speed"].get<double>();
  const double v[3] = {0.1, -0.2, 0.3};
  double vGv = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) vGv += v[i] * expected[i][j] * v[j];
  EXPECT_NEAR(speed, vGv, 1e-14);

  // A configuration of the wrong length is invalid input, named by its option.
  const CliRun bad = box.run({"inspect", path.string(), "--joints", "0.3,0.5"});
  expect_one_error_line(bad);
  EXPECT_NE(bad.err.find("--joints: expected 3 values, got 2"), std::string::npos) << bad.err;
  const CliRun junk = box.run({"inspect", path.string(), "--joints", "0.3,x,1"});
  expect_one_error_line(junk);
  EXPECT_NE(junk.err.find("--joints: expected comma-separated numbers"), std::string::npos)
      << junk.err;
}

// ---------------------------------------------------------------------------------------------
// Successful and non-converged runs.

struct RunResult {
  CliRun cli;
  json doc;
  std::vector<std::string> files;
};

/// Runs `config` quietly; `doc` is the parsed result, null when none was written.
RunResult run_config(const json& config) {
  Sandbox box;
  const fs::path config_path = box.write_config("config.json", config);
  const fs::path out = box.work() / "result.json";
  RunResult rr;
  rr.cli = box.run({"run", config_path.string(), "--out", out.string(), "--quiet"});
  rr.files = box.work_files();
  if (fs::exists(out)) rr.doc = json::parse(read_text(out));
  return rr;
}

TEST(CliRun, PaperConfigConvergesToTheStraightSegment) {
  Sandbox box;
  const fs::path out = box.work() / "result.json";
  const CliRun r =
      box.run({"run", shipped_config("paper_3r.json").string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, kExitOk) << r.err;
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(box.work_files(), std::vector<std::string>{"result.json"}) << "no temp files left";
  const json doc = json::parse(read_text(out));

  for (const char* key : {"name", "config", "code_version", "machine", "created", "runs"}) {
    EXPECT_TRUE(doc.contains(key)) << key;
  }
  EXPECT_EQ(doc["name"], "paper_3r");
  // The recorded config has the defaults filled in.
  const json& config = doc["config"];
  EXPECT_EQ(config["runs"][0]["bvp"]["jacobian"], "variational");
  EXPECT_TRUE(config["runs"][0]["bvp"].contains("min_step"));
  EXPECT_EQ(config["robot"]["l2"], 1.0);
  EXPECT_EQ(config["robot"]["l3"], 1.0);
  EXPECT_TRUE(config["metric"].contains("singular_rcond"));
  EXPECT_EQ(config["samples"], 201);

  // RK4 shooting, CVODE shooting (Adams, BDF) and collocation (50 and 14 nodes): every one
  // within 1e-8 of the closed form IK(P1 + t (P2 − P1)) at every sample.
  ASSERT_EQ(doc["runs"].size(), 5u);
  EXPECT_EQ(doc["reference"], "cartesian_line (closed form IK along the task segment)");
  for (const json& each : doc["runs"]) {
    EXPECT_EQ(each["status"], "converged") << each["label"] << ": " << each["message"];
    EXPECT_LE(each["measures"]["reference_error"].get<double>(), 1e-8) << each["label"];
  }
  const json& run = doc["runs"][0];
  EXPECT_EQ(run["label"], "rk4-shooting");
  EXPECT_EQ(run["status"], "converged");
  EXPECT_TRUE(run["message"].is_string());
  EXPECT_TRUE(run["runtime_s"].is_number());
  EXPECT_GE(run["runtime_s"].get<double>(), 0.0);
  EXPECT_GT(run["iterations"].get<int>(), 0);
  EXPECT_GT(run["rhs_evaluations"].get<long>(), 0);
  for (const char* key :
       {"boundary_error", "straightness", "length", "energy", "speed_variation", "max_jerk"}) {
    EXPECT_TRUE(run["measures"][key].is_number()) << key;
  }
  // |P2 − P1| = 0.272777: the arc-length geodesic is the straight segment between them.
  EXPECT_NEAR(run["measures"]["length"].get<double>(), 0.272777, 1e-6);

  const size_t samples = 201;
  const json& traj = run["trajectory"];
  ASSERT_TRUE(traj["t"].is_array());
  EXPECT_EQ(traj["t"].size(), samples);
  EXPECT_EQ(traj["t"].front().get<double>(), 0.0);
  EXPECT_EQ(traj["t"].back().get<double>(), 1.0);
  for (const char* key : {"q", "qd", "qdd", "qddd", "task"}) {
    EXPECT_EQ(rows_of_width(traj[key], 3), samples) << key;
  }
  // The task path starts at P1 and ends at P2 (tol 1e-12 in joint space, |J| ≤ 2).
  const json& task = traj["task"];
  const json& p1 = config["start"]["position"];
  const json& p2 = config["goal"]["position"];
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(task.front()[i].get<double>(), p1[i].get<double>(), 1e-9);
    EXPECT_NEAR(task.back()[i].get<double>(), p2[i].get<double>(), 1e-9);
  }
}

TEST(CliRun, QuietSuccessPrintsNothing) {
  const RunResult rr = run_config(paper_3r_config());
  EXPECT_EQ(rr.cli.exit_code, kExitOk) << rr.cli.err;
  EXPECT_EQ(rr.cli.err, "");
  EXPECT_EQ(rr.cli.out, "");
}

TEST(CliRun, DashWritesTheResultToStandardOutput) {
  Sandbox box;
  const fs::path config = box.write_config("config.json", paper_3r_config());
  const CliRun r = box.run({"run", config.string(), "--out", "-", "--quiet"});
  EXPECT_EQ(r.exit_code, kExitOk) << r.err;
  EXPECT_EQ(r.err, "");
  const json doc = json::parse(r.out);
  EXPECT_EQ(doc["runs"][0]["status"], "converged");
  EXPECT_EQ(box.work_files(), std::vector<std::string>{"config.json"});
}

TEST(CliRun, VerboseReportsEachNewtonIteration) {
  Sandbox box;
  const fs::path config = box.write_config("config.json", paper_3r_config());
  const CliRun r =
      box.run({"run", config.string(), "--out", (box.work() / "r.json").string(), "-v"});
  EXPECT_EQ(r.exit_code, kExitOk) << r.err;
  // The paper case converges in 4 Newton iterations: iterates 0..4 are each reported.
  for (int k = 0; k <= 4; ++k) {
    EXPECT_NE(r.err.find("iteration " + std::to_string(k) + ", boundary error"), std::string::npos)
        << r.err;
  }
}

TEST(CliRun, PositionGoalIsUnwrappedTowardsTheStart) {
  // Behind the arm θ1 = atan2(y, x) jumps from +π to −π between the two endpoints; the goal is
  // the same pose with θ1 moved by 2π, so the plan is the short straight line, not a sweep.
  json config = paper_3r_config();
  config["start"] = {{"position", {-1.0, 0.05, 0.5}}};
  config["goal"] = {{"position", {-1.0, -0.05, 0.5}}};
  const RunResult rr = run_config(config);
  ASSERT_EQ(rr.cli.exit_code, kExitOk) << rr.cli.err;
  const json& run = rr.doc["runs"][0];
  EXPECT_LT(std::abs(rr.doc["q_goal"][0].get<double>() - rr.doc["q_start"][0].get<double>()),
            std::numbers::pi);
  EXPECT_NEAR(run["measures"]["length"].get<double>(), 0.1, 1e-9);
  EXPECT_LE(run["measures"]["straightness"].get<double>(), 1e-9);
}

TEST(CliRun, IterationCapExitsThreeAndStillWritesTheResult) {
  json config = paper_3r_config();
  config["runs"][0]["bvp"]["max_iterations"] = 0;
  const RunResult rr = run_config(config);
  EXPECT_EQ(rr.cli.exit_code, kExitNotConverged) << rr.cli.err;
  ASSERT_TRUE(rr.doc.is_object()) << "the result must be written";
  EXPECT_EQ(rr.files, (std::vector<std::string>{"config.json", "result.json"}));
  ASSERT_EQ(rr.doc["runs"].size(), 1u);
  EXPECT_EQ(rr.doc["runs"][0]["status"], "max_iterations");
  EXPECT_EQ(rr.doc["runs"][0]["iterations"], 0);
}

TEST(CliRun, OneRunNotConvergedAmongOthersExitsThree) {
  json config = paper_3r_config();
  json capped = run_labelled("capped");
  capped["bvp"]["max_iterations"] = 0;
  config["runs"].push_back(capped);
  const RunResult rr = run_config(config);
  EXPECT_EQ(rr.cli.exit_code, kExitNotConverged) << rr.cli.err;
  ASSERT_TRUE(rr.doc.is_object());
  ASSERT_EQ(rr.doc["runs"].size(), 2u);
  EXPECT_EQ(rr.doc["runs"][0]["label"], "rk4-shooting");
  EXPECT_EQ(rr.doc["runs"][0]["status"], "converged");
  EXPECT_EQ(rr.doc["runs"][1]["label"], "capped");
  EXPECT_EQ(rr.doc["runs"][1]["status"], "max_iterations");
}

TEST(CliRun, SameConfigGivesIdenticalTrajectories) {
  const RunResult first = run_config(paper_3r_config());
  const RunResult second = run_config(paper_3r_config());
  ASSERT_EQ(first.cli.exit_code, kExitOk) << first.cli.err;
  ASSERT_EQ(second.cli.exit_code, kExitOk) << second.cli.err;
  ASSERT_EQ(first.doc["runs"].size(), second.doc["runs"].size());
  for (size_t i = 0; i < first.doc["runs"].size(); ++i) {
    EXPECT_EQ(first.doc["runs"][i]["trajectory"], second.doc["runs"][i]["trajectory"]) << i;
    EXPECT_EQ(first.doc["runs"][i]["measures"], second.doc["runs"][i]["measures"]) << i;
  }
  EXPECT_EQ(first.doc["config"], second.doc["config"]);
}

// ---------------------------------------------------------------------------------------------
// `geodesic report`.

TEST(CliReport, TablesEveryRunOfAProducedResult) {
  Sandbox box;
  const fs::path result = box.work() / "result.json";
  const CliRun ran = box.run({"run", shipped_config("paper_3r_baselines.json").string(), "--out",
                              result.string(), "--quiet"});
  ASSERT_EQ(ran.exit_code, kExitOk) << ran.err;
  const json doc = json::parse(read_text(result));
  EXPECT_EQ(doc["reference"], "cartesian_line (closed form IK along the task segment)");
  for (const json& run : doc["runs"]) {
    EXPECT_TRUE(run["measures"]["reference_error"].is_number()) << run["label"];
    EXPECT_EQ(run["runtime_samples_s"].size(), 5u) << run["label"];
  }
  EXPECT_EQ(doc["runs"][1]["baseline"], "joint_linear");
  EXPECT_FALSE(doc["runs"][0].contains("baseline"));

  const CliRun r = box.run({"report", result.string()});
  ASSERT_EQ(r.exit_code, kExitOk) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(r.out.starts_with("## paper_3r_baselines — code ")) << r.out;
  EXPECT_NE(r.out.find(", created " + doc["created"].get<std::string>()), std::string::npos);
  EXPECT_NE(r.out.find("| label | status | metric | iterations | runtime (ms) | boundary_error | "
                       "reference_error | reference_qd_error | straightness | length | energy | "
                       "speed_variation | max_jerk |\n"),
            std::string::npos)
      << r.out;
  for (const json& run : doc["runs"]) {
    EXPECT_NE(r.out.find("\n| " + run["label"].get<std::string>() + " | converged | arc_length | "),
              std::string::npos)
        << run["label"] << " missing in:\n"
        << r.out;
  }
  // Lengths in %.6g: the straight segment is 0.272777 long.
  EXPECT_NE(r.out.find(" | 0.272777 | "), std::string::npos) << r.out;

  // Two files: one table each; --out writes the same text to a file.
  const CliRun two = box.run({"report", result.string(), result.string()});
  EXPECT_EQ(two.exit_code, kExitOk) << two.err;
  EXPECT_EQ(two.out, r.out + "\n" + r.out);
  const fs::path md = box.work() / "report.md";
  const CliRun to_file = box.run({"report", result.string(), "--out", md.string()});
  EXPECT_EQ(to_file.exit_code, kExitOk) << to_file.err;
  EXPECT_EQ(to_file.out, "");
  EXPECT_EQ(read_text(md), r.out);
}

TEST(CliReport, BadFilesExitTwoWithOneErrorLine) {
  Sandbox box;
  const fs::path config = box.write_config("config.json", paper_3r_config());
  const fs::path garbage = box.write_config("garbage.json", std::string("{\"runs\": ["));
  const fs::path not_result =
      box.write_config("other.json", std::string(R"({"name": "x", "runs": [{}]})"));
  const std::pair<fs::path, std::string> cases[] = {
      {box.work() / "missing.json", "missing.json: cannot open the result file"},
      {garbage, "garbage.json: not JSON: "},
      {not_result, "other.json: not a geodesic result: runs[0] has no label"},
      {config, "config.json: not a geodesic result: runs[0] has no status"},
  };
  for (const auto& [path, expected] : cases) {
    const CliRun r = box.run({"report", path.string()});
    expect_one_error_line(r);
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_EQ(r.out, "");
  }
}

TEST(CliRun, VerboseReportsEachRepeat) {
  json config = paper_3r_config();
  config["runs"][0]["repeat"] = 3;
  config["runs"].push_back(
      {{"label", "quintic"}, {"baseline", {{"kind", "quintic"}}}, {"repeat", 2}});
  Sandbox box;
  const fs::path path = box.write_config("config.json", config);
  const CliRun r = box.run({"run", path.string(), "--out", (box.work() / "r.json").string(), "-v"});
  EXPECT_EQ(r.exit_code, kExitOk) << r.err;
  for (const char* line : {"rk4-shooting: repeat 3/3 in ", "quintic: repeat 2/2 in ",
                           "(median of 3)", "quintic: converged in "}) {
    EXPECT_NE(r.err.find(line), std::string::npos) << line << " in:\n" << r.err;
  }
  // Newton iterations are reported for the first repeat only.
  EXPECT_EQ(r.err.find("iteration 0, boundary error"), r.err.rfind("iteration 0, boundary error"));
}

}  // namespace
