// Artifacts: digests computed once and reused, cheap producer digests, per-item
// digests, collections, typed access, and that a run without a cache hashes nothing.
#include <gtest/gtest.h>

#include <atomic>

#include "pipeline_toys.h"
#include "skelseg/pipeline/artifact.h"
#include "support/testing.h"

using namespace skelseg;
using nlohmann::json;

namespace {
std::atomic<int> g_serializations{0};
struct Counted {
  int v = 0;
};
struct Cheap {
  int v = 0;
};
}  // namespace

template <>
struct skelseg::ArtifactTraits<Counted> {
  static constexpr const char* type = "counted";
  static std::string serialize(const Counted& c) {
    ++g_serializations;
    return std::to_string(c.v);
  }
  static Counted deserialize(const std::string& b) { return Counted{std::stoi(b)}; }
};

template <>
struct skelseg::ArtifactTraits<Cheap> {
  static constexpr const char* type = "cheap";
  static std::string serialize(const Cheap& c) {
    ++g_serializations;
    return std::to_string(c.v);
  }
  static Cheap deserialize(const std::string& b) { return Cheap{std::stoi(b)}; }
  static std::string digest(const Cheap& c) { return "cheap-" + std::to_string(c.v); }
};

TEST(PipelineArtifact, DigestIsOfTheSerializedBytesAndComputedOnce) {
  g_serializations = 0;
  auto a = make_artifact(Counted{42});
  EXPECT_EQ(g_serializations, 0);  // nothing hashed until asked
  EXPECT_EQ(a->digest(), digest_of(std::string("42")));
  EXPECT_EQ(a->digest(), digest_of(std::string("42")));
  EXPECT_EQ(a->digest_for("anything"), a->digest());
  EXPECT_EQ(g_serializations, 1);
  EXPECT_EQ(a->type(), "counted");
  EXPECT_EQ(value_of<Counted>(*a).v, 42);
  EXPECT_THROW(value_of<Cheap>(*a), InternalError);
}

TEST(PipelineArtifact, DigestWithReusesTheRunnersBytes) {
  g_serializations = 0;
  auto a = make_artifact(Counted{7});
  std::string bytes = a->serialize();
  EXPECT_EQ(a->digest_with(bytes), digest_of(bytes));
  EXPECT_EQ(a->digest(), digest_of(bytes));
  EXPECT_EQ(g_serializations, 1);  // only the runner's serialize
}

TEST(PipelineArtifact, ProducerDigestAndKnownDigestWinOverHashing) {
  g_serializations = 0;
  auto c = make_artifact(Cheap{3});
  EXPECT_EQ(c->digest(), "cheap-3");
  EXPECT_EQ(c->digest_with("3"), "cheap-3");
  EXPECT_EQ(g_serializations, 0);
  StageRegistry r;
  r.add_type<Counted>();
  ArtifactPtr back = (*r.deserializer("counted"))("5", "from-manifest");
  EXPECT_EQ(value_of<Counted>(*back).v, 5);
  EXPECT_EQ(back->digest(), "from-manifest");
  EXPECT_EQ(g_serializations, 0);
  EXPECT_EQ(r.deserializer("nope"), nullptr);
}

TEST(PipelineArtifact, PerItemDigestsCoverOnlyTheirItem) {
  auto l1 = toys::number_list({{"p", 1}, {"q", 2}});
  auto l2 = toys::number_list({{"p", 1}, {"q", 3}});
  EXPECT_EQ(l1->digest_for("p"), l2->digest_for("p"));
  EXPECT_NE(l1->digest_for("q"), l2->digest_for("q"));
  EXPECT_NE(l1->digest(), l2->digest());
}

TEST(PipelineArtifact, CollectionsKeepOrderAndExposeItemDigests) {
  auto x = toys::number(1), y = toys::number(2);
  CollectionArtifact c("number", {{"b", x}, {"a", y}});
  EXPECT_EQ(c.type(), "collection<number>");
  EXPECT_EQ(c.items(), (std::vector<std::string>{"b", "a"}));
  EXPECT_EQ(c.digest_for("a"), y->digest());
  EXPECT_EQ(c.digest_for("zzz"), c.digest());
  EXPECT_EQ(c.value<toys::Number>("b").v, 1);
  CollectionArtifact same("number", {{"b", toys::number(1)}, {"a", toys::number(2)}});
  CollectionArtifact other("number", {{"b", toys::number(1)}, {"a", toys::number(5)}});
  EXPECT_EQ(c.digest(), same.digest());
  EXPECT_NE(c.digest(), other.digest());
  EXPECT_THROW(c.at("zzz"), InternalError);
  EXPECT_THROW(CollectionArtifact("number", {{"a", x}, {"a", y}}), InternalError);
  EXPECT_THROW(CollectionArtifact("number", {{"a", toys::number_list({})}}), InternalError);
}

TEST(PipelineArtifact, RunWithoutCacheHashesNothing) {
  StageRegistry r;
  r.add_type<Counted>();
  Stage s;
  s.name = "make";
  s.output_type = "counted";
  s.run = [](const StageInputs&, const json&, const std::string&, const StageContext&) {
    return StageResult{make_artifact(Counted{1}), {}};
  };
  r.add(s);
  Stage t = s;
  t.name = "pass";
  t.inputs = {{"x", "counted"}};
  t.run = [](const StageInputs& in, const json&, const std::string&, const StageContext&) {
    return StageResult{make_artifact(Counted{in.value<Counted>("x").v + 1}), {}};
  };
  r.add(t);
  Pipeline p = parse_pipeline(json::parse(R"({"pipeline": "t", "stages": [
      {"id": "m", "stage": "make", "inputs": []}, {"id": "p", "stage": "pass", "inputs": ["m"]}]})"),
                              "p.json", r, {});
  g_serializations = 0;
  PipelineResult res = run_pipeline(p, {}, {});
  EXPECT_EQ(value_of<Counted>(*res.outputs.at("p")).v, 2);
  EXPECT_EQ(g_serializations, 0);

  // With a cache each miss serializes its output once, for the entry and the digest
  // both; the consumer's key reuses that digest. A hit serializes nothing.
  skelseg::testing::ScratchDir dir("artifact_cache");
  StageCache cache(dir.path());
  RunSettings settings;
  settings.cache = &cache;
  res = run_pipeline(p, {}, {}, settings);
  EXPECT_EQ(g_serializations, 2);
  EXPECT_EQ(res.records[1].output_digest, digest_of(std::string("2")));
  res = run_pipeline(p, {}, {}, settings);
  EXPECT_TRUE(res.records[0].hit && res.records[1].hit);
  EXPECT_EQ(g_serializations, 2);
}
