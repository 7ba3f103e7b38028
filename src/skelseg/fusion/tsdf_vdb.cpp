#include "skelseg/fusion/tsdf_vdb.h"

#include <fcntl.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <cstring>
#include <random>
#include <sstream>
#include <vector>

#include "skelseg/core/digest.h"
#include "skelseg/core/error.h"

namespace skelseg {

namespace {

void ensure_openvdb() {
  static const bool initialized = (openvdb::initialize(), true);  // thread-safe static init
  (void)initialized;
}

constexpr char kRawMagic[8] = {'S', 'K', 'T', 'S', 'D', 'F', '0', '1'};
constexpr int kLeafDim = 8;  // OpenVDB's default leaf is 8^3, our build blocks match it

// Index -> world, as OpenVDB's row-vector Mat4d (element (r,c) of the Eigen column-vector
// matrix A is stored at (c,r)).
openvdb::math::Transform::Ptr make_transform(const VolumeGrid& grid) {
  Eigen::Matrix4d index_to_local = Eigen::Matrix4d::Identity();
  index_to_local.topLeftCorner<3, 3>() *= grid.voxel_size;
  index_to_local.topRightCorner<3, 1>().setConstant(0.5 * grid.voxel_size);
  const Eigen::Matrix4d a = grid.grid_to_world.matrix() * index_to_local;
  openvdb::math::Mat4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(c, r) = a(r, c);
  return openvdb::math::Transform::createLinearTransform(m);
}

openvdb::math::Mat4d to_vdb_matrix(const Eigen::Isometry3d& t) {
  openvdb::math::Mat4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(c, r) = t.matrix()(r, c);
  return m;
}

// Builds one tree from the volume, leaf by leaf in parallel: value(v) for voxels with
// weight > 0, active; everything else background.
template <typename GridT, typename ValueFn>
typename GridT::Ptr build_grid(const TsdfVolume& volume, const typename GridT::ValueType& background,
                               ValueFn value) {
  using LeafT = typename GridT::TreeType::LeafNodeType;
  const VolumeGrid& g = volume.grid;
  const Eigen::Vector3i blocks = (g.dims.array() + kLeafDim - 1) / kLeafDim;
  const size_t n_blocks = size_t(blocks.x()) * blocks.y() * blocks.z();
  std::vector<LeafT*> leaves(n_blocks, nullptr);
  tbb::parallel_for(size_t(0), n_blocks, [&](size_t b) {
    const int i0 = int(b % blocks.x()) * kLeafDim, j0 = int((b / blocks.x()) % blocks.y()) * kLeafDim,
              k0 = int(b / (size_t(blocks.x()) * blocks.y())) * kLeafDim;
    LeafT* leaf = nullptr;
    for (int k = k0; k < std::min(k0 + kLeafDim, g.dims.z()); ++k)
      for (int j = j0; j < std::min(j0 + kLeafDim, g.dims.y()); ++j)
        for (int i = i0; i < std::min(i0 + kLeafDim, g.dims.x()); ++i) {
          const size_t v = g.index(i, j, k);
          if (!(volume.weight[v] > 0)) continue;
          if (!leaf) leaf = new LeafT(openvdb::Coord(i0, j0, k0), background, false);
          leaf->setValueOn(LeafT::coordToOffset(openvdb::Coord(i, j, k)), value(v));
        }
    leaves[b] = leaf;
  });
  typename GridT::Ptr grid = GridT::create(background);
  for (LeafT* leaf : leaves)
    if (leaf) grid->tree().addLeaf(leaf);  // the tree takes ownership
  grid->setTransform(make_transform(g));
  return grid;
}

// Copies every active voxel of grid into the dense volume via store(index, value).
template <typename GridT, typename StoreFn>
void scatter_grid(const GridT& grid, const VolumeGrid& g, const std::string& source,
                  const std::string& name, StoreFn store) {
  using LeafT = typename GridT::TreeType::LeafNodeType;
  std::vector<const LeafT*> leaves;
  grid.tree().getNodes(leaves);
  bool outside = false;
  tbb::parallel_for(size_t(0), leaves.size(), [&](size_t l) {
    for (auto it = leaves[l]->cbeginValueOn(); it; ++it) {
      const openvdb::Coord c = it.getCoord();
      if (c.x() < 0 || c.y() < 0 || c.z() < 0 || c.x() >= g.dims.x() || c.y() >= g.dims.y() ||
          c.z() >= g.dims.z()) {
        outside = true;  // benign race: only ever set to true
        continue;
      }
      store(g.index(c.x(), c.y(), c.z()), *it);
    }
  });
  // Active tiles (not leaves) would be voxels we did not write: they do not occur in
  // grids we make, and are rejected rather than silently dropped.
  if (grid.tree().activeTileCount() > 0)
    throw InputError(source, "grid '" + name + "'", "has active tiles; expected voxels only");
  if (outside)
    throw InputError(source, "grid '" + name + "'", "has active voxels outside skelseg_dims");
}

template <typename GridT>
typename GridT::ConstPtr find_grid(const openvdb::GridPtrVec& grids, const std::string& name,
                                   const std::string& source) {
  for (const openvdb::GridBase::Ptr& g : grids) {
    if (!g || g->getName() != name) continue;
    if (auto typed = openvdb::gridConstPtrCast<GridT>(g)) return typed;
    throw InputError(source, "grid '" + name + "'",
                     "has type " + g->type() + ", expected " + GridT::gridType());
  }
  throw InputError(source, "grid '" + name + "'", "missing");
}

template <typename T>
T require_meta(const openvdb::GridBase& grid, const std::string& key, const std::string& source) {
  auto meta = grid.getMetadata<openvdb::TypedMetadata<T>>(key);
  if (!meta)
    throw InputError(source, "grid 'tsdf' metadata '" + key + "'",
                     "missing or not of type " + openvdb::TypedMetadata<T>::staticTypeName());
  return meta->value();
}

}  // namespace

openvdb::GridPtrVec tsdf_to_vdb(const TsdfVolume& volume) {
  ensure_openvdb();
  const size_t n = volume.grid.count();
  if (volume.tsdf.size() != n || volume.weight.size() != n || volume.color.size() != 3 * n ||
      volume.color_weight.size() != n)
    throw InternalError("tsdf_to_vdb: volume is not allocated for its grid");
  const float trunc = volume.truncation;
  auto tsdf = build_grid<openvdb::FloatGrid>(volume, trunc, [&](size_t v) { return volume.tsdf[v]; });
  tsdf->setName("tsdf");
  tsdf->setGridClass(openvdb::GRID_UNKNOWN);
  const VolumeGrid& g = volume.grid;
  tsdf->insertMeta("skelseg_dims", openvdb::Vec3IMetadata(openvdb::Vec3i(g.dims.x(), g.dims.y(), g.dims.z())));
  tsdf->insertMeta("skelseg_voxel_size", openvdb::DoubleMetadata(g.voxel_size));
  tsdf->insertMeta("skelseg_grid_to_world", openvdb::Mat4DMetadata(to_vdb_matrix(g.grid_to_world)));
  tsdf->insertMeta("skelseg_truncation", openvdb::FloatMetadata(trunc));

  auto weight = build_grid<openvdb::FloatGrid>(volume, 0.0f, [&](size_t v) { return volume.weight[v]; });
  weight->setName("weight");

  auto color = build_grid<openvdb::Vec3SGrid>(volume, openvdb::Vec3s(0.0f), [&](size_t v) {
    const uint8_t* c = &volume.color[3 * v];
    return openvdb::Vec3s(c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f);
  });
  color->setName("color");
  color->setVectorType(openvdb::VEC_INVARIANT);

  auto color_weight =
      build_grid<openvdb::FloatGrid>(volume, 0.0f, [&](size_t v) { return volume.color_weight[v]; });
  color_weight->setName("color_weight");
  return {tsdf, weight, color, color_weight};
}

TsdfVolume tsdf_from_vdb(const openvdb::GridPtrVec& grids, const std::string& source) {
  ensure_openvdb();
  auto tsdf = find_grid<openvdb::FloatGrid>(grids, "tsdf", source);
  auto weight = find_grid<openvdb::FloatGrid>(grids, "weight", source);
  auto color = find_grid<openvdb::Vec3SGrid>(grids, "color", source);
  auto color_weight = find_grid<openvdb::FloatGrid>(grids, "color_weight", source);

  VolumeGrid g;
  const openvdb::Vec3i dims = require_meta<openvdb::Vec3i>(*tsdf, "skelseg_dims", source);
  g.dims = Eigen::Vector3i(dims.x(), dims.y(), dims.z());
  if ((g.dims.array() < 1).any() || (g.dims.array() > 4096).any())
    throw InputError(source, "grid 'tsdf' metadata 'skelseg_dims'", "expected dims in [1, 4096]");
  g.voxel_size = require_meta<double>(*tsdf, "skelseg_voxel_size", source);
  if (!(g.voxel_size > 0) || !std::isfinite(g.voxel_size))
    throw InputError(source, "grid 'tsdf' metadata 'skelseg_voxel_size'", "expected a positive size");
  const openvdb::math::Mat4d m =
      require_meta<openvdb::math::Mat4d>(*tsdf, "skelseg_grid_to_world", source);
  Eigen::Matrix4d a;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a(r, c) = m(c, r);
  g.grid_to_world.matrix() = a;
  const float trunc = require_meta<float>(*tsdf, "skelseg_truncation", source);
  if (!(trunc > 0) || !std::isfinite(trunc))
    throw InputError(source, "grid 'tsdf' metadata 'skelseg_truncation'", "expected a positive number");

  TsdfVolume volume;
  volume.allocate(g, trunc);
  scatter_grid(*tsdf, g, source, "tsdf", [&](size_t v, float x) { volume.tsdf[v] = x; });
  scatter_grid(*weight, g, source, "weight", [&](size_t v, float x) { volume.weight[v] = x; });
  scatter_grid(*color, g, source, "color", [&](size_t v, const openvdb::Vec3s& x) {
    for (int c = 0; c < 3; ++c)
      volume.color[3 * v + c] = uint8_t(std::lround(std::clamp(x[c], 0.0f, 1.0f) * 255.0f));
  });
  scatter_grid(*color_weight, g, source, "color_weight",
               [&](size_t v, float x) { volume.color_weight[v] = x; });
  return volume;
}

namespace {
// OpenVDB stamps every file it writes with a random UUID (header bytes 21..56, as text),
// so two writes of the same volume would differ. Replacing it with a UUID made from the
// digest of the rest of the file makes the output a function of the volume alone
// (byte-identical reruns, content-addressable outputs); identical content, identical id.
void make_file_uuid_deterministic(const std::filesystem::path& path) {
  constexpr std::streamoff kUuidOffset = 8 + 4 + 4 + 4 + 1;  // magic, file version, library version, offsets flag
  constexpr size_t kUuidLength = 36;
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const size_t end = size_t(kUuidOffset) + kUuidLength;
  if (!file || bytes.size() < end) throw InternalError("cannot reread " + path.string());
  const std::string old = bytes.substr(size_t(kUuidOffset), kUuidLength);
  if (old[8] != '-' || old[13] != '-' || old[18] != '-' || old[23] != '-') {
    throw InternalError("unexpected OpenVDB header layout in " + path.string());
  }
  std::string hex = digest_of(bytes.data() + end, bytes.size() - end);  // 32 hex characters
  hex[12] = '4';  // RFC 4122 version 4 layout, as OpenVDB's own UUIDs
  const std::string uuid =
      hex.substr(0, 8) + "-" + hex.substr(8, 4) + "-" + hex.substr(12, 4) + "-" + hex.substr(16, 4) + "-" + hex.substr(20, 12);
  file.clear();
  file.seekp(kUuidOffset);
  file.write(uuid.data(), std::streamsize(uuid.size()));
  file.close();
  if (!file) throw InternalError("cannot write " + path.string());
}
}  // namespace

void write_tsdf_vdb(const std::filesystem::path& path, const TsdfVolume& volume) {
  const openvdb::GridPtrVec grids = tsdf_to_vdb(volume);
  const std::filesystem::path folder = path.parent_path().empty() ? "." : path.parent_path();
  std::random_device random;
  const std::filesystem::path temp =
      folder / ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                std::to_string(random()));
  try {
    openvdb::io::File file(temp.string());
    file.write(grids);
    file.close();
    make_file_uuid_deterministic(temp);
    // Flush to disk before the rename makes the file visible under its final name.
    const int fd = ::open(temp.c_str(), O_RDONLY);
    if (fd < 0 || ::fsync(fd) != 0) {
      if (fd >= 0) ::close(fd);
      throw InternalError("cannot fsync " + temp.string() + ": " + std::strerror(errno));
    }
    ::close(fd);
    std::filesystem::rename(temp, path);
  } catch (const openvdb::Exception& e) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    throw InternalError("cannot write " + path.string() + ": " + e.what());
  } catch (const std::filesystem::filesystem_error& e) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    throw InternalError("cannot write " + path.string() + ": " + e.what());
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    throw;
  }
}

