#include "core/binary_io.hpp"
#include "shapes/level_set.hpp"

namespace grainlab::shapes {

namespace {
constexpr char kMagic[8] = {'G', 'L', 'L', 'S', 'L', 'I', 'B', '1'};
constexpr std::uint32_t kVersion = 2;  // 2: 16-bit grids, float nodes, source pose
}  // namespace

namespace {
std::string serialize(const std::vector<LevelSetShape>& shapes) {
  BinaryWriter w;
  w.pod(std::uint64_t(shapes.size()));
  for (const LevelSetShape& s : shapes) {
    w.str(s.name);
    w.pod(s.grid.origin);
    w.pod(s.grid.spacing);
    w.pod(s.grid.n);
    w.pod(s.grid.quantum);
    w.vec(s.grid.phi);
    w.vec(s.nodes);
    w.pod(s.volume);
    w.pod(s.inertia_per_density);
    w.pod(s.bounding_radius);
    w.pod(s.equivalent_radius);
    w.pod(s.source_centroid);
    w.pod(s.source_frame);
  }
  return std::move(w.buf);
}
}  // namespace

void write_template_library(const std::string& path, const std::vector<LevelSetShape>& shapes) {
  write_binary_file(path, kMagic, kVersion, serialize(shapes));
}

std::uint64_t template_library_hash(const std::vector<LevelSetShape>& shapes) {
  const std::string b = serialize(shapes);
  return fnv1a(b.data(), b.size());
}

std::vector<LevelSetShape> read_template_library(const std::string& path) {
  std::size_t at = 0;
  const std::string buf = read_binary_file(path, kMagic, kVersion, "level-set template library", at);
  BinaryReader r{buf, at, path};
  const auto count = r.pod<std::uint64_t>();
  if (count > buf.size()) throw InputError(path + ": template library is corrupt (count)");
  std::vector<LevelSetShape> shapes(count);
  for (LevelSetShape& s : shapes) {
    s.name = r.str();
    s.grid.origin = r.pod<Vec3>();
    s.grid.spacing = r.pod<double>();
    s.grid.n = r.pod<std::array<int, 3>>();
    s.grid.quantum = r.pod<double>();
    r.vec(s.grid.phi);
    r.vec(s.nodes);
    s.volume = r.pod<double>();
    s.inertia_per_density = r.pod<Vec3>();
    s.bounding_radius = r.pod<double>();
    s.equivalent_radius = r.pod<double>();
    s.source_centroid = r.pod<Vec3>();
    s.source_frame = r.pod<Quat>();
    const std::size_t expected = std::size_t(std::max(s.grid.n[0], 0)) * std::max(s.grid.n[1], 0) * std::max(s.grid.n[2], 0);
    if (s.grid.n[0] < 2 || s.grid.n[1] < 2 || s.grid.n[2] < 2 || s.grid.phi.size() != expected ||
        s.nodes.empty() || !(s.grid.spacing > 0) || !(s.grid.quantum > 0))
      throw InputError(path + ": template \"" + s.name + "\" is inconsistent (grid size, quantum or nodes)");
    s.grid.update_slope();
    index_nodes(s);
  }
  return shapes;
}

}  // namespace grainlab::shapes
