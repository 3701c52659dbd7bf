// Template sources: a voxelised ellipsoid from a TIFF stack and from a MetaImage (mass
// properties against the analytic ones), closed STL meshes (exact distances and mass
// properties of a box), seeded sand-like grains, and the errors for bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "imaging/label_volume.hpp"
#include "shapes/sources.hpp"

namespace grainlab::shapes {
namespace {

const std::string kTmp = ::testing::TempDir();

// Ellipsoid (semi-axes in voxels, centre in voxel coordinates) as label 7 and a small ball as
// label 3 in one volume.
imaging::LabelVolume ellipsoid_volume(const Vec3& semi, const Vec3& centre, std::array<int, 3> n) {
  imaging::LabelVolume v;
  v.n = n;
  v.label.assign(std::size_t(n[0]) * n[1] * n[2], 0);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const Vec3 d{i - centre.x, j - centre.y, k - centre.z};
        if (d.x * d.x / (semi.x * semi.x) + d.y * d.y / (semi.y * semi.y) + d.z * d.z / (semi.z * semi.z) <= 1.0)
          v.label[v.index(i, j, k)] = 7;
        else if (norm(Vec3{i - 4.0, j - 4.0, k - 4.0}) <= 2.5)
          v.label[v.index(i, j, k)] = 3;
      }
  return v;
}

void expect_ellipsoid(const LevelSetShape& s, const Vec3& semi_m, const Vec3& centre_m, double voxel) {
  const double V = 4.0 / 3.0 * M_PI * semi_m.x * semi_m.y * semi_m.z;
  EXPECT_NEAR(s.volume / V, 1.0, 0.01);
  // Principal moments ascending: about the longest axis first. I_a = V/5 (b^2 + c^2).
  const double a2 = semi_m.x * semi_m.x, b2 = semi_m.y * semi_m.y, c2 = semi_m.z * semi_m.z;
  EXPECT_NEAR(s.inertia_per_density.x / (V / 5 * (b2 + c2)), 1.0, 0.02);
  EXPECT_NEAR(s.inertia_per_density.y / (V / 5 * (a2 + c2)), 1.0, 0.02);
  EXPECT_NEAR(s.inertia_per_density.z / (V / 5 * (a2 + b2)), 1.0, 0.02);
  EXPECT_LT(norm(s.source_centroid - centre_m), 0.1 * voxel);
  // The longest principal axis is the volume's x axis.
  EXPECT_GT(std::fabs(rotate(s.source_frame, Vec3{1, 0, 0}).x), 0.999);
}

TEST(ShapeSources, VoxelisedEllipsoidFromTiffStack) {
  const Vec3 semi{14.3, 10.2, 7.4};  // voxels
  const Vec3 centre{24.4, 20.1, 15.6};
  const imaging::LabelVolume v = ellipsoid_volume(semi, centre, {50, 42, 32});
  const std::string path = kTmp + "grainlab_ellipsoid.tif";
  imaging::write_tiff_stack(path, v, 16);
  const imaging::LabelVolume back = imaging::read_label_volume(path);
  ASSERT_EQ(back.n, v.n);
  EXPECT_EQ(back.label, v.label);
  const double h = 5e-5;  // 50 um voxels
  const ShapeSource src = voxel_source(back, 7, h, path);
  const LevelSetShape s = make_level_set_shape("grain", src, h, 1000);
  expect_ellipsoid(s, h * semi, h * centre, h);
  // The other label is a different grain.
  const ShapeSource ball = voxel_source(back, 3, h, path);
  EXPECT_LT(norm(ball.hi - ball.lo), 8 * h * std::sqrt(3.0));
  EXPECT_THROW(voxel_source(back, 5, h, path), InputError);
  // Every label's box in one pass.
  const auto boxes = imaging::label_boxes(back);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_EQ(boxes[0].first, 3u);
  EXPECT_EQ(boxes[1].first, 7u);
  EXPECT_EQ(boxes[1].second.lo[0], int(std::ceil(centre.x - semi.x)));
}

TEST(ShapeSources, MetaImageRawAndHeaderMatchesTiff) {
  const imaging::LabelVolume v = ellipsoid_volume({6.2, 5.1, 4.3}, {9.5, 8.2, 7.1}, {20, 18, 16});
  const std::string raw = kTmp + "grainlab_labels.raw", mhd = kTmp + "grainlab_labels.mhd";
  {
    std::ofstream f(raw, std::ios::binary);
    for (std::uint32_t l : v.label) {
      const std::uint16_t s = std::uint16_t(l);
      f.write(reinterpret_cast<const char*>(&s), 2);
    }
    std::ofstream h(mhd);
    h << "ObjectType = Image\nNDims = 3\nDimSize = 20 18 16\nElementType = MET_USHORT\n"
         "ElementSpacing = 0.05 0.05 0.05\nBinaryDataByteOrderMSB = False\nElementDataFile = grainlab_labels.raw\n";
  }
  const imaging::LabelVolume back = imaging::read_label_volume(mhd);
  EXPECT_EQ(back.n, v.n);
  EXPECT_EQ(back.label, v.label);
  // A header that promises more voxels than the raw file holds.
  {
    std::ofstream h(mhd);
    h << "NDims = 3\nDimSize = 20 18 17\nElementType = MET_USHORT\nElementDataFile = grainlab_labels.raw\n";
  }
  try {
    imaging::read_label_volume(mhd);
    ADD_FAILURE() << "short raw file accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grainlab_labels.raw"), std::string::npos) << e.what();
  }
}