TsdfVolume read_tsdf_vdb(const std::filesystem::path& path) {
  ensure_openvdb();
  if (!std::filesystem::is_regular_file(path)) throw InputError(path.string(), "", "no such file");
  openvdb::GridPtrVec grids;
  try {
    openvdb::io::File file(path.string());
    file.open(false);  // no delayed loading: we read every voxel, and from several threads
    grids = *file.getGrids();
    file.close();
  } catch (const std::exception& e) {  // OpenVDB errors, or bad_alloc from a corrupt file
    throw InputError(path.string(), "", std::string("not a readable .vdb file: ") + e.what());
  }
  return tsdf_from_vdb(grids, path.string());
}

std::string serialize_tsdf(const TsdfVolume& volume) {
  const VolumeGrid& g = volume.grid;
  const size_t n = g.count();
  if (volume.tsdf.size() != n || volume.weight.size() != n || volume.color.size() != 3 * n ||
      volume.color_weight.size() != n)
    throw InternalError("serialize_tsdf: volume is not allocated for its grid");
  int32_t dims[3] = {g.dims.x(), g.dims.y(), g.dims.z()};
  double matrix[16];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) matrix[4 * r + c] = g.grid_to_world.matrix()(r, c);
  std::string out;
  out.resize(sizeof kRawMagic + sizeof dims + sizeof(double) + sizeof matrix + sizeof(float) +
             n * (3 * sizeof(float) + 3));
  char* p = out.data();
  auto put = [&p](const void* data, size_t bytes) {
    std::memcpy(p, data, bytes);
    p += bytes;
  };
  put(kRawMagic, sizeof kRawMagic);
  put(dims, sizeof dims);
  put(&g.voxel_size, sizeof(double));
  put(matrix, sizeof matrix);
  put(&volume.truncation, sizeof(float));
  put(volume.tsdf.data(), n * sizeof(float));
  put(volume.weight.data(), n * sizeof(float));
  put(volume.color.data(), 3 * n);
  put(volume.color_weight.data(), n * sizeof(float));
  return out;
}

