#include "io/vtu.hpp"

#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "core/binary_io.hpp"
#include "core/error.hpp"

namespace grainlab::io {

void write_unstructured(const std::string& path, std::size_t n_points, const std::vector<double>& points,
                        const std::vector<std::int64_t>& connectivity, const std::vector<std::int64_t>& offsets,
                        const std::vector<std::uint8_t>& types, const std::vector<Array>& point_data,
                        const std::vector<Array>& cell_data, const std::map<std::string, double>& field) {
  std::vector<Array> all;
  all.push_back(make_array("Points", "Float64", 3, points));
  for (const auto& a : point_data) all.push_back(a);
  for (const auto& a : cell_data) all.push_back(a);
  all.push_back(make_array("connectivity", "Int64", 1, connectivity));
  all.push_back(make_array("offsets", "Int64", 1, offsets));
  all.push_back(make_array("types", "UInt8", 1, types));
  std::vector<std::uint64_t> offs;
  std::uint64_t o = 0;
  for (const auto& a : all) { offs.push_back(o); o += 8 + a.bytes.size(); }
  std::size_t k = 0;
  std::ostringstream x;
  auto tag = [&](const Array& a) {
    x << "<DataArray type=\"" << a.type << "\" Name=\"" << a.name << "\" NumberOfComponents=\"" << a.components
      << "\" format=\"appended\" offset=\"" << offs[k++] << "\"/>\n";
  };
  x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
       "header_type=\"UInt64\">\n<UnstructuredGrid>\n";
  if (!field.empty()) {
    x << "<FieldData>\n";
    for (const auto& [name, v] : field) {
      std::ostringstream val;
      val.precision(17);
      val << v;
      x << "<DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfTuples=\"1\" format=\"ascii\">" << val.str()
        << "</DataArray>\n";
    }
    x << "</FieldData>\n";
  }
  x << "<Piece NumberOfPoints=\"" << n_points << "\" NumberOfCells=\"" << types.size() << "\">\n<Points>\n";
  tag(all[0]);
  x << "</Points>\n<PointData>\n";
  for (std::size_t i = 0; i < point_data.size(); ++i) tag(all[1 + i]);
  x << "</PointData>\n<CellData>\n";
  for (std::size_t i = 0; i < cell_data.size(); ++i) tag(all[1 + point_data.size() + i]);
  x << "</CellData>\n<Cells>\n";
  for (int i = 0; i < 3; ++i) tag(all[all.size() - 3 + i]);
  x << "</Cells>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";
  const std::string tmp = path + ".tmp";
  std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
  if (!f) throw InputError("cannot write " + tmp);
  const std::string head = x.str();
  f.write(head.data(), std::streamsize(head.size()));
  for (const auto& a : all) {
    const std::uint64_t n = a.bytes.size();
    f.write(reinterpret_cast<const char*>(&n), 8);
    f.write(a.bytes.data(), std::streamsize(a.bytes.size()));
  }
  f << "\n</AppendedData>\n</VTKFile>\n";
  f.close();
  if (!f) throw InputError("writing " + tmp + " failed (disk full?)");
  std::rename(tmp.c_str(), path.c_str());
}


void write_points_vtu(const std::string& path, const std::vector<Vec3>& points, const std::vector<PointArray>& arrays,
                      const std::map<std::string, double>& field) {
  const std::size_t n = points.size();
  std::vector<double> pts(3 * n);
  std::vector<std::int64_t> conn(n), offs(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) pts[3 * i + k] = points[i][k];
    conn[i] = std::int64_t(i);
    offs[i] = std::int64_t(i + 1);
  }
  std::vector<Array> data;
  for (const auto& a : arrays) {
    if (a.values.size() != n * std::size_t(a.components))
      throw std::logic_error("write_points_vtu: array " + a.name + " has the wrong size");
    data.push_back(make_array(a.name, "Float64", a.components, a.values));
  }
  write_unstructured(path, n, pts, conn, offs, std::vector<std::uint8_t>(n, 1), data, {}, field);
}

