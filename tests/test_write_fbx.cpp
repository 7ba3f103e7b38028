// write_fbx against truth: a strict reader of our own walks every record (end offsets,
// property lengths, null sentinels, footer) and reads the rig back; Blender imports it
// upright at true size with working skin.
#include "skelseg/io/write_fbx.h"

#include <gtest/gtest.h>

#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <variant>

#include "skelseg/core/error.h"
#include "support/export_test_rig.h"
#include "support/testing.h"

namespace skelseg {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

// A decoded FBX record.
struct Record {
  std::string name;
  using Value = std::variant<int64_t, double, std::string, std::vector<double>, std::vector<int64_t>>;
  std::vector<Value> props;
  std::string types;  // one type code per property
  std::vector<Record> children;

  const Record* child(const std::string& n) const {
    for (const Record& c : children) {
      if (c.name == n) return &c;
    }
    return nullptr;
  }
  std::vector<const Record*> all(const std::string& n) const {
    std::vector<const Record*> out;
    for (const Record& c : children) {
      if (c.name == n) out.push_back(&c);
    }
    return out;
  }
  const std::string& str(size_t i) const { return std::get<std::string>(props.at(i)); }
  int64_t integer(size_t i) const { return std::get<int64_t>(props.at(i)); }
  double real(size_t i) const { return std::get<double>(props.at(i)); }
  const std::vector<double>& reals(size_t i) const { return std::get<std::vector<double>>(props.at(i)); }
  const std::vector<int64_t>& integers(size_t i) const {
    return std::get<std::vector<int64_t>>(props.at(i));
  }
};

// Reads binary FBX 7.4 strictly: any inconsistency is a test failure with the offset.
class StrictReader {
 public:
  explicit StrictReader(const std::string& bytes) : b_(bytes) {}

  Record read_file() {
    Record root;
    const std::string magic("Kaydara FBX Binary  \0\x1a\0", 23);
    if (b_.compare(0, 23, magic) != 0) fail("bad magic");
    at_ = 23;
    if (u32() != 7400) fail("version is not 7400");
    while (true) {
      if (is_null_record()) {
        at_ += 13;
        break;
      }
      root.children.push_back(record());
    }
    // Footer: id (16), 4 zeros, zero padding to 16 (1..16 bytes), version, 120 zeros,
    // magic (16); nothing after.
    at_ += 16;
    expect_zeros(4);
    const size_t pad = 16 - at_ % 16;
    expect_zeros(pad);
    if (u32() != 7400) fail("footer version");
    expect_zeros(120);
    const unsigned char magic_end[16] = {0xf8, 0x5a, 0x8c, 0x6a, 0xde, 0xf5, 0xd9, 0x7e,
                                         0xec, 0xe9, 0x0c, 0xe3, 0x75, 0x8f, 0x29, 0x0b};
    if (std::memcmp(take(16), magic_end, 16) != 0) fail("footer magic");
    if (at_ != b_.size()) fail("trailing bytes after the footer");
    return root;
  }
  size_t records_read() const { return records_; }
  size_t sentinels_read() const { return sentinels_; }
  size_t compressed_arrays_read() const { return compressed_arrays_; }

