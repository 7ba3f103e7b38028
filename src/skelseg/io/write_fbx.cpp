#include "skelseg/io/write_fbx.h"

#include <zlib.h>

#include <cstring>
#include <limits>
#include <unordered_map>
#include <vector>

#include "skelseg/core/error.h"
#include "skelseg/io/check_rig_for_export.h"
#include "skelseg/io/write_file_atomically.h"

namespace skelseg {
namespace {

constexpr uint32_t kFbxVersion = 7400;
constexpr size_t kSentinelBytes = 13;  // a null record: three uint32 and a name length

// Streams FBX node records into one byte string, patching each record's end offset,
// property count and property length when the record closes.
class FbxWriter {
 public:
  explicit FbxWriter(std::string& out) : out_(out) {}

  void begin(const char* name) {
    if (!open_.empty()) {
      close_properties(open_.back());
      open_.back().has_children = true;
    }
    Record record;
    record.start = out_.size();
    out_.append(12, '\0');
    const size_t length = std::strlen(name);
    out_.push_back(static_cast<char>(length));
    out_.append(name, length);
    record.properties_start = out_.size();
    open_.push_back(record);
  }
  void end() {
    Record& record = open_.back();
    close_properties(record);
    // Children end with a null record; so does a record with no properties, which
    // is how a reader tells "Name: {}" from "Name:".
    if (record.has_children || record.count == 0) out_.append(kSentinelBytes, '\0');
    patch(record.start, offset(out_.size()));
    open_.pop_back();
  }

  void i16(int16_t v) { scalar('Y', v); }
  void boolean(bool v) { scalar('C', static_cast<uint8_t>(v ? 1 : 0)); }
  void i32(int32_t v) { scalar('I', v); }
  void f64(double v) { scalar('D', v); }
  void i64(int64_t v) { scalar('L', v); }
  void string(const std::string& s) { blob('S', s.data(), s.size()); }
  void raw(const void* data, size_t bytes) { blob('R', data, bytes); }
  void f64_array(const std::vector<double>& v) { array('d', v.data(), v.size()); }
  void i32_array(const std::vector<int32_t>& v) { array('i', v.data(), v.size()); }

  // Shorthands for the common leaf records.
  void leaf_i32(const char* name, int32_t v) {
    begin(name);
    i32(v);
    end();
  }
  void leaf_i64(const char* name, int64_t v) {
    begin(name);
    i64(v);
    end();
  }
  void leaf_string(const char* name, const std::string& v) {
    begin(name);
    string(v);
    end();
  }
  void leaf_f64_array(const char* name, const std::vector<double>& v) {
    begin(name);
    f64_array(v);
    end();
  }
  void leaf_i32_array(const char* name, const std::vector<int32_t>& v) {
    begin(name);
    i32_array(v);
    end();
  }
  // Properties70 entries: P: name, type, label, flags, value(s).
  void p_int(const char* name, int32_t v) {
    p_head(name, "int", "Integer", "");
    i32(v);
    end();
  }
  void p_double(const char* name, double v) {
    p_head(name, "double", "Number", "");
    f64(v);
    end();
  }
  void p_vector(const char* name, const char* type, const Eigen::Vector3d& v) {
    p_head(name, type, "", "A");
    f64(v.x());
    f64(v.y());
    f64(v.z());
    end();
  }
  void p_string(const char* name, const char* type, const std::string& v) {
    p_head(name, type, "", "");
    string(v);
    end();
  }
  void p_object(const char* name) {
    p_head(name, "object", "", "");
    end();
  }

 private:
  struct Record {
    size_t start = 0;
    size_t properties_start = 0;
    uint32_t count = 0;
    bool properties_closed = false;
    bool has_children = false;
  };

