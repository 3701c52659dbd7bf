#include "analysis/grains.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <fstream>
#include <numeric>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

#include "analysis/csv.hpp"
#include "core/error.hpp"
#include "io/vtu.hpp"

namespace grainlab::analysis {
namespace {

constexpr double kPi = std::numbers::pi;

}  // namespace

GrainSet read_grain_table(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot open grain table");
  GrainSet g;
  g.source = path;
  std::string line;
  std::size_t lineno = 0;
  std::vector<std::string> names;
  while (std::getline(f, line)) {
    ++lineno;
    if (skip_csv_line(line)) continue;
    for (auto c : split_csv(line)) names.emplace_back(csv_column_name(c));
    break;
  }
  if (names.empty()) throw InputError(path + ": empty grain table (expected a header line id,x,y,z[,qw,qx,qy,qz][,volume])");
  auto col = [&](const char* n) -> int {
    const auto it = std::find(names.begin(), names.end(), n);
    return it == names.end() ? -1 : int(it - names.begin());
  };
  const int ci = col("id"), cx = col("x"), cy = col("y"), cz = col("z");
  for (auto [c, n] : {std::pair{ci, "id"}, {cx, "x"}, {cy, "y"}, {cz, "z"}})
    if (c < 0) throw InputError(fmt::format("{}:{}: the header has no column '{}' (required: id,x,y,z)", path, lineno, n));
  const int cq[4] = {col("qw"), col("qx"), col("qy"), col("qz")};
  const int nq = int(std::count_if(cq, cq + 4, [](int c) { return c >= 0; }));
  if (nq != 0 && nq != 4)
    throw InputError(fmt::format("{}:{}: orientation needs all four columns qw,qx,qy,qz (found {})", path, lineno, nq));
  // The radius of a volume-equivalent sphere: `equivalent_radius` (grainlab export) before
  // `radius` (for a level-set grain that is its bounding radius).
  const int cv = col("volume"), cr = col("equivalent_radius") >= 0 ? col("equivalent_radius") : col("radius");
  std::unordered_map<std::int64_t, std::size_t> seen;
  while (std::getline(f, line)) {
    ++lineno;
    if (skip_csv_line(line)) continue;
    const auto fields = split_csv(line);
    if (fields.size() != names.size())
      throw InputError(fmt::format("{}:{}: {} fields, the header has {}", path, lineno, fields.size(), names.size()));
    auto number = [&](int c) { return csv_number(fields[std::size_t(c)], path, lineno, names[std::size_t(c)]); };
    const std::string_view sid = fields[std::size_t(ci)];
    std::int64_t id = 0;
    const auto r = std::from_chars(sid.data(), sid.data() + sid.size(), id);
    if (r.ec != std::errc() || r.ptr != sid.data() + sid.size())
      throw InputError(fmt::format("{}:{}: column 'id': '{}' is not an integer", path, lineno, sid));
    if (auto [it, fresh] = seen.emplace(id, lineno); !fresh)
      throw InputError(fmt::format("{}:{}: id {} already on line {}", path, lineno, id, it->second));
    g.id.push_back(id);
    g.pos.push_back({number(cx), number(cy), number(cz)});
    if (nq == 4) {
      const Quat q{number(cq[0]), number(cq[1]), number(cq[2]), number(cq[3])};
      const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
      if (std::fabs(n - 1) > 1e-3)
        throw InputError(fmt::format("{}:{}: quaternion norm {:.6g}, expected a unit quaternion", path, lineno, n));
      g.orientation.push_back(normalized(q));
    }
    if (cv >= 0 || cr >= 0) {
      const double v = number(cv >= 0 ? cv : cr);
      if (!(v > 0)) throw InputError(fmt::format("{}:{}: {} must be > 0", path, lineno, names[std::size_t(cv >= 0 ? cv : cr)]));
      g.volume.push_back(cv >= 0 ? v : 4.0 / 3.0 * kPi * v * v * v);
    }
  }
  if (g.size() == 0) throw InputError(path + ": the grain table has a header but no grains");
  return g;
}

GrainSet read_grain_frame(const std::string& path) {
  const io::VtuArrays a = io::read_vtu(path);
  auto need = [&](const char* n, int comps) -> const std::vector<double>& { return io::point_array(a, n, comps, path, "particle frame"); };
  GrainSet g;
  if (const auto dim = a.field.find("DIMENSION"); dim != a.field.end() && dim->second == 2) {
    g.dimension = 2;
    const auto t = a.field.find("THICKNESS");
    if (t == a.field.end() || !(t->second > 0))
      throw InputError(path + ": a 2D frame without the field THICKNESS (written before frames had it); run again to rewrite the frames");
    g.thickness = t->second;
  }
  const auto& pts = need("Points", 3);
  const auto& id = need("id", 1);
  const auto& ori = need("orientation", 4);
  const auto& req = a.data.count("equivalent_radius") ? need("equivalent_radius", 1) : need("radius", 1);
  const std::vector<double>* group = a.data.count("group") ? &need("group", 1) : nullptr;
  const std::vector<double>* boundary = a.data.count("boundary") ? &need("boundary", 1) : nullptr;
  const std::vector<double>* vel = a.data.count("velocity") ? &need("velocity", 3) : nullptr;
  const std::vector<double>* omg = a.data.count("angular_velocity") ? &need("angular_velocity", 3) : nullptr;
  // Clump members are not grains: their clumps are, from the bodies frame of the same step.
  const std::vector<double>* body = a.data.count("body") ? &need("body", 1) : nullptr;
  // Periodic cells: positions unwrapped (Points + image * period), so displacements are real.
  const std::vector<double>* image = a.data.count("image") ? &need("image", 3) : nullptr;
  Vec3 period;
  for (int k = 0; k < 3; ++k)
    if (const auto it = a.field.find(std::string("PERIOD_") + "XYZ"[k]); it != a.field.end()) period[k] = it->second;
  g.source = path;
  const auto st = a.field.find("STEP");
  if (st != a.field.end()) g.step = st->second;
  for (std::size_t i = 0; i < a.n_points; ++i) {
    if (group && (*group)[i] != 0) continue;
    if (body && (*body)[i] >= 0) continue;
    if (boundary && (*boundary)[i] != 0) continue;
    g.id.push_back(std::int64_t(id[i]));
    Vec3 x{pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]};
    if (image)
      for (int k = 0; k < 3; ++k) x[k] += (*image)[3 * i + k] * period[k];
    g.pos.push_back(x);
    g.orientation.push_back({ori[4 * i], ori[4 * i + 1], ori[4 * i + 2], ori[4 * i + 3]});
    g.volume.push_back(g.dimension == 2 ? kPi * req[i] * req[i] * g.thickness : 4.0 / 3.0 * kPi * std::pow(req[i], 3));
    if (vel && omg) {
      g.velocity.push_back({(*vel)[3 * i], (*vel)[3 * i + 1], (*vel)[3 * i + 2]});
      g.angular_velocity.push_back({(*omg)[3 * i], (*omg)[3 * i + 1], (*omg)[3 * i + 2]});
    }
  }
  const bool velocities = vel && omg;
  if (body) {
    const std::filesystem::path p(path);
    std::string name = p.filename().string();
    if (name.rfind("particles_", 0) != 0)
      throw InputError(path + ": a frame with clump members must be named particles_<step>.vtu, next to bodies_<step>.vtu");
    const std::string bodies_path = (p.parent_path() / ("bodies_" + name.substr(10))).string();
    if (!std::filesystem::exists(bodies_path))
      throw InputError(path + ": its clumps' frame " + bodies_path + " is missing (clump members are not grains)");
    const io::VtuArrays b = io::read_vtu(bodies_path);
    auto need_b = [&](const char* n, int comps) -> const std::vector<double>& {
      return io::point_array(b, n, comps, bodies_path, "clump frame");
    };
    const auto& bp = need_b("Points", 3);
    const auto& bid = need_b("id", 1);
    const auto& bq = need_b("orientation", 4);
    const auto& bv = need_b("volume", 1);
    const std::vector<double>* bimage = b.data.count("image") ? &need_b("image", 3) : nullptr;
    const std::vector<double>* bvel = velocities && b.data.count("velocity") ? &need_b("velocity", 3) : nullptr;
    const std::vector<double>* bomg = velocities && b.data.count("angular_velocity") ? &need_b("angular_velocity", 3) : nullptr;
    if (velocities && !(bvel && bomg)) {  // (all grains or none)
      g.velocity.clear();
      g.angular_velocity.clear();
    }
    for (std::size_t i = 0; i < b.n_points; ++i) {
      g.id.push_back(std::int64_t(bid[i]));
      Vec3 x{bp[3 * i], bp[3 * i + 1], bp[3 * i + 2]};
      if (bimage)
        for (int k = 0; k < 3; ++k) x[k] += (*bimage)[3 * i + k] * period[k];
      g.pos.push_back(x);
      g.orientation.push_back({bq[4 * i], bq[4 * i + 1], bq[4 * i + 2], bq[4 * i + 3]});
      g.volume.push_back(bv[i]);
      if (bvel && bomg) {
        g.velocity.push_back({(*bvel)[3 * i], (*bvel)[3 * i + 1], (*bvel)[3 * i + 2]});
        g.angular_velocity.push_back({(*bomg)[3 * i], (*bomg)[3 * i + 1], (*bomg)[3 * i + 2]});
      }
    }
  }
  return g;
}

