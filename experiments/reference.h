// The config and result reference: the experiment's own keys, the result document's fields and
// the statuses as tables (the parts' keys are their registrations', core/registry.h), printed by
// `geodesic list` as text and by `geodesic list --markdown` as docs/reference.md, which a test
// keeps identical to it (tests/test_cli_reference.cc).
#pragma once

#include <string>
#include <vector>

#include "core/registry.h"
#include "core/status.h"

namespace geo {

/// The keys of an experiment config outside its parts (`name`, `start`, `runs[i].label`, …).
const std::vector<ParamDoc>& experiment_fields();

/// One field of a result document (`runs[i].status`, `runs[i].measures.length`, …).
struct FieldDoc {
  std::string name;
  std::string meaning;
};
/// The fields of a result document, in the order they appear in it.
const std::vector<FieldDoc>& result_fields();

struct StatusDoc {
  SolveStatus status;
  std::string name;     ///< ToString(status)
  std::string meaning;  ///< empty when the status has no row in experiments/reference.cc
};
/// Every SolveStatus core/status.cc names, in the enum's order, with its meaning.
std::vector<StatusDoc> status_docs();

/// docs/reference.md: every part kind's entries with their keys, the experiment's keys, the
/// result's fields and the statuses, as Markdown.
std::string reference_markdown();

/// The same tables as plain text for a terminal `width` columns wide: names in a column,
/// meanings wrapped beside them.
std::string reference_text(int width = 100);

}  // namespace geo
