// One glTF accessor's elements as doubles, for the readers of .glb files (regress's rig
// reader, the synthetic generator's rigged models).
//
// In : a loaded tinygltf model, the accessor's index, the components each element must
//      have (1 SCALAR, 2 VEC2, 3 VEC3, 4 VEC4, 16 MAT4); the file's name and the JSON
//      pointer of the field that refers to the accessor, for errors only.
// Out: count * components values, element-major. Floats as stored; integers as stored,
//      or divided by their type's maximum when the accessor is `normalized` (glTF 2.0,
//      section 3.11: unsigned byte /255, unsigned short /65535; signed types clamped at -1).
// Errors: InputError(file, field, ...) for a missing accessor or buffer view, the wrong
//      number of components, an unknown component type, or data that runs past its buffer.
//      Sparse accessors are refused (none of the files we read use them).
#pragma once

#include <string>
#include <vector>

namespace tinygltf {
class Model;
}

namespace skelseg {

std::vector<double> read_gltf_accessor(const tinygltf::Model& model, int index, int components,
                                       const std::string& file, const std::string& field);

}  // namespace skelseg