 private:
  Record record() {
    const size_t start = at_;
    const uint32_t end = u32(), count = u32(), length = u32();
    if (end <= start || end > b_.size()) fail("end offset out of the file");
    Record r;
    const uint8_t name_length = static_cast<uint8_t>(*take(1));
    r.name.assign(take(name_length), name_length);
    const size_t props_start = at_;
    for (uint32_t i = 0; i < count; ++i) property(r);
    if (at_ - props_start != length) fail(r.name + ": property length mismatch");
    // Children up to a null record; a record with no properties has the null record too.
    if (at_ < end) {
      while (at_ + 13 < end) r.children.push_back(record());
      if (!is_null_record()) fail(r.name + ": missing null sentinel");
      at_ += 13;
      ++sentinels_;
    }
    if (at_ != end) fail(r.name + ": end offset mismatch");
    const bool needs_sentinel = !r.children.empty() || count == 0;
    const bool has_sentinel = end - props_start > length;
    if (needs_sentinel != has_sentinel) fail(r.name + ": sentinel where none belongs, or none where one does");
    ++records_;
    return r;
  }
  void property(Record& r) {
    const char type = *take(1);
    r.types.push_back(type);
    switch (type) {
      case 'Y': r.props.emplace_back(int64_t(scalar<int16_t>())); break;
      case 'C': r.props.emplace_back(int64_t(scalar<uint8_t>())); break;
      case 'I': r.props.emplace_back(int64_t(scalar<int32_t>())); break;
      case 'L': r.props.emplace_back(scalar<int64_t>()); break;
      case 'F': r.props.emplace_back(double(scalar<float>())); break;
      case 'D': r.props.emplace_back(scalar<double>()); break;
      case 'S':
      case 'R': {
        const uint32_t n = u32();
        r.props.emplace_back(std::string(take(n), n));
        break;
      }
      case 'd': r.props.emplace_back(array<double, double>()); break;
      case 'f': r.props.emplace_back(array<float, double>()); break;
      case 'i': r.props.emplace_back(array<int32_t, int64_t>()); break;
      case 'l': r.props.emplace_back(array<int64_t, int64_t>()); break;
      default: fail(std::string("unknown property type ") + type);
    }
  }
  template <class T>
  T scalar() {
    T v;
    std::memcpy(&v, take(sizeof v), sizeof v);
    return v;
  }
  template <class T, class Out>
  std::vector<Out> array() {
    const uint32_t count = u32(), encoding = u32(), bytes = u32();
    if (encoding > 1) fail("unknown array encoding");
    const char* p = take(bytes);
    std::string inflated;
    if (encoding == 1) {  // a zlib stream of count elements
      ++compressed_arrays_;
      inflated.resize(size_t(count) * sizeof(T));
      uLongf size = uLongf(inflated.size());
      if (uncompress(reinterpret_cast<Bytef*>(&inflated[0]), &size, reinterpret_cast<const Bytef*>(p), bytes) != Z_OK ||
          size != inflated.size())
        fail("compressed array does not inflate to its count");
      p = inflated.data();
    } else if (bytes != count * sizeof(T)) {
      fail("array byte length mismatch");
    }
    std::vector<Out> out(count);
    for (uint32_t i = 0; i < count; ++i) {
      T v;
      std::memcpy(&v, p + i * sizeof(T), sizeof v);
      out[i] = static_cast<Out>(v);
    }
    return out;
  }
  bool is_null_record() const {
    if (at_ + 13 > b_.size()) return false;
    for (size_t i = 0; i < 13; ++i) {
      if (b_[at_ + i] != 0) return false;
    }
    return true;
  }
  void expect_zeros(size_t n) {
    const char* p = take(n);
    for (size_t i = 0; i < n; ++i) {
      if (p[i] != 0) fail("non-zero padding");
    }
  }
  uint32_t u32() { return scalar<uint32_t>(); }
  const char* take(size_t n) {
    if (at_ + n > b_.size()) fail("truncated");
    const char* p = b_.data() + at_;
    at_ += n;
    return p;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error("FBX at byte " + std::to_string(at_) + ": " + why);
  }

