#include "core/binary_io.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>

namespace grainlab {

std::uint64_t fnv1a(const char* p, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < n; ++i) { h ^= static_cast<unsigned char>(p[i]); h *= 1099511628211ULL; }
  return h;
}

void write_file_atomic(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw InputError("cannot write " + tmp + " (is the folder writable?)");
    f.write(bytes.data(), std::streamsize(bytes.size()));
    f.flush();
    if (!f) throw InputError("writing " + tmp + " failed (disk full?)");
  }
  std::filesystem::rename(tmp, path);
}

void write_binary_file(const std::string& path, const char (&magic)[8], std::uint32_t version, const std::string& payload) {
  std::string buf(magic, 8);
  buf.append(reinterpret_cast<const char*>(&version), sizeof(version));
  buf += payload;
  const std::uint64_t sum = fnv1a(buf.data(), buf.size());
  buf.append(reinterpret_cast<const char*>(&sum), sizeof(sum));
  write_file_atomic(path, buf);
}

std::string read_binary_file(const std::string& path, const char (&magic)[8], std::uint32_t version, const char* what,
                             std::size_t& payload_at) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open " + what);
  std::string buf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (buf.size() < 8 + 4 + 8 || std::memcmp(buf.data(), magic, 8) != 0)
    throw InputError(path + ": not a grainlab " + what + " (bad magic number)");
  std::uint64_t stored;
  std::memcpy(&stored, buf.data() + buf.size() - 8, 8);
  if (fnv1a(buf.data(), buf.size() - 8) != stored)
    throw InputError(path + ": " + what + " checksum mismatch (file corrupt or truncated)");
  std::uint32_t v;
  std::memcpy(&v, buf.data() + 8, 4);
  if (v != version)
    throw InputError(path + ": " + what + " version " + std::to_string(v) + ", this grainlab reads version " +
                     std::to_string(version));
  buf.resize(buf.size() - 8);  // drop the checksum: readers see only magic, version, payload
  payload_at = 12;
  return buf;
}

}  // namespace grainlab
