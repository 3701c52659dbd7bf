// [output] frames by simulated time (frame_interval): a frame at the first step at or past
// each multiple of the interval, plus the first and last steps; exclusive with frame_every.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>

#include "app/runner.hpp"
#include "core/error.hpp"
#include "helpers.hpp"

namespace grainlab::test {
namespace {

namespace fs = std::filesystem;

const char* kDrop = R"([simulation]
steps = 400
dt = 3e-6
gravity = [0, 0, -9.81]
[output]
frame_interval = 2.5e-4
[[material]]
name = "glass"
density = 2500
youngs_modulus = 5e7
[[particle]]
material = "glass"
radius = 1e-3
position = [0, 0, 0.01]
)";

std::set<std::uint64_t> frame_steps(const fs::path& dir) {
  std::set<std::uint64_t> s;
  const std::regex name("particles_(\\d+)\\.vtu");
  for (const auto& e : fs::directory_iterator(dir / "frames")) {
    std::smatch m;
    const std::string f = e.path().filename().string();
    if (std::regex_match(f, m, name)) s.insert(std::stoull(m[1]));
  }
  return s;
}

TEST(OutputSettings, FramesBySimulatedTime) {
  auto sc = scenario(kDrop);
  EXPECT_EQ(sc.output.frame_every, 0u);  // by time only
  const fs::path out = fs::temp_directory_path() / "grainlab_frames_by_time";
  fs::remove_all(out);
  app::RunOptions opt;
  opt.out_dir = out.string();
  opt.progress = false;
  ASSERT_EQ(app::run_scenario(sc, opt).status, app::RunStatus::Completed);
  // t = k x 2.5e-4 s at steps 83.3, 166.7, 250, 333.3: the first steps at or past them.
  EXPECT_EQ(frame_steps(out), (std::set<std::uint64_t>{0, 84, 167, 250, 334, 400}));
  fs::remove_all(out);

  try {
    scenario(kDrop, {"output.frame_every=10"});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("give frame_every [steps] or frame_interval [s], not both"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(scenario(kDrop, {"output.frame_interval=-1"}), InputError);
  // A file's frame_every switched to frames by time on the command line.
  const std::string by_steps = std::string(kDrop).replace(std::string(kDrop).find("frame_interval = 2.5e-4"),
                                                          std::string("frame_interval = 2.5e-4").size(), "frame_every = 100");
  EXPECT_EQ(scenario(by_steps).output.frame_every, 100u);
  const auto switched = scenario(by_steps, {"output.frame_every=0", "output.frame_interval=1e-4"});
  EXPECT_EQ(switched.output.frame_every, 0u);
  EXPECT_EQ(switched.output.frame_interval, 1e-4);
}

}  // namespace
}  // namespace grainlab::test
