#pragma once

#include <istream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace geo {

/// The p-th percentile (0 <= p <= 100) of `values` by linear interpolation between closest ranks
/// (numpy's default): position p/100 · (n - 1) in the sorted values. Sorts `values` in place.
/// NaN when `values` is empty.
double batch_percentile(std::vector<double>& values, double p);

/// The reason a closed_form_note gives, without its numbers, so that notes that differ only in
/// where or by how much group together: the text before the first " at t = ", with every number
/// (a digit run with sign, decimals and exponent, not part of a name such as q3) replaced by '#'
/// and runs of blanks collapsed; a list of numbers ("(# # #)", "#, #") is one '#', with no blank
/// inside brackets; "(none)" for an empty note. "joint 2 leaves its limits by 0.1 at
/// t = 0.35" → "joint # leaves its limits by #".
std::string closed_form_reason(const std::string& note);

/// Markdown-safe text for a table cell or a heading: '|' → "\|", a newline → the two characters
/// "\n" (and '\r' → "\r"), any other control character → a space, '<' → "&lt;" (no HTML), so
/// that a label, name or message cannot end a cell, start a row or heading, or open a tag.
std::string markdown_escape(const std::string& text);

/// Reads a `geodesic batch` JSON Lines file — a header line {"batch": {...}}, then one line per
/// problem × run — streaming it (memory: a few numbers per problem × run, nothing kept of a
/// line's arrays or messages), validates it and summarises it per run label:
///   {"source", "name", "code_version", "machine", "created", "metric", "config_digest",
///    "closed_form_applies", "problems", "runs": [label...],
///    "pairs_expected" (problems × runs), "pairs_found", "truncated_last_line" (line number or
///    null: an unterminated last line that is not JSON, as an interrupted batch leaves, is
///    skipped and reported here),
///    "closed_form": {"problems_with", "problems_without", "problems_mixed" (runs disagree),
///                    "problems_unseen", "notes": [{"reason", "closed_form", "problems",
///                    "example", "example_problem"}...] (by problem: each problem's note from the
///                    first line seen, by closed_form_reason, most frequent first)} or null
///                    when closed_form_applies is false,
///    "labels": [{"label", "found", "missing", "missing_first" (the smallest few missing ids),
///                "converged", "success_rate", "failures": {status: count} (every status but
///                converged), "auto_attempts": {strategy: count},
///                "not_solved" (no_geodesic lines of runtime_s 0: refused unsolved),
///                "runtime_ms": {"p50", "p90", "p99", "max"}, "runtime_total_s",
///                "throughput_per_s" (lines timed / total runtime) — over the lines but the
///                not_solved ones,
///                "reference_error": {"count", "p50", "p90", "p99", "max"} (finite errors of the
///                converged runs),
///                "closed_form": {"pairs", "converged", "success_rate", "within_1e-8",
///                   "false_converged", "false_converged_first", "unverified",
///                   "pairs_without", "no_geodesic_without"} (only when closed_form_applies)}
///               ...]}.
/// auto_attempts counts the lines' auto_attempt (a strategy's name, or an integer as text).
/// A false converged run converged on a pair without a closed form, or with a reference_error
/// above 1e-6 or null (not finite); an unverified one converged on a pair with a closed form but
/// carries no reference_error. no_geodesic_without counts the status no_geodesic, the right
/// answer, on the pairs without a closed form. Statistics of an empty set are null.
/// Throws std::invalid_argument "SOURCE:LINE: what is wrong" when a line is not JSON, not an
/// object, lacks a field or has one of the wrong type, names a label not in the header's runs or
/// a problem id outside 0..problems-1, repeats a problem × label, or when the header is missing
/// or appears twice.
nlohmann::json batch_summary(std::istream& in, const std::string& source);

/// batch_summary as Markdown (`geodesic report FILE.jsonl`): a heading with the batch's name,
/// code version, machine and creation time; the problem count and lines found of expected; a
/// table of the runs (found, converged, success rate, runtime percentiles in ms, problems per
/// second of solve time), one of failure counts by status, one of reference_error percentiles of
/// the converged runs, and when closed_form_applies the closed-form split (success rate on the
/// pairs with a closed form, within 1e-8, false converged with the first problem ids) and the
/// closed-form notes by reason. Every label, name and message goes through markdown_escape.
/// Numbers are %.3g; rates are percentages with one decimal.
std::string batch_report_markdown(std::istream& in, const std::string& source);

/// The Markdown of a summary made by batch_summary.
std::string batch_report_markdown(const nlohmann::json& summary);

}  // namespace geo
