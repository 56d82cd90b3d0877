// The result files' text (experiments/json_text.h): the same JSON as json::dump, one scalar
// array per line.
#include "experiments/json_text.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace {

using nlohmann::json;

// Without arrays of scalars the text is exactly json::dump(1)'s.
TEST(FormatJson, EqualsDumpOneWithoutScalarArrays) {
  const json value = {{"name", "paper \"3R\"\n"},
                      {"code_version", "3d2e8c9"},
                      {"empty_object", json::object()},
                      {"empty_array", json::array()},
                      {"nested", {{"a", 1}, {"b", {{"c", nullptr}, {"d", true}}}}},
                      {"objects", json::array({{{"x", 1.5}}, {{"y", -2}}})}};
  EXPECT_EQ(geo::format_json(value), value.dump(1));
}

// A trajectory's rows are one line each, and the values read back bit for bit, the extreme
// doubles included.
TEST(FormatJson, ScalarArraysOnOneLineAndRoundTrip) {
  const double tiny = std::numeric_limits<double>::denorm_min();
  const double huge = std::numeric_limits<double>::max();
  const json value = {{"trajectory",
                       {{"t", {0.0, 0.5, 1.0}},
                        {"q", {{0.1, 1.0 / 3.0, -2.5e-300}, {tiny, huge, -0.0}}},
                        {"names", {"shoulder", "elbow"}}}},
                      {"nan_is_null", std::nan("")}};
  const std::string text = geo::format_json(value);
  EXPECT_NE(text.find("\n  \"t\": [0.0, 0.5, 1.0]\n }"), std::string::npos) << text;
  EXPECT_NE(text.find("\n   [0.1, 0.3333333333333333, -2.5e-300],\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\"names\": [\"shoulder\", \"elbow\"]"), std::string::npos) << text;
  const json back = json::parse(text);
  EXPECT_EQ(back["trajectory"], value["trajectory"]);
  EXPECT_EQ(back["trajectory"]["q"][1][0].get<double>(), tiny);
  EXPECT_EQ(back["trajectory"]["q"][1][1].get<double>(), huge);
  EXPECT_TRUE(std::signbit(back["trajectory"]["q"][1][2].get<double>()));
  EXPECT_TRUE(back["nan_is_null"].is_null());
  EXPECT_EQ(back.dump(), value.dump());
}

// Invalid UTF-8 is refused as json::dump refuses it, not written.
TEST(FormatJson, RefusesInvalidUtf8LikeDump) {
  const json value = {{"label", std::string("bad \xff byte")}};
  EXPECT_THROW(value.dump(1), json::type_error);
  EXPECT_THROW(geo::format_json(value), json::type_error);
}

}  // namespace
