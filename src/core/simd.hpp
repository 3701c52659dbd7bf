// Batches of doubles for the contact kernels (ADR 0004). The kernels are templates on their
// number type `Real`: `double` (one contact, the scalar path) or `Pack` (kWidth contacts, one
// per lane). Both run the same IEEE operations in the same order, so with contraction off
// (the contact sources are built with -ffp-contract=off) every lane gives the bits the scalar
// path gives. The width is the build's: 8 with AVX-512, 4 with AVX2, 2 with SSE2
// (std::experimental::native_simd under the -march of the build).
#pragma once
#include <cstddef>
#include <cstdint>
#include <experimental/simd>
#include <type_traits>

#include "core/kernel.hpp"
#include "core/vec3.hpp"

namespace grainlab::simd {

namespace stdx = std::experimental;
using Pack = stdx::native_simd<double>;
using PackMask = Pack::mask_type;
constexpr int kWidth = int(Pack::size());

// The instruction set the width comes from, for reports.
constexpr const char* kIsa =
#if defined(__AVX512F__)
    "AVX-512";
#elif defined(__AVX2__)
    "AVX2";
#elif defined(__AVX__)
    "AVX";
#elif defined(__SSE2__)
    "SSE2";
#else
    "scalar";
#endif

// Three packs: lane l holds the Vec3 of contact l.
struct PackVec3 {
  Pack x = 0, y = 0, z = 0;
};

GL_KERNEL PackVec3 operator+(const PackVec3& a, const PackVec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
GL_KERNEL PackVec3 operator-(const PackVec3& a, const PackVec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
GL_KERNEL PackVec3 operator-(const PackVec3& a) { return {-a.x, -a.y, -a.z}; }
GL_KERNEL PackVec3 operator*(const Pack& s, const PackVec3& a) { return {s * a.x, s * a.y, s * a.z}; }
GL_KERNEL PackVec3& operator+=(PackVec3& a, const PackVec3& b) { a = a + b; return a; }
GL_KERNEL PackVec3& operator-=(PackVec3& a, const PackVec3& b) { a = a - b; return a; }
GL_KERNEL PackVec3& operator*=(PackVec3& a, const Pack& s) { a = s * a; return a; }
// The same association as the Vec3 functions: (x x + y y) + z z.
GL_KERNEL Pack dot(const PackVec3& a, const PackVec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
GL_KERNEL PackVec3 cross(const PackVec3& a, const PackVec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
GL_KERNEL Pack norm2(const PackVec3& a) { return dot(a, a); }

// The vector type of a number type: Vec3 for double, PackVec3 for Pack.
template <class Real> struct VecOf { using type = Vec3; };
template <> struct VecOf<Pack> { using type = PackVec3; };
template <class Real> using Vec = typename VecOf<Real>::type;
template <class Real> constexpr int width = std::is_same_v<Real, Pack> ? kWidth : 1;

// Branch-free choice, lane by lane. (Both arguments are evaluated: a lane not chosen may hold
// an inf or a NaN; nothing traps.)
GL_KERNEL double select(bool m, double a, double b) { return m ? a : b; }
GL_KERNEL Pack select(const PackMask& m, Pack a, const Pack& b) {
  stdx::where(!m, a) = b;
  return a;
}
GL_KERNEL Vec3 select(bool m, const Vec3& a, const Vec3& b) { return m ? a : b; }
GL_KERNEL PackVec3 select(const PackMask& m, const PackVec3& a, const PackVec3& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}

// (GCC 12 takes the undefined pass-through operand of some AVX-512 intrinsics for an
// uninitialised variable: a false positive.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
GL_KERNEL double sqrt(double x) { return std::sqrt(x); }
GL_KERNEL Pack sqrt(const Pack& x) { return stdx::sqrt(x); }

// Whether any / every lane is set: to skip work no lane needs (the values are the same).
GL_KERNEL bool any(bool m) { return m; }
GL_KERNEL bool any(const PackMask& m) { return stdx::any_of(m); }
GL_KERNEL bool all(bool m) { return m; }
GL_KERNEL bool all(const PackMask& m) { return stdx::all_of(m); }

// Lanes gathered from an array: lane l holds base[index[l]] (index holds kWidth entries for a
// Pack, one for a double). Lane by lane: on the machine measured (AMD EPYC, ADR 0004) this beat
// the AVX-512 gather instruction by 20 %, and masked row loads with a transpose by nothing.
template <class Real>
GL_KERNEL Real gather(const double* base, const std::uint32_t* index) {
  if constexpr (std::is_same_v<Real, double>) return base[index[0]];
  else return Pack([&](auto l) { return base[index[l]]; });
}

template <class Real>
GL_KERNEL Vec<Real> gather(const Vec3* base, const std::uint32_t* index) {
  if constexpr (std::is_same_v<Real, double>) {
    return base[index[0]];
  } else {
    return {Pack([&](auto l) { return base[index[l]].x; }), Pack([&](auto l) { return base[index[l]].y; }),
            Pack([&](auto l) { return base[index[l]].z; })};
  }
}

// The inverse: base[index[l]] = lane l, for the lanes l < count.
GL_KERNEL void scatter(double* base, const std::uint32_t* index, double v, int) { base[index[0]] = v; }
GL_KERNEL void scatter(double* base, const std::uint32_t* index, const Pack& v, int count) {
  alignas(64) double lanes[kWidth];
  v.copy_to(lanes, stdx::vector_aligned);
  for (int l = 0; l < count; ++l) base[index[l]] = lanes[l];
}
GL_KERNEL void scatter(Vec3* base, const std::uint32_t* index, const Vec3& v, int) { base[index[0]] = v; }
GL_KERNEL void scatter(Vec3* base, const std::uint32_t* index, const PackVec3& v, int count) {
  alignas(64) double lx[kWidth], ly[kWidth], lz[kWidth];
  v.x.copy_to(lx, stdx::vector_aligned);
  v.y.copy_to(ly, stdx::vector_aligned);
  v.z.copy_to(lz, stdx::vector_aligned);
  for (int l = 0; l < count; ++l) base[index[l]] = {lx[l], ly[l], lz[l]};
}

// Lanes l < count to out[l] (contiguous).
GL_KERNEL void store(Vec3* out, const Vec3& v, int) { out[0] = v; }
GL_KERNEL void store(Vec3* out, const PackVec3& v, int count) {
  alignas(64) double lx[kWidth], ly[kWidth], lz[kWidth];
  v.x.copy_to(lx, stdx::vector_aligned);
  v.y.copy_to(ly, stdx::vector_aligned);
  v.z.copy_to(lz, stdx::vector_aligned);
  for (int l = 0; l < count; ++l) out[l] = {lx[l], ly[l], lz[l]};
}

#pragma GCC diagnostic pop

}  // namespace grainlab::simd
