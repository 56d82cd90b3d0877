// `import geodesic`: the workbench from Python (docs/python.md). A thin layer over the library the
// command line uses: configs are dicts converted to the JSON the CLI reads (so validation, error
// messages and results are the CLI's), results come back as dicts whose trajectories are NumPy
// arrays. Invalid input raises ValueError with the CLI's message, `field.path: what is wrong`.
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "core/params.h"
#include "experiments/experiment.h"
#include "experiments/inspect.h"
#include "metrics/metric.h"
#include "robots/robot_model.h"

namespace py = pybind11;
using nlohmann::json;

namespace {

// ---- dict <-> JSON ----------------------------------------------------------------------------

/// A Python value as JSON: dict (str keys), list, tuple, str, bool, int, float, None, and anything
/// with tolist() (NumPy arrays and scalars). `path` names the value in the ValueError otherwise.
json to_json(const py::handle& value, const std::string& path) {
  if (value.is_none()) return nullptr;
  // bool before int: Python's bool is an int.
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) {
    try {
      return value.cast<long long>();
    } catch (const py::cast_error&) {
      throw geo::ConfigError(path, "integer out of range");
    }
  }
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::dict>(value)) {
    json out = json::object();
    for (const auto& [key, item] : value.cast<py::dict>()) {
      if (!py::isinstance<py::str>(key)) {
        throw geo::ConfigError(path, "expected string keys, got " +
                                         std::string(py::str(py::type::of(key).attr("__name__"))));
      }
      const std::string name = key.cast<std::string>();
      out[name] = to_json(item, path.empty() ? name : path + "." + name);
    }
    return out;
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    json out = json::array();
    size_t i = 0;
    for (const auto& item : value) {
      out.push_back(to_json(item, path + "[" + std::to_string(i++) + "]"));
    }
    return out;
  }
  if (py::hasattr(value, "tolist")) return to_json(value.attr("tolist")(), path);
  throw geo::ConfigError(path, "cannot be written as JSON: a " +
                                   std::string(py::str(py::type::of(value).attr("__name__"))));
}

/// A JSON array of numbers (or nulls, NaN then) as a 1-D float64 array, an array of such arrays of
/// one length as a 2-D one; nullopt for anything else.
std::optional<py::array_t<double>> numeric_array(const json& value) {
  if (!value.is_array() || value.empty()) return std::nullopt;
  auto number = [](const json& x, double* out) {
    if (x.is_number()) {
      *out = x.get<double>();
      return true;
    }
    if (x.is_null()) {  // a non-finite value, as the result writes it
      *out = std::nan("");
      return true;
    }
    return false;
  };
  const py::ssize_t rows = static_cast<py::ssize_t>(value.size());
  if (!value.front().is_array()) {
    py::array_t<double> out(rows);
    auto a = out.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < rows; ++i) {
      if (!number(value[static_cast<size_t>(i)], &a(i))) return std::nullopt;
    }
    return out;
  }
  const size_t cols = value.front().size();
  py::array_t<double> out({rows, static_cast<py::ssize_t>(cols)});
  auto a = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < rows; ++i) {
    const json& row = value[static_cast<size_t>(i)];
    if (!row.is_array() || row.size() != cols) return std::nullopt;
    for (size_t j = 0; j < cols; ++j) {
      if (!number(row[j], &a(i, static_cast<py::ssize_t>(j)))) return std::nullopt;
    }
  }
  return out;
}

/// JSON as Python values; with `arrays`, every numeric array below is a NumPy array.
py::object to_python(const json& value, bool arrays = false) {
  switch (value.type()) {
    case json::value_t::null:
      return py::none();
    case json::value_t::boolean:
      return py::bool_(value.get<bool>());
    case json::value_t::number_integer:
      return py::int_(value.get<long long>());
    case json::value_t::number_unsigned:
      return py::int_(value.get<unsigned long long>());
    case json::value_t::number_float:
      return py::float_(value.get<double>());
    case json::value_t::string:
      return py::str(value.get<std::string>());
    case json::value_t::array: {
      if (arrays) {
        if (auto a = numeric_array(value)) return std::move(*a);
      }
      py::list out;
      for (const json& item : value) out.append(to_python(item, arrays));
      return out;
    }
    case json::value_t::object: {
      py::dict out;
      for (const auto& [key, item] : value.items()) out[py::str(key)] = to_python(item, arrays);
      return out;
    }
    default:
      return py::none();
  }
}

/// A run of a result document as a dict, its `trajectory` as NumPy arrays.
py::dict run_to_python(const json& run) {
  py::dict out;
  for (const auto& [key, item] : run.items())
    out[py::str(key)] = to_python(item, key == "trajectory");
  return out;
}

