// `grainlab analyze --tables` when the grain sets of two scans differ (grains split or removed
// between them): grains are paired by id, not by row, and the ids that appeared and vanished
// are counted in the log and in bands.csv and listed in ids_changed_<from>_<to>.csv.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/analyze.hpp"
#include "analysis/csv.hpp"
#include "analysis/grains.hpp"

namespace grainlab::test {
namespace {

namespace fs = std::filesystem;
using Row = std::map<std::string, std::string>;

// A CSV file with a header line, as rows keyed by column.
std::vector<Row> read_csv(const fs::path& p) {
  std::ifstream f(p);
  EXPECT_TRUE(f) << p;
  std::string line;
  std::getline(f, line);
  std::vector<std::string> names;
  for (auto c : analysis::split_csv(line)) names.emplace_back(c);
  std::vector<Row> rows;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    const auto fields = analysis::split_csv(line);
    EXPECT_EQ(fields.size(), names.size()) << p << ": " << line;
    Row r;
    for (std::size_t k = 0; k < std::min(fields.size(), names.size()); ++k) r[names[k]] = std::string(fields[k]);
    rows.push_back(r);
  }
  return rows;
}

TEST(AnalyzeIds, PairByIdListsAppearedAndVanishedIdsAscending) {
  analysis::GrainSet a, b;
  a.id = {7, 3, 9, 1};
  b.id = {12, 9, 1, 5, 4};
  a.pos.resize(a.id.size());
  b.pos.resize(b.id.size());
  const analysis::Pairing p = analysis::pair_by_id(a, b);
  EXPECT_EQ(p.a, (std::vector<std::uint32_t>{2, 3}));  // in the order of a
  EXPECT_EQ(p.b, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_EQ(p.appeared, (std::vector<std::int64_t>{4, 5, 12}));
  EXPECT_EQ(p.vanished, (std::vector<std::int64_t>{3, 7}));
}

// 200 grains on a jittered 5 x 5 x 8 lattice; the second scan lost 5 of them, has 7 new ones
// and its rows shuffled, and the 195 common grains moved by a homogeneous stretch F (symmetric,
// so the best-fit strain U - I is F - I exactly at every grain, hull grains included).
TEST(AnalyzeIds, TablesWithDifferentGrainsArePairedByIdAndTheChangesReported) {
  const fs::path dir = fs::temp_directory_path() / ("grainlab_analyze_ids_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  struct Grain { std::int64_t id; double x[3]; };
  std::vector<Grain> first;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 8; ++k)  // ids far from row numbers: pairing by row would fail
        first.push_back({1000 + 7 * std::int64_t(first.size()), {i + jitter(rng), j + jitter(rng), k + jitter(rng)}});
  const double F[3][3] = {{1.02, 0.01, -0.005}, {0.01, 0.97, 0.004}, {-0.005, 0.004, 1.01}};
  const double shift[3] = {0.3, -0.2, 0.1};
  const std::set<std::int64_t> vanished{1000 + 7 * 0, 1000 + 7 * 17, 1000 + 7 * 64, 1000 + 7 * 150, 1000 + 7 * 199};
  const std::set<std::int64_t> appeared{5, 6, 90001, 90002, 90003, 90004, 123456789};
  std::vector<Grain> second;
  for (const Grain& g : first) {
    if (vanished.count(g.id)) continue;
    Grain h{g.id, {}};
    for (int r = 0; r < 3; ++r) h.x[r] = F[r][0] * g.x[0] + F[r][1] * g.x[1] + F[r][2] * g.x[2] + shift[r];
    second.push_back(h);
  }
  std::uniform_real_distribution<double> where(0, 4);
  for (std::int64_t id : appeared) second.push_back({id, {where(rng), where(rng), where(rng) * 2}});
  std::shuffle(second.begin(), second.end(), rng);
  std::shuffle(first.begin(), first.end(), rng);
  auto write = [&](const fs::path& p, const std::vector<Grain>& gs) {
    std::ofstream f(p);
    f << "id,x,y,z,radius\n";
    char buf[128];
    for (const Grain& g : gs) {
      std::snprintf(buf, sizeof buf, "%lld,%.17g,%.17g,%.17g,0.5\n", (long long)g.id, g.x[0], g.x[1], g.x[2]);
      f << buf;
    }
  };
  write(dir / "scan0.csv", first);
  write(dir / "scan1.csv", second);

  analysis::AnalyzeOptions opt;
  opt.tables = {(dir / "scan0.csv").string(), (dir / "scan1.csv").string()};
  opt.dest = (dir / "analysis").string();
  opt.figures = "none";
  std::ostringstream log;
  const analysis::AnalyzeSummary sum = analysis::analyze(opt, log);
  EXPECT_EQ(sum.increments, 1u);
  EXPECT_NE(log.str().find("scan0 -> scan1: 195 grains matched by id, 7 appeared, 5 vanished"), std::string::npos)
      << log.str();

  const fs::path out = dir / "analysis";
  const auto bands = read_csv(out / "bands.csv");
  ASSERT_FALSE(bands.empty());
  for (const Row& b : bands) {  // one row per band: the increment's counts on each
    EXPECT_EQ(b.at("from"), "scan0");
    EXPECT_EQ(b.at("to"), "scan1");
    EXPECT_EQ(b.at("matched"), "195");
    EXPECT_EQ(b.at("appeared"), "7");
    EXPECT_EQ(b.at("vanished"), "5");
  }
  std::set<std::int64_t> got_appeared, got_vanished;
  const auto changed = read_csv(out / "ids_changed_scan0_scan1.csv");
  EXPECT_EQ(changed.size(), 12u);
  for (const Row& c : changed) {
    const std::int64_t id = std::stoll(c.at("id"));
    if (c.at("change") == "appeared") got_appeared.insert(id);
    else if (c.at("change") == "vanished") got_vanished.insert(id);
    else ADD_FAILURE() << "change '" << c.at("change") << "'";
  }
  EXPECT_EQ(got_appeared, appeared);
  EXPECT_EQ(got_vanished, vanished);

  // The strain the stretch gives: eps_v = 1 - det F, eps_s = sqrt(2/3) |dev(F - I)|.
  const double det = F[0][0] * (F[1][1] * F[2][2] - F[1][2] * F[2][1]) - F[0][1] * (F[1][0] * F[2][2] - F[1][2] * F[2][0]) +
                     F[0][2] * (F[1][0] * F[2][1] - F[1][1] * F[2][0]);
  const double tr = F[0][0] + F[1][1] + F[2][2] - 3;
  double dev2 = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) dev2 += std::pow(F[a][b] - (a == b) - (a == b) * tr / 3, 2);
  const double eps_v = 1 - det, eps_s = std::sqrt(2.0 / 3.0 * dev2);
  const auto grains = read_csv(out / "grains_scan0_scan1.csv");
  EXPECT_EQ(grains.size(), 195u);
  std::set<std::int64_t> ids;
  for (const Row& g : grains) {
    const std::int64_t id = std::stoll(g.at("id"));
    ids.insert(id);
    EXPECT_FALSE(vanished.count(id) || appeared.count(id)) << id;
    ASSERT_FALSE(g.at("eps_s").empty()) << id;
    // The CSV holds 8 significant digits: 5e-10 on strains of a few per cent.
    EXPECT_NEAR(std::stod(g.at("eps_v")), eps_v, 1e-9) << id;
    EXPECT_NEAR(std::stod(g.at("eps_s")), eps_s, 1e-9) << id;
  }
  EXPECT_EQ(ids.size(), 195u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace grainlab::test