  void p_head(const char* name, const char* type, const char* label, const char* flags) {
    begin("P");
    string(name);
    string(type);
    string(label);
    string(flags);
  }
  template <class T>
  void scalar(char type, T v) {
    out_.push_back(type);
    append(&v, sizeof v);
    ++open_.back().count;
  }
  void blob(char type, const void* data, size_t bytes) {
    out_.push_back(type);
    uint32_t length = offset(bytes);
    append(&length, 4);
    append(data, bytes);
    ++open_.back().count;
  }
  // Arrays of kCompressFrom bytes or more are zlib streams (encoding 1) at level 1, as
  // Blender's exporter and Autodesk's converter write them; smaller ones raw (encoding 0).
  static constexpr size_t kCompressFrom = 128;
  template <class T>
  void array(char type, const T* data, size_t count) {
    out_.push_back(type);
    const size_t raw = count * sizeof(T);
    if (raw < kCompressFrom) {
      const uint32_t header[3] = {offset(count), 0, offset(raw)};
      append(header, sizeof header);
      append(data, raw);
    } else {
      uLongf packed = compressBound(uLong(raw));
      scratch_.resize(packed);
      if (compress2(reinterpret_cast<Bytef*>(&scratch_[0]), &packed, reinterpret_cast<const Bytef*>(data), uLong(raw),
                    1) != Z_OK)
        throw InternalError("fbx: zlib could not compress an array of " + std::to_string(raw) + " bytes");
      const uint32_t header[3] = {offset(count), 1, offset(packed)};
      append(header, sizeof header);
      append(scratch_.data(), packed);
    }
    ++open_.back().count;
  }
  void close_properties(Record& record) {
    if (record.properties_closed) return;
    record.properties_closed = true;
    patch(record.start + 4, record.count);
    patch(record.start + 8, offset(out_.size() - record.properties_start));
  }
  void append(const void* data, size_t bytes) {
    out_.append(static_cast<const char*>(data), bytes);
  }
  void patch(size_t at, uint32_t value) { std::memcpy(&out_[at], &value, 4); }
  static uint32_t offset(size_t n) {
    // FBX 7.4 records address the file with uint32 offsets.
    if (n > std::numeric_limits<uint32_t>::max()) {
      throw InternalError("FBX 7.4 cannot hold more than 4 GiB");
    }
    return static_cast<uint32_t>(n);
  }

  std::string& out_;
  std::string scratch_;  // a compressed array, before it is appended
  std::vector<Record> open_;
};

// FBX object names carry their class after "\0\1".
std::string object_name(const std::string& name, const char* cls) {
  return name + std::string("\0\1", 2) + cls;
}

// Column-major 4x4 translation, as FBX matrices are stored.
std::vector<double> translation_matrix(const Eigen::Vector3d& t) {
  return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, t.x(), t.y(), t.z(), 1};
}

// A fixed FileId, creation time and footer code that readers (Blender, the FBX SDK)
// accept as a set; fixed so that the same rig always gives the same bytes.
const unsigned char kFileId[16] = {0x28, 0xb3, 0x2a, 0xeb, 0xb6, 0x24, 0xcc, 0xc2,
                                   0xbf, 0xc8, 0xb0, 0x2a, 0xa9, 0x2b, 0xfc, 0xf1};
const char kCreationTime[] = "1970-01-01 10:00:00:000";
const unsigned char kFooterId[16] = {0xfa, 0xbc, 0xab, 0x09, 0xd0, 0xc8, 0xd4, 0x66,
                                     0xb1, 0x76, 0xfb, 0x83, 0x1c, 0xf7, 0x26, 0x7e};
const unsigned char kFooterMagic[16] = {0xf8, 0x5a, 0x8c, 0x6a, 0xde, 0xf5, 0xd9, 0x7e,
                                        0xec, 0xe9, 0x0c, 0xe3, 0x75, 0x8f, 0x29, 0x0b};

}  // namespace

