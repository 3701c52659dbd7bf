// Every configuration error exits with a message that names file, line, key and the fix.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "helpers.hpp"
#include "sim/checkpoint.hpp"

namespace grainlab::test {
namespace {

const std::string kBase = R"([simulation]
steps = 10
gravity = [0, 0, -9.81]
[[material]]
name = "glass"
density = 2500
youngs_modulus = 1e8
[[particle]]
material = "glass"
radius = 0.001
position = [0, 0, 0.01]
)";

TEST(ConfigErrors, ValidBaseLoads) { EXPECT_NO_THROW(app::load_scenario(kBase, "case.toml", {})); }

TEST(ConfigErrors, BadToml) { expect_error("[simulation\nsteps = 1", {"case.toml:1:", "invalid TOML"}); }

TEST(ConfigErrors, UnknownKeyNamesLineAndAcceptedKeys) {
  expect_error(replace(kBase, "steps = 10", "steps = 10\ntimestep = 1e-6"),
               {"case.toml:3:", "unknown key 'simulation.timestep'", "accepted keys", "dt", "duration"});
  expect_error(kBase + "[outputs]\n", {"unknown key 'outputs'", "output"});
}

TEST(ConfigErrors, MissingValues) {
  expect_error(replace(kBase, "steps = 10\n", ""), {"simulation.duration", "missing", "duration [s] or steps"});
  expect_error(replace(kBase, "density = 2500\n", ""), {"material[0].density", "missing"});
  expect_error(replace(kBase, "youngs_modulus = 1e8\n", ""), {"youngs_modulus", "Hertz"});
  expect_error(replace(kBase, "[[material]]", "[contact]\nnormal = \"linear\"\n[[material]]"), {"normal_stiffness", "contact.normal = \"linear\""});
}

TEST(ConfigErrors, OutOfRangeAndWrongType) {
  expect_error(replace(kBase, "radius = 0.001", "radius = -0.001"),
               {"case.toml:10:", "particle[0].radius", "out of range", "accepted: > 0"});
  expect_error(replace(kBase, "density = 2500", "density = \"heavy\""), {"material[0].density", "must be a number"});
  expect_error(replace(kBase, "youngs_modulus = 1e8", "youngs_modulus = 1e8\nrestitution = 1.5"),
               {"restitution", "out of range", "(0, 1]"});
  expect_error(replace(kBase, "steps = 10", "steps = 10\nduration = 1"), {"either duration", "not both"});
  expect_error(replace(kBase, "position = [0, 0, 0.01]", "position = [0, 0]"), {"position", "array of 3 numbers"});
}

TEST(ConfigErrors, RollingLawWithoutRollingFrictionIsRefused) {
  const std::string epsd = replace(kBase, "[[material]]", "[contact]\nrolling = \"epsd\"\n[[material]]");
  expect_error(epsd, {"rolling = \"epsd\" needs rolling_friction > 0", "rolling = \"none\""});
  EXPECT_NO_THROW(app::load_scenario(replace(epsd, "density = 2500", "density = 2500\nrolling_friction = 0.1"), "case.toml", {}));
}

TEST(ConfigErrors, KeysThatGoWithAChoiceNeedIt) {
  auto with = [](const std::string& contact) { return replace(kBase, "[[material]]", "[contact]\n" + contact + "[[material]]"); };
  expect_error(with("viscous_damping = 1.0\n"), {"contact.viscous_damping", "damping = \"viscoelastic\""});
  expect_error(with("spring_damping = 1.0\n"), {"contact.spring_damping", "damping = \"viscoelastic\""});
  expect_error(with("rolling_limit = \"contact_size\"\n"), {"contact.rolling_limit", "rolling = \"sds\""});
  expect_error(with("rolling = \"sds\"\nrolling_limit = \"width\"\n"), {"contact.rolling_limit", "\"friction\", \"contact_size\""});
  expect_error(with("normal = \"linear\"\ndamping = \"viscoelastic\"\n"), {"contact.damping", "Hertz"});
  expect_error(with("rolling = \"sds\"\ntangential = \"none\"\n"), {"contact.rolling", "tangential"});
  expect_error(with("rolling = \"sds\"\n"), {"rolling = \"sds\" with rolling_limit = \"friction\" needs rolling_friction", "contact_size"});
  const auto sc = app::load_scenario(with("damping = \"viscoelastic\"\nspring_damping = 0.5\nrolling = \"sds\"\nrolling_limit = \"contact_size\"\n"),
                                     "case.toml", {});
  const contact::PairParams& p = sc.world.pair_table(0, 0);
  EXPECT_EQ(p.beta, 0.0);
  EXPECT_EQ(p.beta_t, 0.5);
  EXPECT_NEAR(p.gamma_hv, std::sqrt(4.0 / 3.0) * std::sqrt(p.e_star), 1e-12 * p.gamma_hv);
  EXPECT_EQ(p.rolling_contact_lever, 1.0);
}

TEST(ConfigErrors, UnknownChoicesAndReferences) {
  expect_error(kBase + "[contact]\nnormal = \"jkr\"\n", {"contact.normal", "unknown value \"jkr\"", "\"hertz\", \"linear\""});
  expect_error(replace(kBase, "material = \"glass\"", "material = \"steel\""),
               {"particle[0].material", "unknown material \"steel\"", "\"glass\""});
  expect_error(kBase + "[contact]\ntangential = \"none\"\ntwisting = \"sds\"\n", {"contact.twisting", "tangential"});
  expect_error(kBase + "[[wall]]\ntype = \"sphere\"\nmaterial = \"glass\"\n", {"wall[0].type", "\"plane\", \"cylinder\""});
  expect_error(kBase + "[[wall]]\ntype = \"plane\"\nnormal = [0, 0, 0]\nmaterial = \"glass\"\n", {"wall[0].normal", "zero"});
  expect_error(replace(kBase, "position = [0, 0, 0.01]", "position = [0, 0, 0.01]\nfixed = [\"q\"]"), {"fixed", "rx"});
}

TEST(ConfigErrors, UnstableTimeStep) {
  expect_error(replace(kBase, "steps = 10", "steps = 10\ndt = 1e-3"),
               {"simulation.dt", "above the critical time step", "glass"});
}

TEST(ConfigErrors, GenerationThatCannotFit) {
  expect_error(kBase + "[[generate]]\ncount = 1000\nmaterial = \"glass\"\nradius = 0.001\nregion = \"box\"\n"
                       "min = [0, 0, 0]\nmax = [0.01, 0.01, 0.01]\n",
               {"could place only", "enlarge the region"});
}

TEST(ConfigErrors, BadOverride) {
  expect_error(kBase, {"--set", "key.path=value"}, {"simulation.steps"});
  expect_error(kBase, {"simulation.steps", "out of range"}, {"simulation.steps=-5"});
  expect_error(kBase, {"particle[0].radius"}, {"particle.0.radius=-1"});
  expect_error(kBase, {"not an index"}, {"particle.7.radius=1"});
}

TEST(ConfigErrors, EmptyScenario) {
  expect_error(replace(kBase, "[[particle]]\nmaterial = \"glass\"\nradius = 0.001\nposition = [0, 0, 0.01]\n", ""),
               {"no particles"});
}

TEST(ConfigErrors, LoadFileErrors) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string good = (dir / "grainlab_load_ok.txt").string(), bad = (dir / "grainlab_load_bad.txt").string();
  std::ofstream(good) << "# x y z r\n0 0 0.01 0.001\n0 0 0.02 0.001\n";
  std::ofstream(bad) << "0 0 0.01 0.001\n0 0 0.02 -1\n";
  const std::string load = "[[load]]\nmaterial = \"glass\"\nfile = \"";
  auto sc = app::load_scenario(kBase + load + good + "\"\n", "case.toml", {});
  EXPECT_EQ(sc.world.particles.size(), 3u);
  expect_error(kBase + load + bad + "\"\n", {"grainlab_load_bad.txt:2", "r > 0"});
  expect_error(kBase + load + "/nonexistent/file.txt\"\n", {"load[0].file", "cannot open"});
}

TEST(ConfigErrors, CorruptCheckpoints) {
  const auto dir = std::filesystem::temp_directory_path();
  auto sc = app::load_scenario(kBase, "case.toml", {});
  prepare(sc.world);
  const std::string path = (dir / "grainlab_ck.ckpt").string();
  write_checkpoint(capture(sc.world, sc.text, sc.name), path);
  EXPECT_NO_THROW(read_checkpoint(path));
  std::string bytes;
  {
    std::ifstream f(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  auto expect_bad = [&](const std::string& content, const char* fragment) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << content;
    try {
      read_checkpoint(path);
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_bad(bytes.substr(0, bytes.size() / 2), "checksum");
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x40;
  expect_bad(flipped, "checksum");
  expect_bad("hello", "not a grainlab checkpoint");
  EXPECT_THROW(read_checkpoint((dir / "no_such.ckpt").string()), InputError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace grainlab::test
