// ColorVoxelMap exports: .bt (plain OcTree occupancy, the format octovis and octomap_server load),
// .ot (the ColorOcTree with colours) and .ply (occupied voxel centres with colour). Every file is
// written to a temporary sibling and renamed into place (sensors/atomic_file.h).
#include <cstring>
#include <fstream>
#include <sstream>

#include "map/color_voxel_map.h"
#include "map/color_voxel_map_impl.h"
#include "sensors/atomic_file.h"

namespace tofslam::map {

namespace {

bool WriteStream(const std::string& tmp, const std::function<bool(std::ostream&)>& write) {
  std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
  if (!out) return false;
  if (!write(out)) return false;
  out.flush();
  return static_cast<bool>(out);
}

}  // namespace

void ColorVoxelMap::WriteBt(const std::string& path) const {
  // A ColorOcTree's own writeBinary says "id ColorOcTree", which OcTree::readBinary (octovis,
  // octomap_server) rejects. The binary data section holds only the tree structure and two
  // occupancy bits per child, independent of the node type, so the ColorOcTree's data under an
  // OcTree header is exactly the .bt OcTree::writeBinaryConst would write for the same occupancy.
  // (Header written here: writeBinaryConst also prints progress to stderr; writeBinary would
  // turn the log-odds into max likelihood.)
  const octomap::ColorOcTree& tree = impl_->tree;
  WriteAtomicWith(path, [&](const std::string& tmp) {
    return WriteStream(tmp, [&](std::ostream& out) {
      out << "# Octomap OcTree binary file\n# written by tofslam\n#\n"
          << "id OcTree\nsize " << tree.size() << "\nres " << tree.getResolution() << "\ndata\n";
      tree.writeBinaryData(out);
      return static_cast<bool>(out);
    });
  });
}

void ColorVoxelMap::WriteOt(const std::string& path) const {
  // Not-lazy insertion keeps inner occupancies current but not inner colours (what viewers show
  // at coarse depth): refresh them first. (ColorOcTree::updateInnerOccupancy dereferences the
  // root without checking: an empty map would crash.)
  if (impl_->tree.getRoot() != nullptr) impl_->tree.updateInnerOccupancy();
  WriteAtomicWith(path, [&](const std::string& tmp) {
    return WriteStream(tmp, [&](std::ostream& out) { return impl_->tree.write(out); });
  });
}

void ColorVoxelMap::WritePly(const std::string& path) const {
  const std::vector<OccupiedVoxel> voxels = OccupiedVoxels();
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\n"
         << "comment tofslam occupied voxel centres, voxel size " << impl_->tree.getResolution()
         << " m\n"
         << "element vertex " << voxels.size() << "\n"
         << "property float x\nproperty float y\nproperty float z\n"
         << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  std::string content = header.str();
  const size_t header_size = content.size();
  constexpr size_t kVertexBytes = 3 * sizeof(float) + 3;
  content.resize(header_size + voxels.size() * kVertexBytes);
  char* out = content.data() + header_size;
  static_assert(sizeof(float) == 4, "PLY float is 32 bits");
  for (const OccupiedVoxel& v : voxels) {
    // x86 and ARM Linux are little-endian, as the header declares.
    const float xyz[3] = {static_cast<float>(v.center_m.x()), static_cast<float>(v.center_m.y()),
                          static_cast<float>(v.center_m.z())};
    std::memcpy(out, xyz, sizeof(xyz));
    std::memcpy(out + sizeof(xyz), v.rgb.data(), 3);
    out += kVertexBytes;
  }
  WriteFileAtomic(path, content);
}

}  // namespace tofslam::map
