// Artifacts: the typed, immutable values that flow between pipeline stages.
//
// An artifact has a type name ("tsdf_volume", "skeleton", ...), serializes itself to
// bytes (for the on-disk cache) and carries a content digest (XXH3-128, 32 hex chars).
// The digest is computed ONCE per artifact, on first use, and reused by every consumer's
// cache key: from compute_digest() when the type has a cheaper way than hashing its
// serialized bytes, else XXH3-128 of serialize(). Without a cache nothing is hashed.
//
// Fan-out consumers key on digest_for(item): the digest of only that item's slice of
// the artifact (e.g. a skeleton's digest for one bone covers only the bone's two
// nodes). The default is the whole digest, i.e. the artifact is not sliced.
//
// Stage authors normally do not subclass Artifact: they specialise ArtifactTraits<T>
// for their value type and use make_artifact(value) / value_of<T>(artifact).
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "skelseg/core/digest.h"
#include "skelseg/core/error.h"

namespace skelseg {

class Artifact {
 public:
  virtual ~Artifact() = default;
  Artifact(const Artifact&) = delete;
  Artifact& operator=(const Artifact&) = delete;

  const std::string& type() const { return type_; }
  // The bytes stored in the cache; the registered deserializer of type() reads them back.
  virtual std::string serialize() const = 0;
  // Content digest: given at construction, or compute_digest(), or XXH3-128 of
  // serialize(); computed once.
  const std::string& digest() const;
  // Same, but when the digest is not known yet it is taken from `serialized`, which must
  // be this artifact's serialize() output (the runner serializes once for cache and digest).
  const std::string& digest_with(const std::string& serialized) const;
  // Digest of the part of this artifact that item `item` of a fan-out stage reads.
  virtual std::string digest_for(const std::string& item) const;
  // The artifact holding the value: itself, except for a cache hit not read yet
  // (run_pipeline's deferred hits), which reads its entry on first call.
  virtual const Artifact& resolved() const { return *this; }

 protected:
  // `digest` empty: computed when first asked for.
  explicit Artifact(std::string type, std::string digest = {});
  // A cheaper content digest than hashing serialize(); "" (the default) = hash the bytes.
  virtual std::string compute_digest() const { return {}; }

 private:
  std::string type_;
  mutable std::once_flag digest_once_;
  mutable std::string digest_;
};

using ArtifactPtr = std::shared_ptr<const Artifact>;
using ArtifactMap = std::map<std::string, ArtifactPtr>;

// ---- Value artifacts -------------------------------------------------------------
//
// Specialise for each value type T:
//   template <> struct ArtifactTraits<GroundPlane> : JsonArtifactTraits<GroundPlane> {
//     static constexpr const char* type = "ground_plane";
//   };
// Required: `type`, `static std::string serialize(const T&)`,
//           `static T deserialize(const std::string& bytes)` (throw on bad bytes).
// Optional: `static std::string digest(const T&)` (a cheaper content digest) and
//           `static std::string digest_for(const T&, const std::string& item)`.
template <class T>
struct ArtifactTraits;

// serialize/deserialize through nlohmann::json (T needs to_json/from_json).
template <class T>
struct JsonArtifactTraits {
  static std::string serialize(const T& value) { return nlohmann::json(value).dump(); }
  static T deserialize(const std::string& bytes) {
    return nlohmann::json::parse(bytes).template get<T>();
  }
};

namespace detail {
template <class Tr, class T, class = void>
struct has_cheap_digest : std::false_type {};
template <class Tr, class T>
struct has_cheap_digest<Tr, T, std::void_t<decltype(Tr::digest(std::declval<const T&>()))>>
    : std::true_type {};
template <class Tr, class T, class = void>
struct has_digest_for : std::false_type {};
template <class Tr, class T>
struct has_digest_for<Tr, T,
                      std::void_t<decltype(Tr::digest_for(std::declval<const T&>(),
                                                          std::declval<const std::string&>()))>>
    : std::true_type {};
}  // namespace detail

template <class T>
std::string artifact_type() {
  return ArtifactTraits<T>::type;
}

template <class T>
class ValueArtifact final : public Artifact {
 public:
  using Traits = ArtifactTraits<T>;
  // The digest comes from Traits::digest when provided, else from the serialized bytes.
  explicit ValueArtifact(T value) : Artifact(Traits::type), value_(std::move(value)) {}
  // A value whose digest is already known (read back from the cache).
  ValueArtifact(T value, std::string digest)
      : Artifact(Traits::type, std::move(digest)), value_(std::move(value)) {}

  const T& value() const { return value_; }
  std::string serialize() const override { return Traits::serialize(value_); }
  std::string digest_for(const std::string& item) const override {
    if constexpr (detail::has_digest_for<Traits, T>::value) {
      return Traits::digest_for(value_, item);
    } else {
      return digest();
    }
  }

 private:
  std::string compute_digest() const override {
    if constexpr (detail::has_cheap_digest<Traits, T>::value) {
      return Traits::digest(value_);
    } else {
      return {};
    }
  }
  T value_;
};

template <class T>
std::shared_ptr<const ValueArtifact<T>> make_artifact(T value) {
  return std::make_shared<const ValueArtifact<T>>(std::move(value));
}

// The value inside an artifact; InternalError when the artifact holds another type.
template <class T>
const T& value_of(const Artifact& artifact) {
  auto* typed = dynamic_cast<const ValueArtifact<T>*>(&artifact.resolved());
  if (!typed) {
    throw InternalError("expected an artifact of type '" + artifact_type<T>() + "', got '" +
                        artifact.type() + "'");
  }
  return typed->value();
}

// ---- Collections: the output of a fan-out (for_each) stage ------------------------
//
// One artifact per item, in the stage's item order. digest() covers all items (names
// and digests); digest_for(item) is that item's own digest, so a fan-out consumer over
// the same items keys only on its item. The collection's type is
// collection_type(element type), e.g. "collection<bone_distance>".
std::string collection_type(const std::string& element_type);

class CollectionArtifact final : public Artifact {
 public:
  using Items = std::vector<std::pair<std::string, ArtifactPtr>>;
  CollectionArtifact(const std::string& element_type, Items items);

  const std::string& element_type() const { return element_type_; }
  const std::vector<std::string>& items() const { return names_; }
  size_t size() const { return names_.size(); }
  bool contains(const std::string& item) const { return by_name_.count(item) != 0; }
  const Artifact& at(const std::string& item) const;  // InternalError when absent
  const ArtifactPtr& ptr(const std::string& item) const;
  template <class T>
  const T& value(const std::string& item) const {
    return value_of<T>(at(item));
  }

  // Length-prefixed (name, digest, bytes) records; collections themselves are not cached
  // (each item is its own cache entry), this exists for completeness and debugging.
  std::string serialize() const override;
  // The item's digest; the whole digest when the item is not in the collection.
  std::string digest_for(const std::string& item) const override;

 private:
  std::string compute_digest() const override;  // from the item names and digests
  std::string element_type_;
  std::vector<std::string> names_;
  std::map<std::string, ArtifactPtr> by_name_;
};

}  // namespace skelseg