/// A result document as a dict: each run's `trajectory` (t: (samples,), q, qd, qdd, qddd:
/// (samples, n), task: (samples, position_dim), wheels, timed.*) as NumPy arrays, the rest as
/// plain Python values.
py::dict result_to_python(const json& doc) {
  py::dict out;
  for (const auto& [key, item] : doc.items()) {
    if (key != "runs") {
      out[py::str(key)] = to_python(item);
      continue;
    }
    py::list runs;
    for (const json& run : item) runs.append(run_to_python(run));
    out["runs"] = runs;
  }
  return out;
}

// ---- errors -----------------------------------------------------------------------------------

/// Runs `body`, turning the library's invalid-input exceptions into ValueError with the message
/// the CLI prints after "error: ".
template <class Body>
auto checked(Body&& body) {
  try {
    return body();
  } catch (const geo::ConfigError& e) {
    throw py::value_error(e.what());
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
}

/// A vector argument of `n` finite values, or ValueError naming `field`.
Eigen::VectorXd vector_arg(const Eigen::VectorXd& x, int n, const char* field) {
  if (x.size() != n) {
    throw py::value_error(std::string(field) + ": expected " + std::to_string(n) + " values, got " +
                          std::to_string(x.size()));
  }
  if (!x.allFinite()) throw py::value_error(std::string(field) + ": expected finite values");
  return x;
}

// ---- the Python objects -----------------------------------------------------------------------

/// geodesic.Robot: a robot model built from the `robot` object of a config.
struct PyRobot {
  json params;
  std::string base_dir;
  std::unique_ptr<geo::RobotModel> model;

  PyRobot(const py::dict& robot, const std::string& dir) : base_dir(dir) {
    params = checked([&] { return to_json(robot, "robot"); });
    model = checked([&] {
      geo::Params p(params, "robot", nullptr);
      auto m = geo::robot_registry().find(p.string("model"), p.field("model")).make(p, base_dir);
      p.finish();
      return m;
    });
  }

  int frame_index(const py::object& frame) const {
    if (frame.is_none()) return 0;
    if (py::isinstance<py::str>(frame)) {
      const std::string name = frame.cast<std::string>();
      const int f = model->find_frame(name);
      if (f < 0) throw py::value_error("frame: no frame \"" + name + "\" on this robot");
      return f;
    }
    const int f = frame.cast<int>();
    if (f < 0 || f >= static_cast<int>(model->frames().size())) {
      throw py::value_error("frame: expected 0 to " + std::to_string(model->frames().size() - 1) +
                            ", got " + std::to_string(f));
    }
    return f;
  }
};

/// geodesic.Metric: a metric built from the `metric` object of a config on a Robot.
struct PyMetric {
  json params;
  std::shared_ptr<PyRobot> robot;  // the metric refers to *robot->model
  std::unique_ptr<geo::Metric> metric;

  PyMetric(std::shared_ptr<PyRobot> r, const py::dict& m) : robot(std::move(r)) {
    params = checked([&] { return to_json(m, "metric"); });
    metric = checked([&] {
      geo::Params p(params, "metric", nullptr);
      auto made =
          geo::metric_registry().find(p.string("type"), p.field("type")).make(p, *robot->model);
      p.finish();
      return made;
    });
  }

  int n() const { return metric->dimension(); }

  Eigen::MatrixXd G(const Eigen::VectorXd& q) const {
    Eigen::MatrixXd out(n(), n());
    metric->tensor(vector_arg(q, n(), "q"), out);
    return out;
  }

  /// The spray a = −Γ(q)(qd, qd); None where G is singular.
  std::optional<Eigen::VectorXd> acceleration(const Eigen::VectorXd& q,
                                              const Eigen::VectorXd& qd) const {
    Eigen::VectorXd a(n());
    if (!metric->acceleration(vector_arg(q, n(), "q"), vector_arg(qd, n(), "qd"), a))
      return std::nullopt;
    return a;
  }

  double speed(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
    return metric->speed(vector_arg(q, n(), "q"), vector_arg(qd, n(), "qd"));
  }

  /// `geodesic inspect` at (q, qd).
  py::dict inspect(const Eigen::VectorXd& q, const std::optional<Eigen::VectorXd>& qd) const {
    vector_arg(q, n(), "q");
    if (qd) vector_arg(*qd, n(), "qd");
    const json config = {{"robot", robot->params}, {"metric", params}};
    return to_python(checked([&] { return geo::inspect(config, robot->base_dir, q, qd); }), true)
        .cast<py::dict>();
  }
};

/// Loads and runs a config, with the GIL released around the solves. A ConfigError becomes a
/// ValueError "<field>: <message>", the field renamed by `rename` (solve's argument names), or
/// "<source>: <message>" when it names no field.
json run_config(const json& config, const std::string& base_dir, const std::string& source,
                std::string (*rename)(const std::string&)) {
  geo::Experiment experiment;
  try {
    experiment = geo::load_experiment(config, base_dir);
  } catch (const geo::ConfigError& e) {
    const std::string what = e.what();
    if (e.path().empty()) throw py::value_error(source.empty() ? what : source + ": " + what);
    const std::string field = rename ? rename(e.path()) : e.path();
    throw py::value_error(field + what.substr(e.path().size()));
  }
  py::gil_scoped_release release;
  return geo::run_experiment(experiment, {}, nullptr);
}

/// `solve`'s own names for the fields of the config it assembles.
std::string solve_field(const std::string& path) {
  const std::pair<const char*, const char*> renames[] = {
      {"start.joints", "q_start"}, {"goal.joints", "q_goal"}, {"start", "q_start"},
      {"goal", "q_goal"},          {"runs[0].", ""},          {"runs[0]", "solve"}};
  for (const auto& [from, to] : renames) {
    const std::string f(from);
    if (path.compare(0, f.size(), f) == 0 && (path.size() == f.size() || f.back() == '.' ||
                                              path[f.size()] == '.' || path[f.size()] == '['))
      return to + path.substr(f.size());
  }
  return path;
}

py::dict solve(const std::shared_ptr<PyRobot>& robot, const std::shared_ptr<PyMetric>& metric,
               const Eigen::VectorXd& q_start, const Eigen::VectorXd& q_goal, const py::dict& bvp,
               const py::object& integrator, int samples) {
  if (metric->robot != robot) throw py::value_error("metric: built on another Robot");
  const int n = robot->model->dof();
  json config = {{"name", "solve"},
                 {"robot", robot->params},
                 {"metric", metric->params},
                 {"start", {{"joints", geo::vector_json(vector_arg(q_start, n, "q_start"))}}},
                 {"goal", {{"joints", geo::vector_json(vector_arg(q_goal, n, "q_goal"))}}},
                 {"samples", samples}};
  json run = {{"label", "solve"}, {"bvp", checked([&] { return to_json(bvp, "bvp"); })}};
  if (!integrator.is_none())
    run["integrator"] = checked([&] { return to_json(integrator, "integrator"); });
  config["runs"] = json::array({run});
  const json doc = run_config(config, robot->base_dir, "", &solve_field);
  py::dict out = run_to_python(doc["runs"][0]);
  out["joint_names"] = to_python(doc["joint_names"]);
  out["reference"] = to_python(doc["reference"]);
  out["config"] = to_python(doc["config"]);
  return out;
}

}  // namespace

