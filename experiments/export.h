#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace geo {

/// `geodesic export`: the trajectory of the run labelled `label` of a result document as CSV, for
/// controllers and spreadsheets. One header line, then one line per sample:
///
///     t,q_<j1>,...,q_<jn>,qd_<j1>,...,qd_<jn>,qdd_<j1>,...,qdd_<jn>
///
/// with the joint names <j> of the result's `joint_names` (0..n-1 when it has not n of them;
/// a name with a comma, a quote or a line break is quoted as RFC 4180 says). Numbers are written
/// %.17g, so that reading them back gives the result's doubles exactly; a non-finite value (null
/// in the result) is written `nan`. Lines end with "\n".
/// Throws std::invalid_argument, with a message that names what is wrong, when `result` is not a
/// result document, has no run `label` (the message lists the labels), or that run carries no
/// trajectory (it did not converge, or the result was written without trajectories) or a
/// malformed one.
std::string trajectory_csv(const nlohmann::json& result, const std::string& label);

}  // namespace geo