  const std::string& b_;
  size_t at_ = 0;
  size_t records_ = 0, sentinels_ = 0, compressed_arrays_ = 0;
};

const Record* property70(const Record& owner, const std::string& name) {
  const Record* p70 = owner.child("Properties70");
  if (!p70) return nullptr;
  for (const Record* p : p70->all("P")) {
    if (p->str(0) == name) return p;
  }
  return nullptr;
}

std::string object_name(const Record& r) {
  const std::string& full = r.str(1);
  return full.substr(0, full.find(std::string("\0\1", 2)));
}

TEST(WriteFbx, StrictReaderWalksEveryRecordAndReadsTheRigBack) {
  ScratchDir dir("write_fbx_structure");
  const Rig rig = testing::cylinder_rig();
  const fs::path path = dir / "cylinder.fbx";
  write_fbx(rig, path.string());
  const std::string bytes = testing::read_text(path);
  StrictReader reader(bytes);
  Record root;
  ASSERT_NO_THROW(root = reader.read_file());
  EXPECT_GT(reader.records_read(), 100u);
  EXPECT_GT(reader.sentinels_read(), 20u);
  // The big arrays (vertices, indices, normals, colours, clusters) are zlib streams.
  EXPECT_GE(reader.compressed_arrays_read(), 5u);
  for (const char* top : {"FBXHeaderExtension", "FileId", "CreationTime", "Creator", "GlobalSettings",
                          "Documents", "References", "Definitions", "Objects", "Connections"}) {
    EXPECT_EQ(root.all(top).size(), 1u) << top;
  }

  // Upright (+Y up) and metres: 1 unit = 100 cm.
  const Record& settings = *root.child("GlobalSettings");
  ASSERT_TRUE(property70(settings, "UpAxis"));
  EXPECT_EQ(property70(settings, "UpAxis")->integer(4), 1);
  EXPECT_EQ(property70(settings, "UpAxisSign")->integer(4), 1);
  EXPECT_EQ(property70(settings, "UnitScaleFactor")->real(4), 100.0);

  const Record& objects = *root.child("Objects");
  const auto geometries = objects.all("Geometry");
  ASSERT_EQ(geometries.size(), 1u);
  const Record& geometry = *geometries[0];
  const size_t n = rig.mesh.vertex_count();
  const auto& vertices = geometry.child("Vertices")->reals(0);
  ASSERT_EQ(vertices.size(), 3 * n);
  for (size_t v = 0; v < n; ++v) {
    for (int a = 0; a < 3; ++a) ASSERT_EQ(vertices[3 * v + a], rig.mesh.positions[v][a]);
  }
  const auto& corners = geometry.child("PolygonVertexIndex")->integers(0);
  ASSERT_EQ(corners.size(), 3 * rig.mesh.triangles.size());
  for (size_t t = 0; t < rig.mesh.triangles.size(); ++t) {
    EXPECT_EQ(corners[3 * t], rig.mesh.triangles[t][0]);
    EXPECT_EQ(corners[3 * t + 1], rig.mesh.triangles[t][1]);
    EXPECT_EQ(corners[3 * t + 2], -1 - rig.mesh.triangles[t][2]);  // negative closes it
  }
  const Record& normals = *geometry.child("LayerElementNormal");
  EXPECT_EQ(normals.child("MappingInformationType")->str(0), "ByVertice");
  const auto& normal_values = normals.child("Normals")->reals(0);
  ASSERT_EQ(normal_values.size(), 3 * n);
  for (size_t v = 0; v < n; ++v) {
    for (int a = 0; a < 3; ++a) ASSERT_NEAR(normal_values[3 * v + a], rig.mesh.normals[v][a], 1e-6);
  }
  const Record& colors = *geometry.child("LayerElementColor");
  const auto& rgba = colors.child("Colors")->reals(0);
  const auto& color_index = colors.child("ColorIndex")->integers(0);
  ASSERT_EQ(color_index.size(), corners.size());
  for (size_t c = 0; c < color_index.size(); ++c) {
    const int64_t v = color_index[c];
    ASSERT_EQ(v, corners[c] < 0 ? -1 - corners[c] : corners[c]);
    for (int a = 0; a < 3; ++a) ASSERT_EQ(std::lround(255 * rgba[4 * v + a]), rig.mesh.colors[v][a]);
    ASSERT_EQ(rgba[4 * v + 3], 1.0);
  }
  ASSERT_TRUE(geometry.child("Layer"));
  EXPECT_EQ(geometry.child("Layer")->all("LayerElement").size(), 2u);

  // Models: the mesh and one LimbNode per joint, each joint with its NodeAttribute.
  std::map<int64_t, const Record*> by_id;
  for (const Record& r : objects.children) by_id[r.integer(0)] = &r;
  std::map<std::string, int64_t> joint_id;
  int64_t mesh_model = 0;
  for (const Record* model : objects.all("Model")) {
    if (model->str(2) == "LimbNode") joint_id[object_name(*model)] = model->integer(0);
    if (model->str(2) == "Mesh") mesh_model = model->integer(0);
  }
  ASSERT_EQ(joint_id.size(), rig.joints.size());
  ASSERT_NE(mesh_model, 0);
  std::multimap<int64_t, int64_t> parents;  // child -> parent (OO)
  std::multimap<int64_t, int64_t> children;
  for (const Record* c : root.child("Connections")->all("C")) {
    EXPECT_EQ(c->str(0), "OO");
    parents.emplace(c->integer(1), c->integer(2));
    children.emplace(c->integer(2), c->integer(1));
  }
  auto model_parent = [&](int64_t id) -> int64_t {
    for (auto [it, end] = parents.equal_range(id); it != end; ++it) {
      if (it->second == 0 || by_id.at(it->second)->name == "Model") return it->second;
    }
    return -1;
  };
  EXPECT_EQ(model_parent(mesh_model), 0);
  EXPECT_EQ(parents.find(geometry.integer(0))->second, mesh_model);
  for (size_t j = 0; j < rig.joints.size(); ++j) {
    const RigJoint& joint = rig.joints[j];
    ASSERT_TRUE(joint_id.count(joint.name)) << joint.name;
    const int64_t id = joint_id[joint.name];
    EXPECT_EQ(model_parent(id), joint.parent < 0 ? 0 : joint_id[rig.joints[joint.parent].name]);
    const Eigen::Vector3d local =
        joint.parent < 0 ? joint.position : joint.position - rig.joints[joint.parent].position;
    const Record* translation = property70(*by_id[id], "Lcl Translation");
    ASSERT_TRUE(translation) << joint.name;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(translation->real(4 + a), local[a], 1e-12);
    int attributes = 0;
    for (auto [it, end] = children.equal_range(id); it != end; ++it) {
      const Record& r = *by_id.at(it->second);
      if (r.name == "NodeAttribute" && r.str(2) == "LimbNode") ++attributes;
    }
    EXPECT_EQ(attributes, 1) << joint.name;
  }

  // Skin: connected to the geometry; one cluster per joint holding that joint's weights.
  int64_t skin = 0;
  for (const Record* d : objects.all("Deformer")) {
    if (d->str(2) == "Skin") skin = d->integer(0);
  }
  ASSERT_NE(skin, 0);
  EXPECT_EQ(parents.find(skin)->second, geometry.integer(0));
  std::vector<std::map<int64_t, double>> expected(rig.joints.size());
  for (size_t v = 0; v < n; ++v) {
    for (int k = 0; k < kMaxSkinInfluences; ++k) {
      if (rig.skin.weights[v][k] > 0) expected[rig.skin.joints[v][k]][v] = rig.skin.weights[v][k];
    }
  }
  size_t clusters = 0;
  for (const Record* d : objects.all("Deformer")) {
    if (d->str(2) != "Cluster") continue;
    ++clusters;
    EXPECT_EQ(parents.find(d->integer(0))->second, skin);
    int64_t bone = 0;
    for (auto [it, end] = children.equal_range(d->integer(0)); it != end; ++it) bone = it->second;
    size_t j = 0;
    while (j < rig.joints.size() && joint_id[rig.joints[j].name] != bone) ++j;
    ASSERT_LT(j, rig.joints.size()) << "cluster without its joint";
    const auto& indexes = d->child("Indexes")->integers(0);
    const auto& weights = d->child("Weights")->reals(0);
    ASSERT_EQ(indexes.size(), weights.size());
    std::map<int64_t, double> got;
    for (size_t i = 0; i < indexes.size(); ++i) got[indexes[i]] = weights[i];
    EXPECT_EQ(got, expected[j]) << rig.joints[j].name;
    const auto& transform = d->child("Transform")->reals(0);
    const auto& link = d->child("TransformLink")->reals(0);
    ASSERT_EQ(transform.size(), 16u);
    ASSERT_EQ(link.size(), 16u);
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(transform[12 + a], -rig.joints[j].position[a]);
      EXPECT_EQ(link[12 + a], rig.joints[j].position[a]);
    }
  }
  EXPECT_EQ(clusters, rig.joints.size());