std::string fbx_bytes(const Rig& rig, const std::string& source, const std::string& name) {
  check_rig_for_export(rig, source);
  const Mesh& mesh = rig.mesh;
  const size_t n = mesh.vertex_count();
  const size_t joints = rig.joints.size();
  const std::string& given = name.empty() ? rig.name : name;
  const std::string mesh_name = given.empty() ? "mesh" : given;
  const std::string creator = std::string("skelseg ") + SKELSEG_VERSION;

  // Object ids: any distinct non-zero int64 (0 is the scene root).
  const int64_t geometry_id = 1000;
  const int64_t mesh_model_id = 1001;
  const int64_t skin_id = 1002;
  const int64_t pose_id = 1003;
  const int64_t material_id = 1004;
  const int64_t texture_id = 1005;
  const int64_t video_id = 1006;
  const bool textured = !rig.texture.empty();
  const std::string texture_file = mesh_name + ".png";  // the embedded image's name
  auto joint_id = [](size_t j) { return static_cast<int64_t>(10000 + 3 * j); };
  auto attribute_id = [](size_t j) { return static_cast<int64_t>(10001 + 3 * j); };
  auto cluster_id = [](size_t j) { return static_cast<int64_t>(10002 + 3 * j); };

  std::string out;
  // Rough size, to append without reallocating: vertex arrays, indices, clusters.
  out.reserve(200 * joints + n * (24 + 24 + 32 + 4 * 12) + mesh.triangles.size() * 24 + 4096 +
              (textured ? rig.texture.png.size() + mesh.triangles.size() * 60 : 0));
  out.append("Kaydara FBX Binary  ", 20);
  out.append("\0\x1a\0", 3);
  out.append(reinterpret_cast<const char*>(&kFbxVersion), 4);
  FbxWriter w(out);

  w.begin("FBXHeaderExtension");
  w.leaf_i32("FBXHeaderVersion", 1003);
  w.leaf_i32("FBXVersion", kFbxVersion);
  w.leaf_i32("EncryptionType", 0);
  w.begin("CreationTimeStamp");
  w.leaf_i32("Version", 1000);
  w.leaf_i32("Year", 1970); w.leaf_i32("Month", 1); w.leaf_i32("Day", 1);
  w.leaf_i32("Hour", 10); w.leaf_i32("Minute", 0); w.leaf_i32("Second", 0);
  w.leaf_i32("Millisecond", 0);
  w.end();
  w.leaf_string("Creator", creator);
  w.end();
  w.begin("FileId"); w.raw(kFileId, sizeof kFileId); w.end();
  w.leaf_string("CreationTime", kCreationTime);
  w.leaf_string("Creator", creator);

  w.begin("GlobalSettings");
  w.leaf_i32("Version", 1000);
  w.begin("Properties70");
  w.p_int("UpAxis", 1); w.p_int("UpAxisSign", 1);
  w.p_int("FrontAxis", 2); w.p_int("FrontAxisSign", 1);
  w.p_int("CoordAxis", 0); w.p_int("CoordAxisSign", 1);
  w.p_int("OriginalUpAxis", 1); w.p_int("OriginalUpAxisSign", 1);
  w.p_double("UnitScaleFactor", 100.0);
  w.p_double("OriginalUnitScaleFactor", 100.0);
  w.end();
  w.end();

  w.begin("Documents");
  w.leaf_i32("Count", 1);
  w.begin("Document"); w.i64(1); w.string("Scene"); w.string("Scene");
  w.begin("Properties70");
  w.p_object("SourceObject");
  w.p_string("ActiveAnimStackName", "KString", "");
  w.end();
  w.leaf_i64("RootNode", 0);
  w.end();
  w.end();

  w.begin("References"); w.end();

  // Object counts by type: models (mesh + joints), attributes, geometry, deformers
  // (skin + clusters), pose.
  w.begin("Definitions");
  w.leaf_i32("Version", 100);
  w.leaf_i32("Count", static_cast<int32_t>(1 + (1 + joints) + joints + 1 + (1 + joints) + 1 + (textured ? 3 : 0)));
  auto object_type = [&](const char* type, size_t count) {
    w.begin("ObjectType"); w.string(type);
    w.leaf_i32("Count", static_cast<int32_t>(count));
    w.end();
  };
  object_type("GlobalSettings", 1);
  object_type("Model", 1 + joints);
  object_type("NodeAttribute", joints);
  object_type("Geometry", 1);
  object_type("Deformer", 1 + joints);
  object_type("Pose", 1);
  if (textured) {
    object_type("Material", 1);
    object_type("Texture", 1);
    object_type("Video", 1);
  }
  w.end();

  w.begin("Objects");
  {
    w.begin("Geometry"); w.i64(geometry_id); w.string(object_name(mesh_name, "Geometry"));
    w.string("Mesh");
    std::vector<double> values(3 * n);
    for (size_t v = 0; v < n; ++v) {
      for (int a = 0; a < 3; ++a) values[3 * v + a] = mesh.positions[v][a];
    }
    w.leaf_f64_array("Vertices", values);
    std::vector<int32_t> corners(3 * mesh.triangles.size());
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      corners[3 * t] = mesh.triangles[t][0];
      corners[3 * t + 1] = mesh.triangles[t][1];
      corners[3 * t + 2] = ~mesh.triangles[t][2];  // -(i+1) closes the polygon
    }
    w.leaf_i32_array("PolygonVertexIndex", corners);
    w.leaf_i32("GeometryVersion", 124);

    w.begin("LayerElementNormal"); w.i32(0);
    w.leaf_i32("Version", 101);
    w.leaf_string("Name", "");
    w.leaf_string("MappingInformationType", "ByVertice");
    w.leaf_string("ReferenceInformationType", "Direct");
    for (size_t v = 0; v < n; ++v) {
      const Eigen::Vector3d u = mesh.normals[v].cast<double>().normalized();
      for (int a = 0; a < 3; ++a) values[3 * v + a] = u[a];
    }
    w.leaf_f64_array("Normals", values);
    w.end();

    w.begin("LayerElementColor"); w.i32(0);
    w.leaf_i32("Version", 101);
    w.leaf_string("Name", "Col");
    w.leaf_string("MappingInformationType", "ByPolygonVertex");
    w.leaf_string("ReferenceInformationType", "IndexToDirect");
    std::vector<double> colors(4 * n);
    for (size_t v = 0; v < n; ++v) {
      for (int a = 0; a < 3; ++a) colors[4 * v + a] = mesh.colors[v][a] / 255.0;
      colors[4 * v + 3] = 1.0;
    }
    w.leaf_f64_array("Colors", colors);
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      for (int c = 0; c < 3; ++c) corners[3 * t + c] = mesh.triangles[t][c];
    }
    w.leaf_i32_array("ColorIndex", corners);
    w.end();

    if (textured) {
      // UVs per polygon corner, deduplicated; FBX's v runs up the image (glTF's down).
      w.begin("LayerElementUV"); w.i32(0);
      w.leaf_i32("Version", 101);
      w.leaf_string("Name", "UVMap");
      w.leaf_string("MappingInformationType", "ByPolygonVertex");
      w.leaf_string("ReferenceInformationType", "IndexToDirect");
      std::vector<double> uv;
      std::vector<int32_t> uv_index(3 * mesh.triangles.size());
      std::unordered_map<uint64_t, int32_t> seen;
      for (size_t t = 0; t < mesh.triangles.size(); ++t)
        for (int c = 0; c < 3; ++c) {
          const Eigen::Vector2f& q = rig.texture.corner_uv[t][size_t(c)];
          uint32_t bits[2];
          std::memcpy(&bits[0], &q.x(), 4);
          std::memcpy(&bits[1], &q.y(), 4);
          auto [it, fresh] = seen.emplace((uint64_t(bits[0]) << 32) | bits[1], int32_t(uv.size() / 2));
          if (fresh) {
            uv.push_back(q.x());
            uv.push_back(1.0 - double(q.y()));
          }
          uv_index[3 * t + size_t(c)] = it->second;
        }
      w.leaf_f64_array("UV", uv);
      w.leaf_i32_array("UVIndex", uv_index);
      w.end();
      w.begin("LayerElementMaterial"); w.i32(0);
      w.leaf_i32("Version", 101);
      w.leaf_string("Name", "");
      w.leaf_string("MappingInformationType", "AllSame");
      w.leaf_string("ReferenceInformationType", "IndexToDirect");
      w.leaf_i32_array("Materials", std::vector<int32_t>{0});
      w.end();
    }

    w.begin("Layer"); w.i32(0);
    w.leaf_i32("Version", 100);
    std::vector<const char*> layers = {"LayerElementNormal", "LayerElementColor"};
    if (textured) {
      layers.push_back("LayerElementUV");
      layers.push_back("LayerElementMaterial");
    }
    for (const char* type : layers) {
      w.begin("LayerElement");
      w.leaf_string("Type", type);
      w.leaf_i32("TypedIndex", 0);
      w.end();
    }
    w.end();
    w.end();  // Geometry
  }

  auto model_common = [&]() {
    w.leaf_i32("Version", 232);
    w.begin("Shading"); w.boolean(true); w.end();
    w.leaf_string("Culling", "CullingOff");
  };
  w.begin("Model"); w.i64(mesh_model_id); w.string(object_name(mesh_name, "Model"));
  w.string("Mesh");
  model_common();
  w.end();
  for (size_t j = 0; j < joints; ++j) {
    const RigJoint& joint = rig.joints[j];
    const Eigen::Vector3d local =
        joint.parent < 0 ? joint.position : joint.position - rig.joints[joint.parent].position;
    w.begin("NodeAttribute"); w.i64(attribute_id(j));
    w.string(object_name(joint.name, "NodeAttribute")); w.string("LimbNode");
    w.leaf_string("TypeFlags", "Skeleton");
    w.end();
    w.begin("Model"); w.i64(joint_id(j)); w.string(object_name(joint.name, "Model"));
    w.string("LimbNode");
    w.begin("Properties70");
    w.p_vector("Lcl Translation", "Lcl Translation", local);
    w.end();
    model_common();
    w.end();
  }

  // Skin: one cluster per joint with the vertices it moves.
  w.begin("Deformer"); w.i64(skin_id); w.string(object_name(mesh_name, "Deformer"));
  w.string("Skin");
  w.leaf_i32("Version", 101);
  w.begin("Link_DeformAcuracy"); w.f64(50.0); w.end();
  w.end();
  {
    std::vector<std::vector<int32_t>> indexes(joints);
    std::vector<std::vector<double>> weights(joints);
    for (size_t v = 0; v < n; ++v) {
      for (int k = 0; k < kMaxSkinInfluences; ++k) {
        const float weight = rig.skin.weights[v][k];
        if (weight <= 0) continue;
        indexes[rig.skin.joints[v][k]].push_back(static_cast<int32_t>(v));
        weights[rig.skin.joints[v][k]].push_back(weight);
      }
    }
    for (size_t j = 0; j < joints; ++j) {
      w.begin("Deformer"); w.i64(cluster_id(j));
      w.string(object_name(rig.joints[j].name, "SubDeformer")); w.string("Cluster");
      w.leaf_i32("Version", 100);
      w.begin("UserData"); w.string(""); w.string(""); w.end();
      w.leaf_i32_array("Indexes", indexes[j]);
      w.leaf_f64_array("Weights", weights[j]);
      // Transform: the mesh's bind matrix in the joint's frame; TransformLink: the
      // joint's bind matrix in the world. The mesh sits at the origin, unrotated.
      w.leaf_f64_array("Transform", translation_matrix(-rig.joints[j].position));
      w.leaf_f64_array("TransformLink", translation_matrix(rig.joints[j].position));
      w.end();
    }
  }

  w.begin("Pose"); w.i64(pose_id); w.string(object_name(mesh_name, "Pose"));
  w.string("BindPose");
  w.leaf_string("Type", "BindPose");
  w.leaf_i32("Version", 100);
  w.leaf_i32("NbPoseNodes", static_cast<int32_t>(1 + joints));
  auto pose_node = [&](int64_t id, const Eigen::Vector3d& position) {
    w.begin("PoseNode");
    w.leaf_i64("Node", id);
    w.leaf_f64_array("Matrix", translation_matrix(position));
    w.end();
  };
  pose_node(mesh_model_id, Eigen::Vector3d::Zero());
  for (size_t j = 0; j < joints; ++j) pose_node(joint_id(j), rig.joints[j].position);
  w.end();
  if (textured) {
    // A matte material whose diffuse colour is the texture, embedded in the file (the
    // Video's Content), so one .fbx carries everything, as the .glb does.
    w.begin("Material"); w.i64(material_id); w.string(object_name(mesh_name, "Material")); w.string("");
    w.leaf_i32("Version", 102);
    w.leaf_string("ShadingModel", "lambert");
    w.leaf_i32("MultiLayer", 0);
    w.begin("Properties70");
    w.p_vector("DiffuseColor", "Color", Eigen::Vector3d(1, 1, 1));
    w.p_double("DiffuseFactor", 1.0);
    w.end();
    w.end();
    w.begin("Texture"); w.i64(texture_id); w.string(object_name(mesh_name, "Texture")); w.string("");
    w.leaf_string("Type", "TextureVideoClip");
    w.leaf_i32("Version", 202);
    w.leaf_string("TextureName", object_name(mesh_name, "Texture"));
    w.begin("Properties70");
    w.p_string("UVSet", "KString", "UVMap");
    w.end();
    w.leaf_string("Media", object_name(mesh_name, "Video"));
    w.leaf_string("FileName", texture_file);
    w.leaf_string("RelativeFilename", texture_file);
    w.end();
    w.begin("Video"); w.i64(video_id); w.string(object_name(mesh_name, "Video")); w.string("Clip");
    w.leaf_string("Type", "Clip");
    w.begin("Properties70");
    w.p_string("Path", "KString", texture_file);
    w.end();
    w.leaf_i32("UseMipMap", 0);
    w.leaf_string("Filename", texture_file);
    w.leaf_string("RelativeFilename", texture_file);
    w.begin("Content"); w.raw(rig.texture.png.data(), rig.texture.png.size()); w.end();
    w.end();
  }
  w.end();  // Objects

  w.begin("Connections");
  auto connect = [&](int64_t child, int64_t parent) {
    w.begin("C"); w.string("OO"); w.i64(child); w.i64(parent); w.end();
  };
  connect(mesh_model_id, 0);
  connect(geometry_id, mesh_model_id);
  for (size_t j = 0; j < joints; ++j) {
    const int parent = rig.joints[j].parent;
    connect(joint_id(j), parent < 0 ? 0 : joint_id(parent));
    connect(attribute_id(j), joint_id(j));
  }
  connect(skin_id, geometry_id);
  if (textured) {
    connect(material_id, mesh_model_id);
    w.begin("C"); w.string("OP"); w.i64(texture_id); w.i64(material_id); w.string("DiffuseColor"); w.end();
    connect(video_id, texture_id);
  }
  for (size_t j = 0; j < joints; ++j) {
    connect(cluster_id(j), skin_id);
    connect(joint_id(j), cluster_id(j));
  }
  w.end();

  w.begin("Takes");
  w.leaf_string("Current", "");
  w.end();

  // The top level ends with a null record, then the footer: its id, 4 zero bytes,
  // zero padding to a 16-byte boundary (a full 16 when already aligned), the version,
  // 120 zero bytes and a fixed 16-byte magic.
  out.append(kSentinelBytes, '\0');
  out.append(reinterpret_cast<const char*>(kFooterId), 16);
  out.append(4, '\0');
  const size_t pad = 16 - out.size() % 16;
  out.append(pad, '\0');
  out.append(reinterpret_cast<const char*>(&kFbxVersion), 4);
  out.append(120, '\0');
  out.append(reinterpret_cast<const char*>(kFooterMagic), 16);
  return out;
}

void write_fbx(const Rig& rig, const std::string& path) {
  write_file_atomically(path, fbx_bytes(rig, path));
}

}  // namespace skelseg
