// The command line as farm scripts see it: help texts, exit codes, JSON log lines.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "support/testing.h"

using namespace skelseg::testing;

namespace {
// The JSON log lines of a command's output (lines that start with '{').
std::vector<nlohmann::json> json_lines(const std::string& output) {
  std::vector<nlohmann::json> out;
  std::istringstream in(output);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] == '{') out.push_back(nlohmann::json::parse(line));
  return out;
}
}  // namespace

TEST(Cli, HelpForEverySubcommand) {
  auto top = run_skelseg({"--help"});
  EXPECT_EQ(top.exit_code, 0) << top.output;
  for (const char* sub : {"synth", "fuse", "run"}) {
    EXPECT_NE(top.output.find(sub), std::string::npos) << sub << " missing from --help";
    auto r = run_skelseg({sub, "--help"});
    EXPECT_EQ(r.exit_code, 0) << sub << ": " << r.output;
    EXPECT_NE(r.output.find("--"), std::string::npos) << r.output;
  }
}

TEST(Cli, UsageErrorsExitWithTwo) {
  EXPECT_EQ(run_skelseg({}).exit_code, 2);
  EXPECT_EQ(run_skelseg({"nonsense"}).exit_code, 2);
  EXPECT_EQ(run_skelseg({"synth", "--out", "/tmp/x", "--toy", "fish"}).exit_code, 2);
}

TEST(Cli, SynthRefusesNonEmptyFolderAndLogsJson) {
  ScratchDir dir("cli-synth");
  write_text(dir / "scan" / "stale.txt", "x");
  auto r = run_skelseg({"--log-format", "json", "synth", "--out", (dir / "scan").string(), "--cameras", "24",
                        "--width", "64", "--height", "48"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  auto lines = json_lines(r.output);
  ASSERT_EQ(lines.size(), 1u) << r.output;
  EXPECT_EQ(lines[0]["event"], "bad_input");
  EXPECT_EQ(lines[0]["level"], "error");
  EXPECT_NE(lines[0]["msg"].get<std::string>().find("not empty"), std::string::npos);
}

TEST(Cli, SynthBadOptionNamesIt) {
  ScratchDir dir("cli-synth-bad");
  auto r = run_skelseg({"synth", "--out", (dir / "scan").string(), "--cameras", "5"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cameras"), std::string::npos) << r.output;
}

TEST(Cli, SynthBadGirthNamesIt) {
  ScratchDir dir("cli-synth-girth");
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--girth", "2.5"}, std::vector<std::string>{"--girth", "0.5"},
        std::vector<std::string>{"--toy", "quadruped", "--girth", "1.2"}}) {
    std::vector<std::string> args = {"synth", "--out", (dir / "scan").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    auto r = run_skelseg(args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("girth"), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "scan" / "scan.json"));
  }
}

namespace {

// issue 26 item 2: a --cache folder that is not there yet is made (with its parents), as
// ccache makes its own; one that cannot be a folder is refused, naming it, exit 2.
TEST(Cli, RunMakesAMissingCacheAndRefusesAFileAsOne) {
  ScratchDir dir("cli-cache");
  const std::string scan = (repo_dir() / "data" / "sample" / "scan").string();
  const std::string annotations = scan + "/annotations.json";
  const auto fresh = dir / "farm" / "cache";
  const auto made = run_skelseg({"run", "--scan", scan, "--annotations", annotations, "--out",
                                 (dir / "out").string(), "--cache", fresh.string()});
  EXPECT_EQ(made.exit_code, 0) << made.output;
  EXPECT_TRUE(std::filesystem::is_directory(fresh / "objects"));
  write_text(dir / "not_a_folder", "x");
  const auto refused = run_skelseg({"run", "--scan", scan, "--annotations", annotations, "--out",
                                    (dir / "out2").string(), "--cache", (dir / "not_a_folder").string()});
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("not_a_folder"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("cache path is not a directory"), std::string::npos) << refused.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out2"));
}

}  // namespace

namespace {

// issue 26 item 3: an unknown subcommand or option is named (with the nearest valid one
// when it is a likely typo), exit 2, before CLI11 complains about what it then misses.
TEST(Cli, UnknownSubcommandsAndOptionsAreNamed) {
  auto r = run_skelseg({"frobnicate"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown subcommand \"frobnicate\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("run, capture"), std::string::npos) << r.output;
  r = run_skelseg({"runn", "--scan", "x"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("(did you mean \"run\"?)"), std::string::npos) << r.output;
  r = run_skelseg({"run", "--bogus", "x", "--scan", "a"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("skelseg run: unknown option --bogus"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("--annotations is required"), std::string::npos) << r.output;
  r = run_skelseg({"run", "--scn=a"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown option --scn (did you mean --scan?)"), std::string::npos) << r.output;
  r = run_skelseg({"farm", "slurn"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("skelseg farm: unknown subcommand \"slurn\" (did you mean \"slurm\"?)"), std::string::npos)
      << r.output;
  // A global option before the subcommand, and a value that looks like a subcommand, are not flagged.
  r = run_skelseg({"--log-level", "warn", "config"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = run_shell((skelseg_binary().parent_path() / "skelsegd").string() + " --spol x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("skelsegd: unknown option --spol (did you mean --spool?)"), std::string::npos) << r.output;
}

}  // namespace
