// CTest must report a test whose SetUpTestSuite (or global environment) failed as Failed,
// not Skipped, and a test that skips on purpose as Skipped (with its reason in the output).
// Runs the probe executable (tests/support/setup_failure_probe.cpp, linked with our main
// like every test) through a real ctest with the SKIP_REGULAR_EXPRESSION this build gives
// its own tests (read from `ctest --show-only`).
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "support/testing.h"

namespace {

using skelseg::testing::run_shell;
using skelseg::testing::ScratchDir;

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string cmake_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\\' || c == '"' || c == '$') out += '\\';
    out += c;
  }
  return out + "\"";
}

// The SKIP_REGULAR_EXPRESSION CTest holds for this very test, as a CMake list.
std::string project_skip_regex() {
  auto listed = run_shell("cd " + quoted(SKELSEG_BUILD_DIR) + " && " + quoted(SKELSEG_CTEST) +
                          " --show-only=json-v1 -R SkipAccounting 2>/dev/null");
  EXPECT_EQ(listed.exit_code, 0) << listed.output;
  nlohmann::json doc = nlohmann::json::parse(listed.output, nullptr, false);
  if (!doc.is_object() || !doc.contains("tests")) return "";
  for (const auto& test : doc["tests"]) {
    for (const auto& p : test.value("properties", nlohmann::json::array())) {
      if (p.value("name", "") != "SKIP_REGULAR_EXPRESSION") continue;
      if (!p["value"].is_array()) return p["value"].get<std::string>();
      std::string list;
      for (const auto& v : p["value"]) list += (list.empty() ? "" : ";") + v.get<std::string>();
      return list;
    }
  }
  return "";
}

// Runs the probe's tests through ctest with `skip_regex`; test name -> "Passed", "Failed", ...
std::map<std::string, std::string> ctest_outcomes(const std::string& skip_regex, std::string* output,
                                                  const std::string& probe = SKELSEG_SETUP_FAILURE_PROBE) {
  ScratchDir dir("skip-accounting");
  const std::map<std::string, std::string> filters = {
      {"broken_setup", "BrokenSetUp.*"}, {"throwing_setup", "ThrowingSetUp.*"},
      {"real_skip", "RealSkip.*"},
      {"passing", "Passing.*"}, {"broken_environment", "Passing.*"}};
  std::string file;
  for (const auto& [name, filter] : filters) {
    file += "add_test(" + name + " " + cmake_string(probe) + " " +
            cmake_string("--gtest_filter=" + filter) + ")\n";
    file += "set_tests_properties(" + name + " PROPERTIES SKIP_REGULAR_EXPRESSION " + cmake_string(skip_regex);
    if (name == "broken_environment") file += " ENVIRONMENT SKELSEG_PROBE_BROKEN_ENVIRONMENT=1";
    file += ")\n";
  }
  skelseg::testing::write_text(dir / "CTestTestfile.cmake", file);
  auto run = run_shell("cd " + quoted(dir.path().string()) + " && " + quoted(SKELSEG_CTEST) + " -V");
  *output = run.output;
  std::map<std::string, std::string> outcomes;
  static const std::regex line(R"(Test +#\d+: (\w+) \.+\s*\**(\w+))");
  for (std::sregex_iterator it(run.output.begin(), run.output.end(), line), end; it != end; ++it) {
    outcomes[(*it)[1]] = (*it)[2];
  }
  return outcomes;
}

TEST(SkipAccounting, FailedSetUpTestSuiteFailsInCTestAndRealSkipsStaySkipped) {
  const std::string regex = project_skip_regex();
  ASSERT_FALSE(regex.empty()) << "no SKIP_REGULAR_EXPRESSION found for this test in " << SKELSEG_BUILD_DIR;
  std::string output;
  auto outcomes = ctest_outcomes(regex, &output);
  EXPECT_EQ(outcomes["broken_setup"], "Failed") << output;
  EXPECT_EQ(outcomes["throwing_setup"], "Failed") << output;
  EXPECT_EQ(outcomes["broken_environment"], "Failed") << output;
  EXPECT_EQ(outcomes["real_skip"], "Skipped") << output;
  EXPECT_EQ(outcomes["passing"], "Passed") << output;
  // The reason of a real skip is in the test's output.
  EXPECT_NE(output.find("probe: a tool is missing"), std::string::npos) << output;
}