std::string serialize_tsdf_vdb_stream(const TsdfVolume& volume) {
  const openvdb::GridPtrVec grids = tsdf_to_vdb(volume);
  std::ostringstream os(std::ios_base::binary);
  openvdb::io::Stream(os).write(grids);
  return os.str();
}

TsdfVolume deserialize_tsdf(const std::string& bytes, const std::string& source) {
  if (bytes.size() < sizeof kRawMagic || std::memcmp(bytes.data(), kRawMagic, sizeof kRawMagic) != 0) {
    ensure_openvdb();
    openvdb::GridPtrVec grids;
    try {
      std::istringstream is(bytes, std::ios_base::binary);
      openvdb::io::Stream stream(is, /*delayLoad=*/false);
      grids = *stream.getGrids();
    } catch (const std::exception& e) {
      // Corrupt streams surface as OpenVDB errors, or as bad_alloc from garbage sizes.
      throw InputError(source, "", std::string("neither a raw TSDF dump nor a VDB stream: ") + e.what());
    }
    return tsdf_from_vdb(grids, source);
  }
  const char* p = bytes.data() + sizeof kRawMagic;
  const char* end = bytes.data() + bytes.size();
  auto get = [&](void* data, size_t n) {
    if (size_t(end - p) < n) throw InputError(source, "", "truncated raw TSDF dump");
    std::memcpy(data, p, n);
    p += n;
  };
  int32_t dims[3];
  double matrix[16];
  VolumeGrid g;
  float trunc = 0;
  get(dims, sizeof dims);
  get(&g.voxel_size, sizeof(double));
  get(matrix, sizeof matrix);
  get(&trunc, sizeof(float));
  for (int a = 0; a < 3; ++a)
    if (dims[a] < 1 || dims[a] > 4096) throw InputError(source, "dims", "expected dims in [1, 4096]");
  g.dims = Eigen::Vector3i(dims[0], dims[1], dims[2]);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) g.grid_to_world.matrix()(r, c) = matrix[4 * r + c];
  const size_t n = g.count();
  if (size_t(end - p) != n * (3 * sizeof(float) + 3))
    throw InputError(source, "", "raw TSDF dump has the wrong size for its dims");
  TsdfVolume volume;
  volume.grid = g;
  volume.truncation = trunc;
  volume.tsdf.resize(n);
  volume.weight.resize(n);
  volume.color.resize(3 * n);
  volume.color_weight.resize(n);
  get(volume.tsdf.data(), n * sizeof(float));
  get(volume.weight.data(), n * sizeof(float));
  get(volume.color.data(), 3 * n);
  get(volume.color_weight.data(), n * sizeof(float));
  return volume;
}

}  // namespace skelseg