  // BindPose: the mesh and every joint, joints at their positions.
  const auto poses = objects.all("Pose");
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0]->str(2), "BindPose");
  const auto pose_nodes = poses[0]->all("PoseNode");
  EXPECT_EQ(pose_nodes.size(), 1 + rig.joints.size());
  EXPECT_EQ(poses[0]->child("NbPoseNodes")->integer(0), static_cast<int64_t>(pose_nodes.size()));
  for (size_t j = 0; j < rig.joints.size(); ++j) {
    bool found = false;
    for (const Record* p : pose_nodes) {
      if (p->child("Node")->integer(0) != joint_id[rig.joints[j].name]) continue;
      found = true;
      const auto& m = p->child("Matrix")->reals(0);
      for (int a = 0; a < 3; ++a) EXPECT_EQ(m[12 + a], rig.joints[j].position[a]);
    }
    EXPECT_TRUE(found) << rig.joints[j].name;
  }
}

TEST(WriteFbx, SameRigSameBytes) {
  const Rig rig = testing::cylinder_rig();
  EXPECT_EQ(fbx_bytes(rig), fbx_bytes(rig));
}

TEST(WriteFbx, StrictReaderCatchesAMissingSentinel) {
  // The reader must be able to fail: drop the 13 zero bytes that close Objects' last child.
  const std::string good = fbx_bytes(testing::cylinder_rig());
  std::string bad = good;
  const size_t at = bad.find("Connections");
  ASSERT_NE(at, std::string::npos);
  bad.erase(at - 13 - 13, 13);  // a record header is 13 bytes before its name
  StrictReader reader(bad);
  EXPECT_THROW(reader.read_file(), std::runtime_error);
}

