// The VTK formats ParaView reads: XML UnstructuredGrid (.vtu, appended raw binary, UInt64
// headers) written and read back, and .pvd collections. A format library: it knows neither
// the engine nor the scenarios (the frames of a World are app/frames.hpp).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace grainlab::io {

// One named data array of a piece, as raw little-endian bytes.
struct Array {
  std::string name, type;  // type: Float64 | Int64 | UInt8
  int components;
  std::string bytes;
};
template <class T>
Array make_array(const std::string& name, const char* type, int comps, const std::vector<T>& v) {
  Array a{name, type, comps, {}};
  a.bytes.assign(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  return a;
}
// An unstructured grid: points (3 per point), cells (VTK connectivity, offsets, types), point
// and cell data, FieldData scalars (e.g. TIME, STEP). Written atomically (temp file + rename).
void write_unstructured(const std::string& path, std::size_t n_points, const std::vector<double>& points,
                        const std::vector<std::int64_t>& connectivity, const std::vector<std::int64_t>& offsets,
                        const std::vector<std::uint8_t>& types, const std::vector<Array>& point_data,
                        const std::vector<Array>& cell_data, const std::map<std::string, double>& field);

// A cloud of points with named Float64 point arrays (e.g. per-grain analysis fields), so that
// ParaView colours the grains by them.
struct PointArray {
  std::string name;
  int components = 1;
  std::vector<double> values;  // components x points
};
void write_points_vtu(const std::string& path, const std::vector<Vec3>& points, const std::vector<PointArray>& arrays,
                      const std::map<std::string, double>& field = {});
// Line segments (ends[2k], ends[2k + 1]) with Float64 cell arrays (e.g. a force network).
void write_lines_vtu(const std::string& path, const std::vector<Vec3>& ends, const std::vector<PointArray>& cell_arrays);
// Collection of (time, file) entries, file names relative to the .pvd.
void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries);

// Arrays of a frame read back (for `grainlab export` and `grainlab analyze`): name -> values, with the
// number of components of each.
struct VtuArrays {
  std::size_t n_points = 0;
  std::map<std::string, std::vector<double>> data;
  std::map<std::string, int> components;
  std::map<std::string, double> field;  // FieldData scalars (STEP, TIME)
};
VtuArrays read_vtu(const std::string& path);
// Array `name` of `comps` components per point (a.n_points of them), else InputError
// "<path>: not a <kind> (no array '<name>' with <comps> components)".
const std::vector<double>& point_array(const VtuArrays& a, const std::string& name, int comps, const std::string& path,
                                       const std::string& kind);

}  // namespace grainlab::io
