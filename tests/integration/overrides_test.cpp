// --set: entries of arrays of tables by index or by name, errors that name the --set that made
// a value or a table, and range and type errors that print the value given (issue 13, items 3, 7).
#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"
#include "helpers.hpp"

namespace grainlab::test {
namespace {

const std::string kHead = R"([simulation]
steps = 10
[[material]]
name = "glass"
density = 2500
youngs_modulus = 1e8
[[material]]
name = "steel"
density = 7800
youngs_modulus = 2e8
[[particle]]
material = "glass"
radius = 0.001
position = [0, 0, 0.01]
)";
const std::string kBase = kHead + R"([[wall]]
name = "floor"
type = "plane"
normal = [0, 0, 1]
material = "steel"
[[wall]]
name = "lid"
type = "plane"
point = [0, 0, 0.02]
normal = [0, 0, -1]
material = "steel"
)";

// The message of the InputError that loading throws.
std::string error_of(const std::string& toml, const std::vector<std::string>& sets = {}) {
  try {
    app::load_scenario(toml, "case.toml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Overrides, ArrayEntriesByIndexOrName) {
  const auto sc = app::load_scenario(kBase, "case.toml",
                                     {"material.steel.friction=0.2", "material.0.friction=0.3",
                                      "wall.lid.velocity=[0, 0, -0.01]", "wall.0.point=[0, 0, -0.001]"});
  const World& w = sc.world;
  EXPECT_EQ(w.materials[0].friction, 0.3);
  EXPECT_EQ(w.materials[1].friction, 0.2);
  EXPECT_EQ(w.walls[1].velocity.z, -0.01);
  EXPECT_EQ(w.walls[0].point.z, -0.001);
  EXPECT_EQ(w.walls[0].velocity.z, 0.0);
}

TEST(Overrides, UnknownNameListsTheNames) {
  EXPECT_EQ(error_of(kBase, {"material.glas.friction=0.3"}),
            "--set material.glas.friction=0.3: no [[material]] has name = \"glas\"; names: \"glass\", \"steel\"");
  EXPECT_EQ(error_of(kBase, {"wall.top.velocity=[0, 0, 1]"}),
            "--set wall.top.velocity=[0, 0, 1]: no [[wall]] has name = \"top\"; names: \"floor\", \"lid\"");
  EXPECT_EQ(error_of(kBase, {"particle.first.radius=0.002"}),
            "--set particle.first.radius=0.002: no [[particle]] has name = \"first\"; no entry has a name: give an "
            "index (size 1)");
  EXPECT_EQ(error_of(kBase + "[[template]]\nname = \"egg\"\nkind = \"ellipsoid\"\nsemi_axes = [1e-3, 1e-3, 2e-3]\n",
                     {"template.eggs.surface_nodes=301"}),
            "--set template.eggs.surface_nodes=301: no [[template]] has name = \"eggs\"; names: \"egg\"");
}

TEST(Overrides, BadPaths) {
  EXPECT_EQ(error_of(kBase, {"particle.7.radius=1"}),
            "--set particle.7.radius=1: '7' is not an index of the array 'particle' (size 1)");
  EXPECT_EQ(error_of(kBase, {"particle.99999999999999999999999.radius=1"}),
            "--set particle.99999999999999999999999.radius=1: '99999999999999999999999' is not an index of the array "
            "'particle' (size 1)");
  EXPECT_EQ(error_of(kBase, {"simulation.steps.x=1"}), "--set simulation.steps.x=1: 'simulation.steps' is not a table");
  EXPECT_EQ(error_of(kBase, {"material.friction=0.3"}),
            "--set material.friction=0.3: 'material' is not a table; name an entry and its key, e.g. material.0.friction");
  EXPECT_EQ(error_of(kBase, {"simulation..steps=1"}), "--set simulation..steps=1: empty segment in the key path");
  // An array of values (not of tables) is set whole.
  EXPECT_EQ(error_of(kBase, {"simulation.gravity=[0, 0, -9.81]", "simulation.gravity.2=-1"}),
            "--set simulation.gravity.2=-1: 'simulation.gravity' is not a table; set the whole array, e.g. --set "
            "simulation.gravity=[...]");
}

// A table that --set created on its way to the key: errors inside it say which --set it was.
TEST(Overrides, ErrorsInACreatedTableNameTheSet) {
  // A key that its table requires: [simulation] exists only through the --set.
  EXPECT_EQ(error_of(replace(kBase, "[simulation]\nsteps = 10\n", ""), {"simulation.dt=1e-6"}),
            "case.toml: 'simulation.duration': missing; give duration [s] or steps (the table [simulation] was "
            "created by --set simulation.dt=1e-6; is the path right?)");
  // A misspelt table: an unknown key, at the top and inside a table.
  std::string msg = error_of(kBase, {"simulaton.dt=1e-6"});
  EXPECT_EQ(msg.rfind("case.toml: unknown key 'simulaton'; accepted keys: ", 0), 0u) << msg;
  EXPECT_NE(msg.find(" (see docs/scenario.md) (the table [simulaton] was created by --set simulaton.dt=1e-6; is the "
                     "path right?)"),
            std::string::npos)
      << msg;
  msg = error_of(kBase, {"simulation.gravity_vector.z=-1"});
  EXPECT_EQ(msg.rfind("case.toml: unknown key 'simulation.gravity_vector'; accepted keys in [simulation]: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("(the table [simulation.gravity_vector] was created by --set simulation.gravity_vector.z=-1; is "
                     "the path right?)"),
            std::string::npos)
      << msg;
  // A path into an array of tables that the file does not have: [wall] became a table.
  EXPECT_EQ(error_of(kHead, {"wall.0.friction=1"}),
            "case.toml: 'wall': must be an array; got a table (the table [wall] was created by --set "
            "wall.0.friction=1; is the path right?)");
  // A table that --set creates for a key it accepts is fine.
  EXPECT_EQ(app::load_scenario(kBase, "case.toml", {"output.frame_every=0"}).output.frame_every, 0u);
}

// A value that --set gave is located at the --set, not at a line of the file.
TEST(Overrides, ErrorsAboutASetValueNameTheSet) {
  EXPECT_EQ(error_of(kBase, {"simulation.steps=-5"}),
            "case.toml (--set simulation.steps=-5): 'simulation.steps': value -5 is out of range; accepted: [0, "
            "1125899906842624]");
  EXPECT_EQ(error_of(kBase, {"simulation.dt=-1e-6"}),
            "case.toml (--set simulation.dt=-1e-6): 'simulation.dt': value -1e-06 is out of range; accepted: [1e-300, "
            "1000]");
  EXPECT_EQ(error_of(kBase, {"contact.normal=hertzian"}),
            "case.toml (--set contact.normal=hertzian): 'contact.normal': unknown value \"hertzian\"; accepted: "
            "\"hertz\", \"linear\"");
  EXPECT_EQ(error_of(kBase, {"simulation.timestep=1e-6"}).rfind(
                "case.toml (--set simulation.timestep=1e-6): unknown key 'simulation.timestep'; accepted keys in "
                "[simulation]: ",
                0),
            0u);
}

// Every rejected value is printed as given (item 3).
TEST(Overrides, RangeAndTypeErrorsPrintTheValue) {
  auto with = [](const std::string& from, const std::string& to) { return error_of(replace(kBase, from, to)); };
  // All digits: 1.0000001 does not print as 1, the bound it exceeds.
  EXPECT_EQ(with("youngs_modulus = 1e8\n[[material]]", "youngs_modulus = 1e8\nrestitution = 1.0000001\n[[material]]"),
            "case.toml:7:15: 'material[0].restitution': value 1.0000001 is out of range; accepted: [0.0001, 1] ((0, 1])");
  EXPECT_EQ(with("radius = 0.001", "radius = -0.001"),
            "case.toml:13:10: 'particle[0].radius': value -0.001 is out of range; accepted: > 0 ([m], > 0 (or give "
            "template = a [[template]] name))");
  EXPECT_EQ(with("steps = 10", "steps = 10\ndimension = 4"),
            "case.toml:3:13: 'simulation.dimension': value 4 is out of range; accepted: [2, 3]");
  EXPECT_EQ(with("steps = 10", "steps = 1e5"), "case.toml:2:9: 'simulation.steps': must be an integer; got 100000.0");
  EXPECT_EQ(with("density = 2500", "density = \"heavy\""),
            "case.toml:5:11: 'material[0].density': must be a number ([kg/m^3], > 0); got \"heavy\"");
  EXPECT_EQ(with("position = [0, 0, 0.01]", "position = [0, 0]"),
            "case.toml:14:12: 'particle[0].position': must be an array of 3 numbers; got [0, 0]");
  EXPECT_EQ(with("position = [0, 0, 0.01]", "position = [0, inf, 0.01]"),
            "case.toml:14:12: 'particle[0].position': must hold finite numbers; got [0, inf, 0.01]");
  EXPECT_EQ(with("steps = 10", "steps = 10\nperiodic = [1]"),
            "case.toml:3:12: 'simulation.periodic': must be an array of strings; got [1]");
  EXPECT_EQ(error_of(kBase + "[contact]\nnormal = 1\n"),
            "case.toml:27:10: 'contact.normal': must be a string; got 1; accepted: \"hertz\", \"linear\"");
  EXPECT_EQ(error_of(kBase + "[output]\ncontacts = \"yes\"\n"),
            "case.toml:27:12: 'output.contacts': must be true or false; got \"yes\"");
  EXPECT_EQ(error_of(kBase, {"wall.floor.name=7"}),
            "case.toml (--set wall.floor.name=7): 'wall[0].name': must be a string (in quotes); got 7");
  EXPECT_EQ(error_of(kBase, {"contact=3"}), "case.toml (--set contact=3): 'contact': must be a table; got 3");
}

}  // namespace
}  // namespace grainlab::test