TEST(WriteFbx, BlenderImportsItUprightWithWorkingSkin) {
  const std::string missing = testing::blender_missing();
  if (!missing.empty()) GTEST_SKIP() << "Blender check not run: " << missing;
  ScratchDir dir("write_fbx_blender");
  const Rig rig = testing::cylinder_rig();
  write_fbx(rig, (dir / "cylinder.fbx").string());
  const testing::CommandResult result = testing::run_blender_check(dir / "cylinder.fbx", rig, "spine");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("blender_check_rig: {"), std::string::npos) << result.output;
}

// The texture travels inside the .fbx (a Video's Content) and Blender hangs it on the
// material's base colour, with the UVs of every corner.
TEST(WriteFbx, BlenderImportsTheEmbeddedTextureOnTheMaterial) {
  const std::string missing = testing::blender_missing();
  if (!missing.empty()) GTEST_SKIP() << "Blender check not run: " << missing;
  ScratchDir dir("write_fbx_blender_textured");
  const Rig rig = testing::textured_cylinder_rig();
  write_fbx(rig, (dir / "textured.fbx").string());
  // Only the .fbx: Blender must not find the image beside it.
  ASSERT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
  const testing::CommandResult result = testing::run_blender_check(dir / "textured.fbx", rig, "spine");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find("\"texture\": {\"uvs\""), std::string::npos) << result.output;
}

TEST(WriteFbx, BadRigIsAnInputErrorAndNothingIsWritten) {
  ScratchDir dir("write_fbx_bad");
  const std::string path = (dir / "bad.fbx").string();
  Rig rig = testing::cylinder_rig();
  rig.mesh.triangles[3][1] = 100000;
  EXPECT_EQ(testing::error_of([&] { write_fbx(rig, path); }),
            path + ":mesh/triangles/3: vertex 100000 out of range (410 vertices)");
  EXPECT_FALSE(fs::exists(path));
  try {
    write_fbx(testing::cylinder_rig(), (dir / "missing" / "a.fbx").string());
    ADD_FAILURE() << "no error";
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "missing" / "a.fbx").string()), std::string::npos);
  }
}

}  // namespace
}  // namespace skelseg
