#include "skelseg/core/json_reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "skelseg/core/error.h"

namespace skelseg {

namespace {
// RFC 6901 escaping of one reference token.
std::string escape_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}
}  // namespace

nlohmann::json read_json_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    std::string why = std::filesystem::exists(path, ec) ? "cannot be read" : "does not exist";
    throw InputError(path.string(), "", "file " + why);
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_json_text(buffer.str(), path.string());
}

nlohmann::json parse_json_text(const std::string& text, const std::string& file) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(file, "", std::string("not valid JSON: ") + e.what());
  } catch (const nlohmann::json::out_of_range& e) {
    // A number too large for a double (1e999): nlohmann names the literal but not
    // its place, so find the literal's line ourselves.
    std::string what = e.what(), field;
    size_t open = what.find('\''), close = what.rfind('\'');
    if (open != std::string::npos && close > open) {
      size_t at = text.find(what.substr(open + 1, close - open - 1));
      if (at != std::string::npos) {
        field = "line " + std::to_string(1 + std::count(text.begin(), text.begin() + at, '\n'));
      }
    }
    throw InputError(file, field,
                     std::string("not valid JSON: a number is out of range (numbers must be "
                                 "finite doubles): ") + e.what());
  }
}

std::string describe_json(const nlohmann::json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number()) return v.dump();
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return "the string \"" + s + "\"";
  }
  if (v.is_array()) return "an array of " + std::to_string(v.size());
  if (v.is_object()) return "an object";
  return "a value";
}

bool JsonRef::has(const std::string& key) const {
  return value_->is_object() && value_->contains(key) && !(*value_)[key].is_null();
}

JsonRef JsonRef::operator[](const std::string& key) const {
  if (!value_->is_object()) fail("expected an object, got " + describe_json(*value_));
  auto it = value_->find(key);
  if (it == value_->end()) {
    throw InputError(file_, pointer_ + "/" + escape_token(key), "required field is missing");
  }
  return JsonRef(*it, file_, pointer_ + "/" + escape_token(key));
}

JsonRef JsonRef::operator[](size_t index) const {
  if (!value_->is_array()) fail("expected an array, got " + describe_json(*value_));
  if (index >= value_->size()) {
    fail("expected at least " + std::to_string(index + 1) + " elements, got " +
         std::to_string(value_->size()));
  }
  return JsonRef((*value_)[index], file_, pointer_ + "/" + std::to_string(index));
}

size_t JsonRef::size() const {
  if (!value_->is_array() && !value_->is_object()) {
    fail("expected an array or object, got " + describe_json(*value_));
  }
  return value_->size();
}

std::vector<std::string> JsonRef::keys() const {
  if (!value_->is_object()) fail("expected an object, got " + describe_json(*value_));
  std::vector<std::string> out;
  for (auto it = value_->begin(); it != value_->end(); ++it) out.push_back(it.key());
  return out;
}

void JsonRef::only_keys(std::initializer_list<const char*> allowed) const {
  std::vector<std::string> v;
  for (const char* a : allowed) v.emplace_back(a);
  only_keys(v);
}

void JsonRef::only_keys(const std::vector<std::string>& allowed) const {
  if (!value_->is_object()) fail("expected an object, got " + describe_json(*value_));
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(file_, pointer_ + "/" + escape_token(it.key()),
                       "unknown field \"" + it.key() + "\" (expected one of: " + list + ")");
    }
  }
}

std::string JsonRef::string() const {
  if (!value_->is_string()) fail("expected a string, got " + describe_json(*value_));
  return value_->get<std::string>();
}

bool JsonRef::boolean() const {
  if (!value_->is_boolean()) fail("expected true or false, got " + describe_json(*value_));
  return value_->get<bool>();
}

double JsonRef::number() const {
  if (!value_->is_number()) fail("expected a number, got " + describe_json(*value_));
  double d = value_->get<double>();
  if (!std::isfinite(d)) fail("expected a finite number, got " + describe_json(*value_));
  return d;
}

double JsonRef::positive() const {
  if (!value_->is_number()) fail("expected a positive number, got " + describe_json(*value_));
  double d = number();
  if (!(d > 0)) fail("expected a positive number, got " + describe_json(*value_));
  return d;
}

double JsonRef::non_negative() const {
  double d = number();
  if (d < 0) fail("expected a number >= 0, got " + describe_json(*value_));
  return d;
}

long long JsonRef::integer() const {
  if (value_->is_number_integer()) return value_->get<long long>();
  if (value_->is_number_float()) {
    double d = value_->get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9e15) return (long long)d;
  }
  fail("expected a whole number, got " + describe_json(*value_));
}

long long JsonRef::integer_in(long long lo, long long hi) const {
  long long v = integer();
  if (v < lo || v > hi) {
    fail("expected a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) +
         ", got " + std::to_string(v));
  }
  return v;
}

std::vector<double> JsonRef::numbers() const {
  if (!value_->is_array()) fail("expected an array of numbers, got " + describe_json(*value_));
  std::vector<double> out;
  out.reserve(value_->size());
  for (size_t i = 0; i < value_->size(); ++i) out.push_back((*this)[i].number());
  return out;
}

std::vector<double> JsonRef::numbers(size_t expected_count) const {
  if (!value_->is_array() || value_->size() != expected_count) {
    fail("expected an array of " + std::to_string(expected_count) + " numbers, got " +
         describe_json(*value_));
  }
  return numbers();
}

Eigen::Vector2d JsonRef::vec2() const {
  auto v = numbers(2);
  return {v[0], v[1]};
}

Eigen::Vector3d JsonRef::vec3() const {
  auto v = numbers(3);
  return {v[0], v[1], v[2]};
}

Eigen::Vector4d JsonRef::vec4() const {
  auto v = numbers(4);
  return {v[0], v[1], v[2], v[3]};
}

Eigen::Matrix4d JsonRef::matrix4() const {
  auto v = numbers(16);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[r * 4 + c];
  return m;
}

std::string rigid_transform_problem(const Eigen::Matrix4d& m, double tolerance) {
  if (!m.allFinite()) return "the matrix has a non-finite number";
  Eigen::RowVector4d last = m.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > tolerance) {
    std::ostringstream s;
    s << "the last row must be 0 0 0 1, got " << last;
    return s.str();
  }
  Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  double ortho = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (ortho > tolerance) {
    std::ostringstream s;
    s << "the rotation is not orthonormal (|R R^T - I| = " << ortho << ", tolerance "
      << tolerance << ")";
    return s.str();
  }
  if (r.determinant() < 0) return "the rotation is a reflection (determinant -1)";
  return "";
}

Eigen::Isometry3d JsonRef::rigid_transform(double tolerance) const {
  Eigen::Matrix4d m = matrix4();
  std::string problem = rigid_transform_problem(m, tolerance);
  if (!problem.empty()) fail(problem);
  // Re-orthonormalise so that downstream maths sees an exact rotation.
  Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = svd.matrixU() * svd.matrixV().transpose();
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

void JsonRef::fail(const std::string& message) const {
  throw InputError(file_, pointer_.empty() ? "/" : pointer_, message);
}

}  // namespace skelseg
