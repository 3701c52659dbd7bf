// The grainlab command line as a user meets it: unknown commands and options exit 2 with a
// message that names them, even next to --help (which would otherwise print help and succeed);
// valid uses keep their exit codes. Runs the built binary (GRAINLAB_BINARY, from CMake).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace grainlab::test {
namespace {

namespace fs = std::filesystem;

struct Result {
  int status = -1;  // exit status; -1 if killed by a signal
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// `grainlab ARGS` (ARGS as written in a shell), its exit status, standard output and error.
Result grainlab(const std::string& args) {
  const fs::path bin = GRAINLAB_BINARY;
  if (!fs::exists(bin)) ADD_FAILURE() << bin << " not built (build the grainlab target too)";
  const fs::path dir = fs::temp_directory_path() / ("grainlab_cli_usage_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path out = dir / "stdout", err = dir / "stderr";
  const std::string cmd = fmt::format("'{}' {} > '{}' 2> '{}'", bin.string(), args, out.string(), err.string());
  const int rc = std::system(cmd.c_str());
  Result r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove_all(dir);
  return r;
}

TEST(CliUsage, UnknownCommandExits2AndNamesItAndTheCommands) {
  const Result r = grainlab("nonsense");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("grainlab: unknown command 'nonsense' (commands: run, check, default, keys, templates, export, analyze; "
                       "see grainlab --help)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("subcommand is required"), std::string::npos) << r.err;
}

TEST(CliUsage, HelpOrVersionDoesNotHideAnUnknownCommand) {
  for (const char* args : {"nonsense --help", "--help nonsense", "nonsense -h", "nonsense --version"}) {
    const Result r = grainlab(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("unknown command 'nonsense'"), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(r.out, "") << args << ": no help text";
  }
}

TEST(CliUsage, UnknownOptionOfRunExits2AndNamesIt) {
  for (const char* args : {"run --frobnicate", "run scenario.toml --frobnicate=3", "run --frobnicate --help"}) {
    const Result r = grainlab(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("grainlab run: unknown option '--frobnicate' (see grainlab run --help)"), std::string::npos)
        << args << ": " << r.err;
  }
}

TEST(CliUsage, UnknownOptionOfAnalyzeExits2AndNamesIt) {
  const Result r = grainlab("analyze --tables a.csv b.csv --band-width 3");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("grainlab analyze: unknown option '--band-width' (see grainlab analyze --help)"),
            std::string::npos)
      << r.err;
}

TEST(CliUsage, UnknownTopLevelOptionExits2AndNamesIt) {
  const Result r = grainlab("--frobnicate run");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("grainlab: unknown option '--frobnicate'"), std::string::npos) << r.err;
}

TEST(CliUsage, ValidUsesAndOtherUsageErrorsAreUnchanged) {
  Result r = grainlab("--help");
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* cmd : {"run", "check", "templates", "export", "analyze"})
    EXPECT_NE(r.out.find(cmd), std::string::npos) << "grainlab --help lists " << cmd;
  for (const char* args : {"run --help", "analyze --help", "run -h"}) {
    r = grainlab(args);
    EXPECT_EQ(r.status, 0) << args << ": " << r.err;
    EXPECT_NE(r.out.find("--out"), std::string::npos) << args << ": " << r.out;
  }
  r = grainlab("--version");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("grainlab ", 0), 0u) << r.out;
  r = grainlab("check");  // the built-in default scenario
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find(": valid"), std::string::npos) << r.out;
  // CLI11's own codes for the other usage errors: no command (106), a surplus positional (109),
  // a bad value (105).
  EXPECT_EQ(grainlab("").status, 106);
  EXPECT_EQ(grainlab("run a.toml b.toml").status, 109);
  EXPECT_EQ(grainlab("export out --format pdf").status, 105);
}

TEST(CliUsage, DefaultPrintsTheBuiltInScenarioWhichChecks) {
  const Result r = grainlab("default");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("[triaxial]"), std::string::npos) << r.out;
  const fs::path toml = fs::temp_directory_path() / ("grainlab_default_" + std::to_string(::getpid()) + ".toml");
  { std::ofstream(toml) << r.out; }
  const Result c = grainlab("check '" + toml.string() + "'");
  EXPECT_EQ(c.status, 0) << c.err;
  fs::remove(toml);
}

}  // namespace
}  // namespace grainlab::test

namespace grainlab::test {
namespace {

TEST(CliUsage, KeysListsTheTablesAndOneTablesKeys) {
  const Result all = grainlab("keys");
  EXPECT_EQ(all.status, 0) << all.err;
  for (const char* t : {"  simulation\n", "  output\n", "  material\n", "  triaxial.membrane\n", "  settle\n"})
    EXPECT_NE(all.out.find(t), std::string::npos) << t << " in\n" << all.out;
  const Result out = grainlab("keys output");
  EXPECT_EQ(out.status, 0) << out.err;
  EXPECT_EQ(out.out.rfind("[output]\nKey ", 0), 0u) << out.out;
  const auto row = out.out.find("\nframe_interval ");
  ASSERT_NE(row, std::string::npos) << out.out;
  EXPECT_NE(out.out.find("s (simulated)", row), std::string::npos) << out.out;
  const Result bad = grainlab("keys materials");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("error: keys: no table [materials] in docs/scenario.md; tables: simulation, output, "), std::string::npos)
      << bad.err;
}

}  // namespace
}  // namespace grainlab::test
