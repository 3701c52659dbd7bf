#include "imaging/label_volume.hpp"

#include <algorithm>
#include <cctype>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <tiffio.h>

#include "core/error.hpp"

namespace grainlab::imaging {

namespace {

// libtiff reports through global handlers; keep its last message for our own error text.
thread_local std::string tiff_message;
void tiff_handler(const char* module, const char* fmt, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  tiff_message = (module ? std::string(module) + ": " : std::string()) + buf;
}

struct TiffFile {
  TIFF* t = nullptr;
  TiffFile(const std::string& path, const char* mode) {
    TIFFSetErrorHandler(tiff_handler);
    TIFFSetWarningHandler(nullptr);
    tiff_message.clear();
    t = TIFFOpen(path.c_str(), mode);
  }
  ~TiffFile() { if (t) TIFFClose(t); }
  TiffFile(const TiffFile&) = delete;
  TiffFile& operator=(const TiffFile&) = delete;
};

std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

}  // namespace

LabelVolume read_label_volume(const std::string& path) {
  const std::string e = lower_extension(path);
  if (e == ".tif" || e == ".tiff") return read_tiff_stack(path);
  if (e == ".mhd") return read_metaimage(path);
  throw InputError(path + ": unknown volume format \"" + e +
                   "\"; give a TIFF stack (.tif, .tiff) or a MetaImage header (.mhd) with its raw file");
}

LabelVolume read_tiff_stack(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file (a TIFF stack of labels was expected)");
  TiffFile f(path, "r");
  if (!f.t) throw InputError(path + ": not a readable TIFF file (" + tiff_message + ")");
  LabelVolume v;
  std::vector<unsigned char> line;
  int page = 0;
  do {
    std::uint32_t w = 0, h = 0;
    std::uint16_t bits = 1, spp = 1, format = SAMPLEFORMAT_UINT;
    TIFFGetField(f.t, TIFFTAG_IMAGEWIDTH, &w);
    TIFFGetField(f.t, TIFFTAG_IMAGELENGTH, &h);
    TIFFGetFieldDefaulted(f.t, TIFFTAG_BITSPERSAMPLE, &bits);
    TIFFGetFieldDefaulted(f.t, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(f.t, TIFFTAG_SAMPLEFORMAT, &format);
    const std::string where = path + ": page " + std::to_string(page + 1);
    if (spp != 1) throw InputError(where + ": " + std::to_string(spp) + " samples per pixel; labels need one (grey)");
    if (!(bits == 8 || bits == 16 || bits == 32) || !(format == SAMPLEFORMAT_UINT || format == SAMPLEFORMAT_INT))
      throw InputError(where + ": " + std::to_string(bits) + "-bit samples of format " + std::to_string(format) +
                       "; labels must be 8, 16 or 32-bit integers");
    if (TIFFIsTiled(f.t)) throw InputError(where + ": tiled TIFF; save the stack with strips (the usual layout)");
    if (page == 0) {
      if (w == 0 || h == 0) throw InputError(where + ": empty image");
      v.n = {int(w), int(h), 0};
    } else if (int(w) != v.n[0] || int(h) != v.n[1]) {
      throw InputError(where + ": " + std::to_string(w) + " x " + std::to_string(h) + " pixels, but page 1 has " +
                       std::to_string(v.n[0]) + " x " + std::to_string(v.n[1]));
    }
    line.resize(std::size_t(TIFFScanlineSize(f.t)));
    if (line.size() < std::size_t(w) * (bits / 8)) throw InputError(where + ": inconsistent scanline size");
    v.label.resize(v.label.size() + std::size_t(w) * h);
    std::uint32_t* out = v.label.data() + std::size_t(page) * w * h;
    for (std::uint32_t y = 0; y < h; ++y) {
      if (TIFFReadScanline(f.t, line.data(), y, 0) < 0)
        throw InputError(where + ", row " + std::to_string(y) + ": cannot be read (" + tiff_message + ")");
      for (std::uint32_t x = 0; x < w; ++x) {
        std::uint32_t value;
        if (bits == 8) value = line[x];
        else if (bits == 16) { std::uint16_t s; std::memcpy(&s, &line[2 * x], 2); value = s; }
        else std::memcpy(&value, &line[4 * x], 4);
        if (format == SAMPLEFORMAT_INT && (value >> (bits - 1)) & 1u)
          throw InputError(where + ": negative label at pixel (" + std::to_string(x) + ", " + std::to_string(y) + ")");
        out[std::size_t(y) * w + x] = value;
      }
    }
    ++page;
  } while (TIFFReadDirectory(f.t));
  v.n[2] = page;
  return v;
}

void write_tiff_stack(const std::string& path, const LabelVolume& v, int bits) {
  if (!(bits == 8 || bits == 16 || bits == 32)) throw InputError(path + ": bits per voxel must be 8, 16 or 32");
  const std::uint64_t top = bits == 32 ? 0xFFFFFFFFull : (1ull << bits) - 1;
  for (std::uint32_t l : v.label)
    if (l > top) throw InputError(path + ": label " + std::to_string(l) + " does not fit in " + std::to_string(bits) + " bits");
  TiffFile f(path, "w");
  if (!f.t) throw InputError(path + ": cannot be written (" + tiff_message + ")");
  std::vector<unsigned char> line(std::size_t(v.n[0]) * (bits / 8));
  for (int k = 0; k < v.n[2]; ++k) {
    TIFFSetField(f.t, TIFFTAG_IMAGEWIDTH, std::uint32_t(v.n[0]));
    TIFFSetField(f.t, TIFFTAG_IMAGELENGTH, std::uint32_t(v.n[1]));
    TIFFSetField(f.t, TIFFTAG_BITSPERSAMPLE, std::uint16_t(bits));
    TIFFSetField(f.t, TIFFTAG_SAMPLESPERPIXEL, std::uint16_t(1));
    TIFFSetField(f.t, TIFFTAG_SAMPLEFORMAT, std::uint16_t(SAMPLEFORMAT_UINT));
    TIFFSetField(f.t, TIFFTAG_PHOTOMETRIC, std::uint16_t(PHOTOMETRIC_MINISBLACK));
    TIFFSetField(f.t, TIFFTAG_PLANARCONFIG, std::uint16_t(PLANARCONFIG_CONTIG));
    TIFFSetField(f.t, TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(f.t, 0));
    TIFFSetField(f.t, TIFFTAG_SUBFILETYPE, std::uint32_t(FILETYPE_PAGE));
    TIFFSetField(f.t, TIFFTAG_PAGENUMBER, std::uint16_t(k), std::uint16_t(v.n[2]));
    for (int j = 0; j < v.n[1]; ++j) {
      for (int i = 0; i < v.n[0]; ++i) {
        const std::uint32_t l = v.at(i, j, k);
        if (bits == 8) line[i] = static_cast<unsigned char>(l);
        else if (bits == 16) { const auto s = std::uint16_t(l); std::memcpy(&line[2 * i], &s, 2); }
        else std::memcpy(&line[4 * i], &l, 4);
      }
      if (TIFFWriteScanline(f.t, line.data(), std::uint32_t(j), 0) < 0)
        throw InputError(path + ": write failed (" + tiff_message + ")");
    }
    if (!TIFFWriteDirectory(f.t)) throw InputError(path + ": write failed (" + tiff_message + ")");
  }
}

LabelVolume read_metaimage(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the MetaImage header");
  std::map<std::string, std::string> keys;
  std::string line;
  int lineno = 0;
  std::streamoff data_start = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) throw InputError(path + ":" + std::to_string(lineno) + ": expected 'Key = Value'");
    auto trim = [](std::string s) {
      s.erase(0, s.find_first_not_of(" \t"));
      s.erase(s.find_last_not_of(" \t") + 1);
      return s;
    };
    const std::string k = trim(line.substr(0, eq)), val = trim(line.substr(eq + 1));
    keys[k] = val;
    if (k == "ElementDataFile") { data_start = in.tellg(); break; }  // always the last key
  }
  auto need = [&](const char* k) -> const std::string& {
    auto it = keys.find(k);
    if (it == keys.end()) throw InputError(path + ": MetaImage header lacks " + std::string(k));
    return it->second;
  };
  if (need("NDims") != "3") throw InputError(path + ": NDims = " + keys["NDims"] + "; a label volume needs 3");
  if (keys.count("CompressedData") && keys["CompressedData"] != "False")
    throw InputError(path + ": compressed MetaImage data is not supported; save it uncompressed");
  if (keys.count("ElementNumberOfChannels") && keys["ElementNumberOfChannels"] != "1")
    throw InputError(path + ": ElementNumberOfChannels must be 1 for labels");
  LabelVolume v;
  {
    std::istringstream s(need("DimSize"));
    if (!(s >> v.n[0] >> v.n[1] >> v.n[2]) || v.n[0] <= 0 || v.n[1] <= 0 || v.n[2] <= 0)
      throw InputError(path + ": DimSize must be three positive integers");
  }
  const std::string& type = need("ElementType");
  int bytes;
  if (type == "MET_UCHAR") bytes = 1;
  else if (type == "MET_USHORT") bytes = 2;
  else if (type == "MET_UINT") bytes = 4;
  else throw InputError(path + ": ElementType " + type + "; labels must be MET_UCHAR, MET_USHORT or MET_UINT");
  const bool msb = keys.count("BinaryDataByteOrderMSB") && keys["BinaryDataByteOrderMSB"] == "True";
  const std::string& data_file = need("ElementDataFile");
  std::string raw_path = path;
  if (data_file != "LOCAL") {
    raw_path = (std::filesystem::path(path).parent_path() / data_file).string();
    data_start = 0;
  }
  if (keys.count("HeaderSize")) data_start += std::stoll(keys["HeaderSize"]);
  std::ifstream raw(raw_path, std::ios::binary);
  if (!raw) throw InputError(path + ": cannot open its data file \"" + raw_path + "\"");
  const std::size_t count = std::size_t(v.n[0]) * v.n[1] * v.n[2];
  std::vector<unsigned char> buf(count * bytes);
  raw.seekg(data_start);
  raw.read(reinterpret_cast<char*>(buf.data()), std::streamsize(buf.size()));
  if (std::size_t(raw.gcount()) != buf.size())
    throw InputError(raw_path + ": holds " + std::to_string(raw.gcount()) + " bytes of voxels, DimSize and ElementType in " +
                     path + " need " + std::to_string(buf.size()));
  v.label.resize(count);
  for (std::size_t q = 0; q < count; ++q) {
    std::uint32_t l = 0;
    for (int b = 0; b < bytes; ++b) {
      const int shift = msb ? 8 * (bytes - 1 - b) : 8 * b;
      l |= std::uint32_t(buf[q * bytes + b]) << shift;
    }
    v.label[q] = l;
  }
  return v;
}

}  // namespace grainlab::imaging

namespace grainlab::imaging {

std::vector<std::pair<std::uint32_t, LabelBox>> label_boxes(const LabelVolume& v) {
  std::map<std::uint32_t, LabelBox> boxes;
  for (int k = 0; k < v.n[2]; ++k)
    for (int j = 0; j < v.n[1]; ++j)
      for (int i = 0; i < v.n[0]; ++i) {
        const std::uint32_t l = v.at(i, j, k);
        if (l == 0) continue;
        LabelBox& b = boxes[l];
        if (b.voxels++ == 0) { b.lo = {i, j, k}; b.hi = {i, j, k}; continue; }
        b.lo = {std::min(b.lo[0], i), std::min(b.lo[1], j), std::min(b.lo[2], k)};
        b.hi = {std::max(b.hi[0], i), std::max(b.hi[1], j), std::max(b.hi[2], k)};
      }
  return {boxes.begin(), boxes.end()};
}

}  // namespace grainlab::imaging