void write_lines_vtu(const std::string& path, const std::vector<Vec3>& ends, const std::vector<PointArray>& cell_arrays) {
  const std::size_t n = ends.size() / 2;
  std::vector<double> pts(3 * ends.size());
  for (std::size_t i = 0; i < ends.size(); ++i)
    for (int k = 0; k < 3; ++k) pts[3 * i + k] = ends[i][k];
  std::vector<std::int64_t> conn(2 * n), offs(n);
  for (std::size_t i = 0; i < 2 * n; ++i) conn[i] = std::int64_t(i);
  for (std::size_t i = 0; i < n; ++i) offs[i] = std::int64_t(2 * i + 2);
  std::vector<Array> data;
  for (const auto& a : cell_arrays) {
    if (a.values.size() != n * std::size_t(a.components))
      throw std::logic_error("write_lines_vtu: array " + a.name + " has the wrong size");
    data.push_back(make_array(a.name, "Float64", a.components, a.values));
  }
  write_unstructured(path, ends.size(), pts, conn, offs, std::vector<std::uint8_t>(n, 3), {}, data, {});
}

void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries) {
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n";
  for (const auto& [t, file] : entries) x << "<DataSet timestep=\"" << t << "\" group=\"\" part=\"0\" file=\"" << file << "\"/>\n";
  x << "</Collection>\n</VTKFile>\n";
  write_file_atomic(path, x.str());
}

const std::vector<double>& point_array(const VtuArrays& a, const std::string& name, int comps, const std::string& path,
                                       const std::string& kind) {
  const auto it = a.data.find(name);
  if (it == a.data.end() || a.components.at(name) != comps || it->second.size() != a.n_points * std::size_t(comps))
    throw InputError(path + ": not a " + kind + " (no array '" + name + "' with " + std::to_string(comps) + " components)");
  return it->second;
}

VtuArrays read_vtu(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open frame");
  const std::string buf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto app = buf.find("<AppendedData encoding=\"raw\">");
  if (app == std::string::npos) throw InputError(path + ": not a grainlab VTU frame (no raw appended data)");
  const std::size_t base = buf.find('_', app) + 1;
  const std::string head = buf.substr(0, app);
  VtuArrays out;
  std::smatch m;
  if (std::regex_search(head, m, std::regex("NumberOfPoints=\"(\\d+)\""))) out.n_points = std::stoull(m[1]);
  const std::regex tag("<DataArray type=\"(\\w+)\" Name=\"(\\w+)\" NumberOfComponents=\"(\\d+)\" format=\"appended\" offset=\"(\\d+)\"");
  for (auto it = std::sregex_iterator(head.begin(), head.end(), tag); it != std::sregex_iterator(); ++it) {
    const std::string type = (*it)[1], name = (*it)[2];
    const int comps = std::stoi((*it)[3]);
    const std::size_t off = base + std::stoull((*it)[4]);
    if (off + 8 > buf.size()) throw InputError(path + ": frame is truncated");
    std::uint64_t nbytes;
    std::memcpy(&nbytes, buf.data() + off, 8);
    if (off + 8 + nbytes > buf.size()) throw InputError(path + ": frame is truncated");
    std::vector<double> v;
    const char* p = buf.data() + off + 8;
    if (type == "Float64") {
      v.resize(nbytes / 8);
      if (nbytes > 0) std::memcpy(v.data(), p, nbytes);  // (an empty array: no data pointer)
    }
    else if (type == "Int64") {
      for (std::size_t i = 0; i < nbytes / 8; ++i) { std::int64_t x; std::memcpy(&x, p + 8 * i, 8); v.push_back(double(x)); }
    } else if (type == "UInt8") {
      for (std::size_t i = 0; i < nbytes; ++i) v.push_back(double(static_cast<unsigned char>(p[i])));
    }
    out.data[name] = std::move(v);
    out.components[name] = comps;
  }
  const std::regex scalar("<DataArray type=\"Float64\" Name=\"(\\w+)\" NumberOfTuples=\"1\" format=\"ascii\">([^<]*)</DataArray>");
  for (auto it = std::sregex_iterator(head.begin(), head.end(), scalar); it != std::sregex_iterator(); ++it)
    out.field[(*it)[1]] = std::strtod(std::string((*it)[2]).c_str(), nullptr);
  return out;
}

}  // namespace grainlab::io
