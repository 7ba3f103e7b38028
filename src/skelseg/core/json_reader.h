// Typed, checked access to a JSON document that names the file and the JSON
// pointer of any bad field in its InputError, e.g.
//   annotations.json:/skeleton/nodes/l_elbow/radius: expected a positive number, got -0.01
//
// In : a parsed nlohmann::json (or a file path), the file's display name.
// Out: numbers, strings, vectors and matrices; or an InputError (exit code 2).
// Nothing is defaulted silently: optional fields are tested with has().
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace skelseg {

// Parses a JSON file; a missing file or a syntax error is an InputError naming it.
nlohmann::json read_json_file(const std::filesystem::path& path);
// Parses JSON text read from `file` (the name errors give): a syntax error or a number out
// of a double's range (1e999) is an InputError naming the file (and the number's line).
nlohmann::json parse_json_text(const std::string& text, const std::string& file);

class JsonRef {
 public:
  JsonRef(const nlohmann::json& value, std::string file, std::string pointer = "")
      : value_(&value), file_(std::move(file)), pointer_(std::move(pointer)) {}

  const nlohmann::json& value() const { return *value_; }
  const std::string& file() const { return file_; }
  const std::string& pointer() const { return pointer_; }
  std::string where() const { return file_ + ":" + (pointer_.empty() ? "/" : pointer_); }

  bool is_object() const { return value_->is_object(); }
  bool is_array() const { return value_->is_array(); }
  bool is_null() const { return value_->is_null(); }
  bool has(const std::string& key) const;  // object with that key (a null counts as absent)

  JsonRef operator[](const std::string& key) const;  // required member of an object
  JsonRef operator[](size_t index) const;            // element of an array
  size_t size() const;                               // array length or object size
  std::vector<std::string> keys() const;             // object keys, in file order not kept: sorted

  // Errors on any member not in `allowed` (a typo must never fall back to a default).
  void only_keys(std::initializer_list<const char*> allowed) const;
  void only_keys(const std::vector<std::string>& allowed) const;

  std::string string() const;
  bool boolean() const;
  double number() const;           // finite
  double positive() const;         // finite and > 0
  double non_negative() const;     // finite and >= 0
  long long integer() const;       // a whole number
  long long integer_in(long long lo, long long hi) const;
  std::vector<double> numbers(size_t expected_count) const;  // array of finite numbers
  std::vector<double> numbers() const;                       // any length
  Eigen::Vector2d vec2() const;
  Eigen::Vector3d vec3() const;
  Eigen::Vector4d vec4() const;
  Eigen::Matrix4d matrix4() const;  // 16 numbers, row-major
  // A rigid transform given as 16 row-major numbers: last row 0 0 0 1, rotation
  // orthonormal with determinant +1 (within `tolerance`); else an InputError.
  Eigen::Isometry3d rigid_transform(double tolerance = 1e-3) const;

  [[noreturn]] void fail(const std::string& message) const;

 private:
  const nlohmann::json* value_;
  std::string file_;
  std::string pointer_;
};

// Checks that a 4x4 matrix is a rigid transform; returns an empty string when it is,
// else a sentence saying what is wrong. Shared by JSON and text pose readers.
std::string rigid_transform_problem(const Eigen::Matrix4d& m, double tolerance = 1e-3);

// A short description of a JSON value for error messages ("-0.01", "a string", ...).
std::string describe_json(const nlohmann::json& value);

}  // namespace skelseg