PYBIND11_MODULE(geodesic, m) {
  m.doc() =
      "The geodesic trajectory workbench: robots, metrics and geodesic BVPs (docs/python.md).";

  m.def(
      "run",
      [](const py::object& config, const std::string& base_dir) {
        json doc;
        std::string dir = base_dir, source;
        if (py::isinstance<py::str>(config) || py::hasattr(config, "__fspath__")) {
          source = py::str(py::module_::import("os").attr("fspath")(config));
          const auto text = py::module_::import("pathlib")
                                .attr("Path")(source)
                                .attr("read_text")()
                                .cast<std::string>();
          if (dir.empty()) dir = py::str(py::module_::import("os.path").attr("dirname")(source));
          try {
            doc = geo::parse_config(text, source);
          } catch (const geo::ConfigError& e) {
            throw py::value_error(e.path().empty() ? source + ": " + e.what() : e.what());
          }
        } else {
          doc = checked([&] { return to_json(config, ""); });
        }
        return result_to_python(run_config(doc, dir, source, nullptr));
      },
      py::arg("config"), py::arg("base_dir") = "",
      "Runs an experiment config (a dict, or the path of a JSON file) and returns its result\n"
      "document as a dict, as `geodesic run` writes it, with each run's trajectory as NumPy\n"
      "arrays: t (samples,), q, qd, qdd, qddd (samples, n), task (samples, 3). Relative file\n"
      "names in the config are resolved against base_dir (a file's folder by default). Raises\n"
      "ValueError naming the field of an invalid config.");

  py::class_<PyRobot, std::shared_ptr<PyRobot>>(m, "Robot",
                                                "A robot model from the `robot` object of a "
                                                "config, e.g. {\"model\": \"paper_arm\"}.")
      .def(py::init<const py::dict&, const std::string&>(), py::arg("params"),
           py::arg("base_dir") = "")
      .def_property_readonly("name", [](const PyRobot& r) { return std::string(r.model->name()); })
      .def_property_readonly("dof", [](const PyRobot& r) { return r.model->dof(); })
      .def_property_readonly("params", [](const PyRobot& r) { return to_python(r.params); })
      .def_property_readonly("joint_names",
                             [](const PyRobot& r) {
                               std::vector<std::string> names;
                               for (const auto& j : r.model->joints()) names.push_back(j.name);
                               return names;
                             })
      .def_property_readonly("joint_limits",
                             [](const PyRobot& r) {
                               Eigen::VectorXd lo(r.model->dof()), hi(r.model->dof());
                               for (int i = 0; i < r.model->dof(); ++i) {
                                 lo[i] = r.model->joints()[static_cast<size_t>(i)].lower;
                                 hi[i] = r.model->joints()[static_cast<size_t>(i)].upper;
                               }
                               return std::make_pair(lo, hi);
                             })
      .def_property_readonly("frames", [](const PyRobot& r) { return r.model->frames(); })
      .def(
          "position",
          [](const PyRobot& r, const Eigen::VectorXd& q, const py::object& frame) {
            const Eigen::VectorXd qv = vector_arg(q, r.model->dof(), "q");
            return Eigen::VectorXd(r.model->frame_position(qv, r.frame_index(frame)));
          },
          py::arg("q"), py::arg("frame") = py::none(),
          "The world position of a frame (index or name; the tip by default) at q.")
      .def(
          "jacobian",
          [](const PyRobot& r, const Eigen::VectorXd& q, const py::object& frame) {
            const Eigen::VectorXd qv = vector_arg(q, r.model->dof(), "q");
            return Eigen::MatrixXd(r.model->frame_jacobian(qv, r.frame_index(frame)));
          },
          py::arg("q"), py::arg("frame") = py::none(), "d position / dq at q, (position_dim, dof).")
      .def("__repr__", [](const PyRobot& r) {
        return "<geodesic.Robot " + std::string(r.model->name()) + ", " +
               std::to_string(r.model->dof()) + " joints>";
      });

  py::class_<PyMetric, std::shared_ptr<PyMetric>>(
      m, "Metric", "A metric G(q) from the `metric` object of a config, on a Robot.")
      .def(py::init<std::shared_ptr<PyRobot>, const py::dict&>(), py::arg("robot"),
           py::arg("params"))
      .def_property_readonly("name",
                             [](const PyMetric& g) { return std::string(g.metric->name()); })
      .def_property_readonly("dimension", &PyMetric::n)
      .def_property_readonly("params", [](const PyMetric& g) { return to_python(g.params); })
      .def_readonly("robot", &PyMetric::robot)
      .def("G", &PyMetric::G, py::arg("q"), "The metric tensor G(q), (n, n).")
      .def("acceleration", &PyMetric::acceleration, py::arg("q"), py::arg("qd"),
           "The geodesic spray a = -Gamma(q)(qd, qd) (docs/theory.md eq T3), (n,); None where\n"
           "G is singular.")
      .def("speed", &PyMetric::speed, py::arg("q"), py::arg("qd"), "qd^T G(q) qd.")
      .def("inspect", &PyMetric::inspect, py::arg("q"), py::arg("qd") = py::none(),
           "What `geodesic inspect` prints at (q, qd): G, eigenvalues, condition_number, frame,\n"
           "speed and acceleration.")
      .def("__repr__", [](const PyMetric& g) {
        return "<geodesic.Metric " + std::string(g.metric->name()) + " on " +
               std::string(g.robot->model->name()) + ">";
      });

  m.def("solve", &solve, py::arg("robot"), py::arg("metric"), py::arg("q_start"), py::arg("q_goal"),
        py::arg("bvp") = py::dict(py::arg("type") = "shooting"), py::arg("integrator") = py::none(),
        py::arg("samples") = 201,
        "Solves one geodesic BVP from q_start to q_goal (joint coordinates) with the BVP strategy\n"
        "`bvp` and `integrator` (as a config's runs[i].bvp and runs[i].integrator), and returns\n"
        "the run as a dict (status, message, measures, trajectory as NumPy arrays) with the\n"
        "robot's joint_names, the reference note and the config it ran. Raises ValueError\n"
        "naming the argument at fault (q_start, bvp.tol, ...).");
}