// Our printer must not print "[  SKIPPED ]" (what CTest's skip regex matches) for a broken
// suite, and must print it for a real skip.
TEST(SkipAccounting, BrokenSetUpPrintsNoSkippedMarker) {
  auto run = run_shell(quoted(SKELSEG_SETUP_FAILURE_PROBE) + " --gtest_filter=BrokenSetUp.*:Passing.*");
  EXPECT_NE(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output.find("[  SKIPPED ]"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("[  FAILED  ] BrokenSetUp.NeverRuns not run: SetUpTestSuite failed"), std::string::npos)
      << run.output;
  auto skip = run_shell(quoted(SKELSEG_SETUP_FAILURE_PROBE) + " --gtest_filter=RealSkip.*");
  EXPECT_EQ(skip.exit_code, 0) << skip.output;
  EXPECT_NE(skip.output.find("[  SKIPPED ] RealSkip.Skipped"), std::string::npos) << skip.output;
}

// The hazard itself, so this suite can tell: the same probe with GoogleTest's own main
// shows a broken SetUpTestSuite as Skipped in CTest.
TEST(SkipAccounting, PlainGtestMainHidesBrokenSetUp) {
  std::string output;
  auto outcomes = ctest_outcomes(project_skip_regex(), &output, SKELSEG_SETUP_FAILURE_PROBE_PLAIN);
  EXPECT_EQ(outcomes["broken_setup"], "Skipped") << output;
}

// With CI=true a skip not allowed in the allow-list fails the run (scripts/check_skips.sh),
// naming the test and its reason; an allowed one, or any skip outside CI, passes. Run on a
// real ctest of the probe: a GoogleTest skip and a script's SKIP_RETURN_CODE.
TEST(SkipAccounting, CiFailsOnASkipItDoesNotAllow) {
  ScratchDir dir("skip-check");
  const std::string probe = cmake_string(SKELSEG_SETUP_FAILURE_PROBE);
  skelseg::testing::write_text(
      dir / "CTestTestfile.cmake",
      "add_test(real_skip " + probe + " --gtest_filter=RealSkip.*)\n"
      "set_tests_properties(real_skip PROPERTIES SKIP_REGULAR_EXPRESSION " + cmake_string(project_skip_regex()) + ")\n"
      "add_test(no_tool bash -c \"echo no frobnicator on this machine; exit 77\")\n"
      "set_tests_properties(no_tool PROPERTIES SKIP_RETURN_CODE 77)\n"
      "add_test(passing " + probe + " --gtest_filter=Passing.*)\n");
  const std::string d = quoted(dir.path().string());
  auto ran = run_shell("cd " + d + " && " + quoted(SKELSEG_CTEST) + " > ctest-output.txt 2>&1");
  ASSERT_EQ(ran.exit_code, 0) << ran.output;
  const std::string script = quoted((skelseg::testing::repo_dir() / "scripts" / "check_skips.sh").string());
  auto check = [&](const std::string& ci, const std::string& allowed) {
    skelseg::testing::write_text(dir / "allowed.txt", "# allowed here\n" + allowed);
    return run_shell("CI=" + ci + " SKELSEG_ALLOWED_SKIPS=" + quoted((dir / "allowed.txt").string()) + " bash " +
                     script + " release " + d + " 2>&1");
  };

  auto none_allowed = check("true", "");
  EXPECT_EQ(none_allowed.exit_code, 1) << none_allowed.output;
  EXPECT_NE(none_allowed.output.find("real_skip: probe: a tool is missing"), std::string::npos) << none_allowed.output;
  EXPECT_NE(none_allowed.output.find("no_tool: no frobnicator on this machine"), std::string::npos)
      << none_allowed.output;
  EXPECT_EQ(none_allowed.output.find("passing"), std::string::npos) << none_allowed.output;

  auto one_allowed = check("true", "release real_skip opt-in\n");
  EXPECT_EQ(one_allowed.exit_code, 1) << one_allowed.output;
  EXPECT_NE(one_allowed.output.find("NOT ALLOWED IN CI (release): no_tool"), std::string::npos) << one_allowed.output;
  EXPECT_EQ(one_allowed.output.find("NOT ALLOWED IN CI (release): real_skip"), std::string::npos)
      << one_allowed.output;

  auto both_allowed = check("true", "release real_skip opt-in\n* no_tool any build\n");
  EXPECT_EQ(both_allowed.exit_code, 0) << both_allowed.output;
  // Allowed for another build only: still a failure in this one.
  auto other_build = check("true", "asan real_skip opt-in\n* no_tool any build\n");
  EXPECT_EQ(other_build.exit_code, 1) << other_build.output;
  // Outside CI a skip stays a skip, and is still listed with its reason.
  auto local = check("false", "");
  EXPECT_EQ(local.exit_code, 0) << local.output;
  EXPECT_NE(local.output.find("no_tool: no frobnicator on this machine"), std::string::npos) << local.output;
}

#if defined(SKELSEG_SANITIZER_BUILD) || defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitizerBuild = true;
#else
constexpr bool kSanitizerBuild = false;
#endif

// The committed allow-list names only tests that exist, each with a reason.
TEST(SkipAccounting, AllowedSkipsNameRealTestsWithAReason) {
  const std::string text = skelseg::testing::read_text(skelseg::testing::repo_dir() / "tests" / "allowed_skips.txt");
  auto listed = run_shell("cd " + quoted(SKELSEG_BUILD_DIR) + " && " + quoted(SKELSEG_CTEST) + " -N 2>/dev/null");
  std::istringstream lines(text);
  std::string line;
  int entries = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string kind, name, reason;
    words >> kind >> name >> reason;
    EXPECT_TRUE(kind == "*" || kind == "release" || kind == "asan" || kind == "tsan") << line;
    EXPECT_FALSE(reason.empty()) << "no reason given: " << line;
    // Entries for this kind of build (or any) name a test this build has.
    if (kind == "*" || (kind == "release") == !kSanitizerBuild) {
      EXPECT_NE(listed.output.find(": " + name + "\n"), std::string::npos) << "no such test: " << line;
    }
    ++entries;
  }
  EXPECT_GT(entries, 0);
}

}  // namespace
