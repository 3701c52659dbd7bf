// Self-describing binary files (checkpoints, level-set template libraries): an 8-byte magic,
// a version, the payload, and an FNV-1a checksum of everything before it. Written to a temp
// file and renamed, so a file on disk is always complete; a truncated or corrupt one is an
// InputError naming the file.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.hpp"

namespace grainlab {

struct BinaryWriter {
  std::string buf;
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(std::uint64_t(v.size()));
    if (!v.empty()) buf.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void str(const std::string& s) {
    pod(std::uint64_t(s.size()));
    buf.append(s);
  }
};

struct BinaryReader {
  const std::string& buf;
  std::size_t at;
  std::string path;  // for messages
  void need(std::size_t n) const {
    if (at + n > buf.size()) throw InputError(path + ": file is truncated");
  }
  template <class T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, buf.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
  template <class T>
  void vec(std::vector<T>& v) {
    const auto n = pod<std::uint64_t>();
    if (n > buf.size()) throw InputError(path + ": file is corrupt (bad array length)");
    need(n * sizeof(T));
    v.resize(n);
    if (n) std::memcpy(v.data(), buf.data() + at, n * sizeof(T));
    at += n * sizeof(T);
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string s = buf.substr(at, n);
    at += n;
    return s;
  }
};

// FNV-1a hash of n bytes (the checksum of these files).
std::uint64_t fnv1a(const char* p, std::size_t n);

// Writes magic + version + payload + checksum to path (atomically).
// Writes `bytes` to path + ".tmp", then renames it onto path: readers never see a half-written
// file. Throws InputError naming the file if it cannot be written.
void write_file_atomic(const std::string& path, const std::string& bytes);
void write_binary_file(const std::string& path, const char (&magic)[8], std::uint32_t version, const std::string& payload);
// Reads and checks a file written by write_binary_file; returns the whole buffer and sets
// `payload_at` to the first payload byte. `what` names the kind of file in messages.
std::string read_binary_file(const std::string& path, const char (&magic)[8], std::uint32_t version, const char* what,
                             std::size_t& payload_at);

}  // namespace grainlab
