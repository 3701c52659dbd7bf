// Labelled voxel volumes (segmented X-ray tomography): one integer label per voxel, 0 for
// background. Read from a TIFF stack (one page per z slice, libtiff; 8, 16 or 32-bit unsigned
// grey, one sample per pixel) or a MetaImage raw + header (.mhd: ObjectType Image, NDims 3,
// DimSize, ElementType MET_UCHAR | MET_USHORT | MET_UINT, ElementDataFile, optional
// BinaryDataByteOrderMSB and HeaderSize). Errors name the file and what is wrong.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace grainlab::imaging {

struct LabelVolume {
  std::array<int, 3> n{0, 0, 0};     // voxels along x, y, z
  std::vector<std::uint32_t> label;  // x fastest, then y, then z

  std::size_t index(int i, int j, int k) const { return (std::size_t(k) * n[1] + j) * n[0] + i; }
  std::uint32_t at(int i, int j, int k) const { return label[index(i, j, k)]; }
};

// By file name: .tif / .tiff -> TIFF stack, .mhd -> MetaImage.
LabelVolume read_label_volume(const std::string& path);
LabelVolume read_tiff_stack(const std::string& path);
LabelVolume read_metaimage(const std::string& path);
// Writes a TIFF stack of `bits` (8, 16 or 32) bits per voxel; throws if a label does not fit.
void write_tiff_stack(const std::string& path, const LabelVolume& v, int bits);

}  // namespace grainlab::imaging

namespace grainlab::imaging {

// Voxel bounding box of one label, inclusive.
struct LabelBox {
  std::array<int, 3> lo{0, 0, 0}, hi{-1, -1, -1};
  std::size_t voxels = 0;
};
// Boxes of every label > 0 present in the volume, in ascending label order (one pass).
std::vector<std::pair<std::uint32_t, LabelBox>> label_boxes(const LabelVolume& v);

}  // namespace grainlab::imaging