Pairing pair_by_id(const GrainSet& a, const GrainSet& b) {
  std::unordered_map<std::int64_t, std::uint32_t> where;
  where.reserve(b.size());
  for (std::size_t j = 0; j < b.size(); ++j) where.emplace(b.id[j], std::uint32_t(j));
  Pairing p;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (const auto it = where.find(a.id[i]); it != where.end()) {
      p.a.push_back(std::uint32_t(i));
      p.b.push_back(it->second);
    } else {
      p.vanished.push_back(a.id[i]);
    }
  const std::unordered_set<std::int64_t> in_a(a.id.begin(), a.id.end());
  for (std::int64_t id : b.id)
    if (!in_a.count(id)) p.appeared.push_back(id);
  std::sort(p.appeared.begin(), p.appeared.end());
  std::sort(p.vanished.begin(), p.vanished.end());
  return p;
}

double d50_by_volume(const GrainSet& g) {
  if (g.volume.empty()) return 0;
  std::vector<std::size_t> order(g.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return g.volume[i] < g.volume[j]; });
  const double total = std::accumulate(g.volume.begin(), g.volume.end(), 0.0);
  double run = 0;
  for (std::size_t i : order) {
    run += g.volume[i];
    if (run >= 0.5 * total) return std::cbrt(6 * g.volume[i] / kPi);
  }
  return std::cbrt(6 * g.volume[order.back()] / kPi);
}

}  // namespace grainlab::analysis
