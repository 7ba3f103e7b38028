#include "skelseg/pipeline/artifact.h"

namespace skelseg {

Artifact::Artifact(std::string type, std::string digest)
    : type_(std::move(type)), digest_(std::move(digest)) {}

const std::string& Artifact::digest() const {
  std::call_once(digest_once_, [this] {
    if (digest_.empty()) digest_ = compute_digest();
    if (digest_.empty()) digest_ = digest_of(serialize());
  });
  return digest_;
}

const std::string& Artifact::digest_with(const std::string& serialized) const {
  std::call_once(digest_once_, [&] {
    if (digest_.empty()) digest_ = compute_digest();
    if (digest_.empty()) digest_ = digest_of(serialized);
  });
  return digest_;
}

std::string Artifact::digest_for(const std::string&) const { return digest(); }

std::string collection_type(const std::string& element_type) {
  return "collection<" + element_type + ">";
}

std::string CollectionArtifact::compute_digest() const {
  Digest d;
  d.text("skelseg-collection/1").text(element_type_).u64(names_.size());
  for (const auto& name : names_) d.text(name).text(by_name_.at(name)->digest());
  return d.hex();
}

CollectionArtifact::CollectionArtifact(const std::string& element_type, Items items)
    : Artifact(collection_type(element_type)), element_type_(element_type) {
  for (auto& [name, artifact] : items) {
    if (!artifact) throw InternalError("collection item '" + name + "' has no artifact");
    if (artifact->type() != element_type) {
      throw InternalError("collection of '" + element_type + "': item '" + name + "' has type '" +
                          artifact->type() + "'");
    }
    if (!by_name_.emplace(name, artifact).second) {
      throw InternalError("collection of '" + element_type + "': duplicate item '" + name + "'");
    }
    names_.push_back(name);
  }
}

const ArtifactPtr& CollectionArtifact::ptr(const std::string& item) const {
  auto it = by_name_.find(item);
  if (it == by_name_.end()) {
    throw InternalError("collection " + type() + " has no item '" + item + "'");
  }
  return it->second;
}

const Artifact& CollectionArtifact::at(const std::string& item) const { return *ptr(item); }

std::string CollectionArtifact::serialize() const {
  auto put = [](std::string& out, const std::string& s) {
    uint64_t n = s.size();
    for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>(n >> (8 * i)));
    out += s;
  };
  std::string out;
  put(out, type());
  for (const auto& name : names_) {
    const auto& a = by_name_.at(name);
    put(out, name);
    put(out, a->digest());
    put(out, a->serialize());
  }
  return out;
}

std::string CollectionArtifact::digest_for(const std::string& item) const {
  auto it = by_name_.find(item);
  return it == by_name_.end() ? digest() : it->second->digest();
}

}  // namespace skelseg