TEST(ShapeSources, CorruptVolumesAreRefusedWithTheFileNamed) {
  const std::string bad = kTmp + "grainlab_garbage.tif";
  {
    std::ofstream f(bad, std::ios::binary);
    f << "this is not a TIFF file at all, just text";
  }
  for (const std::string& p : {bad, kTmp + "grainlab_missing.tif", kTmp + "grainlab_labels.nii"}) {
    try {
      imaging::read_label_volume(p);
      ADD_FAILURE() << p;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  }
}

// A box [-a, a] x [-b, b] x [-c, c] as 12 triangles, wound outwards (or inwards).
void write_box_stl(const std::string& path, const Vec3& half, bool binary, bool inwards, bool drop_one = false) {
  const Vec3 h = half;
  std::vector<std::array<Vec3, 3>> tris;
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {-1, 1}) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      auto corner = [&](double su, double sw) {
        Vec3 p;
        p[axis] = side * h[axis];
        p[u] = su * h[u];
        p[w] = sw * h[w];
        return p;
      };
      const Vec3 a = corner(-1, -1), b = corner(1, -1), c = corner(1, 1), d = corner(-1, 1);
      // (u, w, axis) is right-handed, so a b c is counter-clockwise seen from +axis.
      if ((side > 0) != inwards) { tris.push_back({a, b, c}); tris.push_back({a, c, d}); }
      else { tris.push_back({a, c, b}); tris.push_back({a, d, c}); }
    }
  if (drop_one) tris.pop_back();
  if (binary) {
    std::ofstream f(path, std::ios::binary);
    char header[80] = "grainlab test box";
    f.write(header, 80);
    const std::uint32_t n = std::uint32_t(tris.size());
    f.write(reinterpret_cast<const char*>(&n), 4);
    for (const auto& t : tris) {
      float rec[12] = {0, 0, 0};
      for (int v = 0; v < 3; ++v)
        for (int a = 0; a < 3; ++a) rec[3 + 3 * v + a] = float(t[v][a]);
      f.write(reinterpret_cast<const char*>(rec), 48);
      const std::uint16_t attr = 0;
      f.write(reinterpret_cast<const char*>(&attr), 2);
    }
  } else {
    std::ofstream f(path);
    f << "solid box\n";
    for (const auto& t : tris) {
      f << " facet normal 0 0 0\n  outer loop\n";
      for (const Vec3& p : t) f << "   vertex " << p.x << " " << p.y << " " << p.z << "\n";
      f << "  endloop\n endfacet\n";
    }
    f << "endsolid box\n";
  }
}

TEST(ShapeSources, StlBoxDistancesAndMassProperties) {
  const Vec3 half{2.0, 1.5, 1.0};  // mm
  for (bool binary : {false, true}) {
    const std::string path = kTmp + (binary ? "grainlab_box_bin.stl" : "grainlab_box.stl");
    write_box_stl(path, half, binary, /*inwards=*/binary);
    const ShapeSource src = mesh_source(path, 1e-3);
    EXPECT_NEAR(src.f({0, 0, 0}), -1e-3, 1e-12);                        // nearest face z = +-c
    EXPECT_NEAR(src.f({1.5e-3, 0, 0.2e-3}), -0.5e-3, 1e-12);            // nearest face x = a
    EXPECT_NEAR(src.f({3e-3, 0, 0}), 1e-3, 1e-12);                      // outside a face
    EXPECT_NEAR(src.f({3e-3, 2.5e-3, 0}), std::sqrt(2.0) * 1e-3, 1e-12);  // outside an edge
    EXPECT_NEAR(src.f({3e-3, 2.5e-3, 2e-3}), std::sqrt(3.0) * 1e-3, 1e-12);  // outside a corner
    const LevelSetShape s = make_level_set_shape("box", src.f, src.lo, src.hi, 0.1e-3, 1500);
    const double a = 4e-3, b = 3e-3, c = 2e-3, V = a * b * c;
    EXPECT_NEAR(s.volume / V, 1.0, 0.01) << binary;
    EXPECT_NEAR(s.inertia_per_density.x / (V / 12 * (b * b + c * c)), 1.0, 0.02);
    EXPECT_NEAR(s.inertia_per_density.z / (V / 12 * (a * a + b * b)), 1.0, 0.02);
  }
  const std::string open_path = kTmp + "grainlab_open.stl";
  write_box_stl(open_path, half, false, false, /*drop_one=*/true);
  try {
    mesh_source(open_path, 1e-3);
    ADD_FAILURE() << "open mesh accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
  }
}

