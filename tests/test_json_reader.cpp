#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"

#include <gtest/gtest.h>

#include "skelseg/core/error.h"
#include "support/testing.h"

using skelseg::InputError;
using skelseg::JsonRef;

namespace {
using skelseg::testing::error_of;
}  // namespace

TEST(JsonReader, NamesFileAndPointerOfBadField) {
  auto j = nlohmann::json::parse(R"({"skeleton": {"nodes": {"l_elbow": {"radius": -0.01}}}})");
  JsonRef root(j, "annotations.json");
  std::string e = error_of([&] { root["skeleton"]["nodes"]["l_elbow"]["radius"].positive(); });
  EXPECT_EQ(e, "annotations.json:/skeleton/nodes/l_elbow/radius: expected a positive number, got -0.01");
}

TEST(JsonReader, MissingAndUnknownFields) {
  auto j = nlohmann::json::parse(R"({"a": {"b": 1, "c/d": 2}})");
  JsonRef root(j, "f.json");
  EXPECT_EQ(error_of([&] { root["a"]["x"]; }), "f.json:/a/x: required field is missing");
  EXPECT_NE(error_of([&] { root["a"].only_keys({"b"}); }).find("f.json:/a/c~1d: unknown field"),
            std::string::npos);
}

TEST(JsonReader, RejectsNonOrthonormalRotation) {
  auto j = nlohmann::json::parse("[1,0,0,0, 0,2,0,0, 0,0,1,0, 0,0,0,1]");
  EXPECT_NE(error_of([&] { JsonRef(j, "s.json", "/pose").rigid_transform(); }).find("not orthonormal"),
            std::string::npos);
  auto k = nlohmann::json::parse("[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,1,1]");
  EXPECT_NE(error_of([&] { JsonRef(k, "s.json", "/pose").rigid_transform(); }).find("last row"),
            std::string::npos);
  auto m = nlohmann::json::parse("[-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]");
  EXPECT_NE(error_of([&] { JsonRef(m, "s.json").rigid_transform(); }).find("reflection"),
            std::string::npos);
}

TEST(JsonReader, IntegersAndNumbers) {
  auto j = nlohmann::json::parse(R"({"n": 3.0, "f": 3.5, "s": "x"})");
  JsonRef root(j, "f.json");
  EXPECT_EQ(root["n"].integer(), 3);
  EXPECT_NE(error_of([&] { root["f"].integer(); }).find("whole number"), std::string::npos);
  EXPECT_NE(error_of([&] { root["s"].number(); }).find("expected a number, got the string"),
            std::string::npos);
}

TEST(JsonReader, FileErrors) {
  EXPECT_NE(error_of([] { skelseg::read_json_file("/nonexistent/x.json"); }).find("does not exist"),
            std::string::npos);
}

// int_of/ints_of: what artifact deserializers read integers with (cache entries are outside
// data). nlohmann's get<int>() casts a float out of range (undefined) or wraps a big integer.
TEST(IntOf, TakesIntegersInRangeAndRefusesTheRest) {
  using nlohmann::json;
  EXPECT_EQ(skelseg::int_of<int>(json(-7)), -7);
  EXPECT_EQ(skelseg::int_of<size_t>(json(uint64_t(1) << 40)), size_t(1) << 40);
  EXPECT_EQ(skelseg::ints_of<int>(json::parse("[0, 1, 2147483647]")), (std::vector<int>{0, 1, 2147483647}));
  EXPECT_THROW(skelseg::int_of<int>(json::parse("2147483648")), std::out_of_range);
  EXPECT_THROW(skelseg::int_of<int>(json::parse("5555555555555555555555555555")), std::out_of_range);  // a float
  EXPECT_THROW(skelseg::int_of<int>(json::parse("2.5")), std::out_of_range);
  EXPECT_THROW(skelseg::int_of<size_t>(json(-1)), std::out_of_range);
  EXPECT_THROW(skelseg::int_of<int>(json("3")), std::out_of_range);
  EXPECT_THROW(skelseg::ints_of<int>(json::parse("{\"a\": 1}")), std::out_of_range);
}
