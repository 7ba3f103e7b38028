#include "skelseg/io/read_gltf_accessor.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "skelseg/core/error.h"

namespace skelseg {

namespace {

template <class T>
double load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return static_cast<double>(v);
}

}  // namespace

std::vector<double> read_gltf_accessor(const tinygltf::Model& model, int index, int components,
                                       const std::string& file, const std::string& field) {
  if (index < 0 || size_t(index) >= model.accessors.size()) throw InputError(file, field, "no such accessor");
  const tinygltf::Accessor& a = model.accessors[size_t(index)];
  if (a.sparse.isSparse) throw InputError(file, field, "sparse accessors are not supported");
  if (tinygltf::GetNumComponentsInType(uint32_t(a.type)) != components)
    throw InputError(file, field, "expected " + std::to_string(components) + " components per element");
  if (a.bufferView < 0 || size_t(a.bufferView) >= model.bufferViews.size())
    throw InputError(file, field, "accessor without a buffer view");
  const tinygltf::BufferView& view = model.bufferViews[size_t(a.bufferView)];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size()) throw InputError(file, field, "no buffer");
  const std::vector<unsigned char>& buffer = model.buffers[size_t(view.buffer)].data;
  const int size = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
  if (size <= 0) throw InputError(file, field, "unknown component type");
  const size_t stride = view.byteStride > 0 ? view.byteStride : size_t(size) * size_t(components);
  const size_t start = view.byteOffset + a.byteOffset;
  if (a.count > 0 && start + (a.count - 1) * stride + size_t(size) * size_t(components) > buffer.size())
    throw InputError(file, field, "accessor runs past its buffer");
  std::vector<double> out(a.count * size_t(components));
  for (size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < components; ++c) {
      const unsigned char* p = buffer.data() + start + i * stride + size_t(c) * size_t(size);
      double v = 0, scale = 1;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: v = load<float>(p); break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: v = load<int8_t>(p), scale = 127; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = load<uint8_t>(p), scale = 255; break;
        case TINYGLTF_COMPONENT_TYPE_SHORT: v = load<int16_t>(p), scale = 32767; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: v = load<uint16_t>(p), scale = 65535; break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: v = load<uint32_t>(p); break;
        default: throw InputError(file, field, "unsupported component type " + std::to_string(a.componentType));
      }
      if (a.normalized && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) v = std::max(-1.0, v / scale);
      out[i * size_t(components) + size_t(c)] = v;
    }
  return out;
}

}  // namespace skelseg