TEST(ShapeSources, SandGrainsAreSeededAndControlled) {
  SandParams p;
  p.semi_axes = {1e-3, 0.7e-3, 0.5e-3};
  p.roughness = 0;
  const ShapeSource smooth = sand_source(p);
  const LevelSetShape e = make_level_set_shape("e", smooth.f, smooth.lo, smooth.hi, 5e-5, 1000);
  const double V = 4.0 / 3.0 * M_PI * 1e-3 * 0.7e-3 * 0.5e-3;
  EXPECT_NEAR(e.volume / V, 1.0, 0.005) << "roughness 0 is the ellipsoid";

  p.roughness = 0.12;
  p.seed = 4;
  const ShapeSource a = sand_source(p), b = sand_source(p);
  p.seed = 5;
  const ShapeSource c = sand_source(p);
  const Vec3 x{0.3e-3, 0.2e-3, 0.1e-3};
  EXPECT_EQ(a.f(x), b.f(x)) << "same seed, same grain";
  EXPECT_NE(a.f(x), c.f(x)) << "another seed, another grain";
  // The RMS of ln(r / r_ellipsoid) over directions is the requested roughness.
  double sum2 = 0;
  const int n = 4000;
  for (int q = 0; q < n; ++q) {
    const double z = 1.0 - (2.0 * q + 1.0) / n, rho = std::sqrt(1 - z * z), ph = 2.39996323 * q;
    const Vec3 u{rho * std::cos(ph), rho * std::sin(ph), z};
    const double re = 1.0 / std::sqrt(u.x * u.x / 1e-6 + u.y * u.y / 0.49e-6 + u.z * u.z / 0.25e-6);
    // Bisect the radius of the grain along u.
    double r0 = 0, r1 = 4e-3;
    for (int it = 0; it < 60; ++it) (a.f(0.5 * (r0 + r1) * u) < 0 ? r0 : r1) = 0.5 * (r0 + r1);
    sum2 += std::pow(std::log(0.5 * (r0 + r1) / re), 2);
  }
  EXPECT_NEAR(std::sqrt(sum2 / n) / 0.12, 1.0, 0.35);
  // Angularity moves the roughness to short wavelengths: the slope of the perturbation
  // ln(r / r_ellipsoid) between nearby directions (0.03 rad apart) is steeper for angularity 1
  // than for 0, at the same RMS.
  auto slope_rms = [&](double angularity) {
    SandParams q = p;
    q.angularity = angularity;
    const ShapeSource g = sand_source(q);
    auto radius = [&](const Vec3& u) {  // relative to the ellipsoid's
      double r0 = 0, r1 = 4e-3;
      for (int it = 0; it < 50; ++it) (g.f(0.5 * (r0 + r1) * u) < 0 ? r0 : r1) = 0.5 * (r0 + r1);
      return 0.5 * (r0 + r1) * std::sqrt(u.x * u.x / 1e-6 + u.y * u.y / 0.49e-6 + u.z * u.z / 0.25e-6);
    };
    double sum = 0;
    for (int k = 0; k < 1000; ++k) {
      const double z = 1.0 - (2.0 * k + 1.0) / 1000, rho = std::sqrt(1 - z * z), ph = 2.39996323 * k;
      const Vec3 u{rho * std::cos(ph), rho * std::sin(ph), z};
      const Vec3 t = normalized(cross(u, Vec3{0.3, 0.5, 0.8}));
      sum += std::pow(std::log(radius(normalized(u + 0.03 * t)) / radius(u)) / 0.03, 2);
    }
    return std::sqrt(sum / 1000);
  };
  EXPECT_GT(slope_rms(1.0), 1.5 * slope_rms(0.0));
}

}  // namespace
}  // namespace grainlab::shapes
