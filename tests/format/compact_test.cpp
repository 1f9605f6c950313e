// The compact node encodings (format-spec §12.1, and §12.2 for the -cross
// variants): round trips of all four (compact, symmetric, compact-cross,
// symmetric-cross) to the identical voxels and back to the identical svdag
// file, canonical form and full validation, exactness of the symmetry search
// against a brute-force count of classes, and damaged files.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "core/node_transform.h"
#include "format/compact/layout.h"
#include "format/compact/symmetry.h"
#include "lsvdag/encoding.h"
#include "lsvdag/format.h"
#include "support/expect.h"
#include "support/raw_file.h"
#include "support/scenes.h"
#include "support/test_support.h"

namespace lsvdag {
namespace {

using detail::NodeTransform;
using test::failsWith;
using test::RawFile;
using test::Voxel;

struct NamedScene {
  std::string name;
  int levels;
  std::vector<Voxel> voxels;
};

std::vector<NamedScene> scenes() {
  return {{"single", 3, test::singleVoxelScene()},
          {"few", 5, test::fewVoxelsScene()},
          {"sierpinski", 6, test::sierpinskiScene(6)},
          {"shell", 7, test::sphereShellScene(7, 40, 50)},
          {"random", 7, test::randomScene(7, 3000, 5)},
          {"self_copy", 7, test::selfCopyScene(7, 3)},
          {"self_copy_turned", 7, test::selfCopyScene(7, 4, 21)},
          {"random_l9", 9, test::randomScene(9, 20000, 11)}};
}

WriteOptions with(NodeEncoding e, SectionCompression c = SectionCompression::kRaw) {
  WriteOptions w;
  w.encoding = e;
  w.nodeCompression = c;
  return w;
}

TEST(CompactEncodings, RoundTripToTheSameVoxelsAndBackToTheSameSvdagFile) {
  for (const NamedScene& s : scenes()) {
    SCOPED_TRACE(s.name);
    GridTransform t;
    t.origin = {1.5, -2, 3};
    t.voxelSize = 0.25;
    const Dag dag = test::dagFromVoxels(s.levels, s.voxels, t);
    const Metadata meta{{kMetaProducer, "compact test"}};
    auto svdag = encodeFile(dag, meta);
    ASSERT_TRUE(svdag) << svdag.status().toString();
    for (NodeEncoding e : {NodeEncoding::kCompact, NodeEncoding::kSymmetric,
                           NodeEncoding::kCompactCross, NodeEncoding::kSymmetricCross}) {
      SCOPED_TRACE(encodingName(e));
      const bool cross = e == NodeEncoding::kCompactCross || e == NodeEncoding::kSymmetricCross;
      for (SectionCompression c : {SectionCompression::kRaw, SectionCompression::kZstd}) {
        auto bytes = encodeFile(dag, meta, with(e, c));
        ASSERT_TRUE(bytes) << bytes.status().toString();
        auto back = decodeFile(bytes->data(), bytes->size());
        ASSERT_TRUE(back) << back.status().toString();
        EXPECT_EQ(back->info.version,
                  cross ? kFormatFeatureCrossLevel : kFormatFeatureCompactNodes);
        EXPECT_EQ(back->info.encoding, e);
        for (const char* tag : {"XNOD", "XLVL", "XCRL"}) {
          const SectionInfo* sec = back->info.section(tag);
          if (!cross && std::string(tag) == "XCRL") {
            EXPECT_EQ(sec, nullptr);
            continue;
          }
          ASSERT_NE(sec, nullptr) << tag;
          EXPECT_TRUE(sec->required) << tag;
        }
        EXPECT_EQ(back->info.section("NODE"), nullptr);
        EXPECT_EQ(back->info.section("LVLS"), nullptr);
        EXPECT_TRUE(test::sameDag(back->dag, dag));
        EXPECT_EQ(back->dag.transform.origin, t.origin);
        EXPECT_EQ(back->info.metadata, meta);
        auto report = validateEncodedFile(bytes->data(), bytes->size(), ValidationMode::kFull);
        EXPECT_TRUE(report) << report.status().toString();
        // The decoded Dag re-encodes to the same bytes, in this encoding and as svdag.
        auto again = encodeFile(back->dag, meta, with(e, c));
        ASSERT_TRUE(again);
        EXPECT_EQ(*again, *bytes);
        auto asSvdag = encodeFile(back->dag, meta);
        ASSERT_TRUE(asSvdag);
        EXPECT_EQ(*asSvdag, *svdag);
        // encodedBytes() is the node section plus the level table.
        auto size = encodedBytes(dag, e);
        ASSERT_TRUE(size);
        if (c == SectionCompression::kRaw) {
          const SectionInfo* xcrl = back->info.section("XCRL");
          EXPECT_EQ(*size, back->info.section("XNOD")->rawLength +
                               back->info.section("XLVL")->rawLength +
                               (xcrl != nullptr ? xcrl->rawLength : 0));
        }
      }
    }
    auto svdagSize = encodedBytes(dag, NodeEncoding::kSvdag);
    ASSERT_TRUE(svdagSize);
    auto info = decodeFileInfo(svdag->data(), svdag->size());
    ASSERT_TRUE(info);
    EXPECT_EQ(*svdagSize, info->section("NODE")->rawLength + info->section("LVLS")->rawLength);
  }
}

TEST(CompactEncodings, SizesOfEmptyAndMalformedDagsAreErrors) {
  Dag bad = test::dagFromVoxels(4, test::randomScene(4, 50, 3));
  bad.level(4).children[0] = 999;
  for (NodeEncoding e : kNodeEncodings) {
    EXPECT_TRUE(failsWith(encodedBytes(Dag{}, e), StatusCode::kInvalidArgument, "empty"));
    EXPECT_TRUE(failsWith(encodedBytes(bad, e), StatusCode::kInvalidArgument, "malformed"));
  }
  EXPECT_TRUE(failsWith(symmetryAloneBytes(Dag{}), StatusCode::kInvalidArgument, "empty"));
  EXPECT_TRUE(failsWith(symmetryAloneBytes(bad), StatusCode::kInvalidArgument, "malformed"));
  const Dag good = test::dagFromVoxels(4, test::randomScene(4, 50, 3));
  EXPECT_TRUE(failsWith(encodedBytes(good, static_cast<NodeEncoding>(9)),
                        StatusCode::kInvalidArgument, "unknown encoding 9"));
  // The writer refuses an unknown encoding too, and writes nothing.
  WriteOptions w;
  w.encoding = static_cast<NodeEncoding>(9);
  EXPECT_TRUE(
      failsWith(encodeFile(good, {}, w), StatusCode::kInvalidArgument, "unknown node encoding 9"));
  testing::TempDir dir;
  const std::string path = dir.file("x.lsvdag");
  EXPECT_TRUE(failsWith(writeFile(path, good, {}, w), StatusCode::kInvalidArgument,
                        "unknown node encoding 9"));
  EXPECT_FALSE(std::ifstream(path).good());
}

TEST(CompactEncodings, WritingATakenOverDagGivesTheSameFile) {
  testing::TempDir dir;
  const Dag dag = test::dagFromVoxels(7, test::sphereShellScene(7, 30, 44));
  const Dag notCanonical = test::svoFromVoxels(6, test::randomScene(6, 500, 4));
  for (const Dag* input : {&dag, &notCanonical}) {
    for (NodeEncoding e : kNodeEncodings) {
      for (SectionCompression c : {SectionCompression::kRaw, SectionCompression::kZstd}) {
        SCOPED_TRACE(std::string(encodingName(e)) +
                     (c == SectionCompression::kZstd ? " zstd" : ""));
        const std::string a = dir.file("a.lsvdag"), b = dir.file("b.lsvdag");
        ASSERT_TRUE(writeFile(a, *input, {{kMetaProducer, "t"}}, with(e, c)).isOk());
        Dag copy = *input;
        ASSERT_TRUE(writeFile(b, std::move(copy), {{kMetaProducer, "t"}}, with(e, c)).isOk());
        EXPECT_TRUE(copy.empty());
        EXPECT_EQ(test::readBytes(a), test::readBytes(b));
      }
    }
  }
  Dag copy = dag;
  EXPECT_TRUE(failsWith(writeFile(dir.file("no/such/dir/x.lsvdag"), std::move(copy), {},
                                  with(NodeEncoding::kSymmetric)),
                        StatusCode::kIoError, "no/such/dir"));
  EXPECT_TRUE(copy.empty());
}

TEST(CompactEncodings, SymmetricIsSmallestOnSymmetricScenes) {
  const Dag dag = test::dagFromVoxels(7, test::sphereShellScene(7, 40, 50));
  auto svdag = encodedBytes(dag, NodeEncoding::kSvdag);
  auto compact = encodedBytes(dag, NodeEncoding::kCompact);
  auto symmetric = encodedBytes(dag, NodeEncoding::kSymmetric);
  ASSERT_TRUE(svdag && compact && symmetric);
  EXPECT_LT(*compact, *svdag);
  EXPECT_LT(*symmetric, *compact);
  auto alone = symmetryAloneBytes(dag);
  ASSERT_TRUE(alone);
  EXPECT_LT(*alone, *svdag);      // the symmetry pass alone helps
  EXPECT_LT(*symmetric, *alone);  // and pointer compression on top of it
}

TEST(CompactEncodings, ThreadCountDoesNotChangeTheBytes) {
  const Dag dag = test::dagFromVoxels(9, test::randomScene(9, 20000, 3));
  WriteOptions one = with(NodeEncoding::kSymmetric);
  one.threads = 1;
  WriteOptions four = one;
  four.threads = 4;
  auto a = encodeFile(dag, {}, one);
  auto b = encodeFile(dag, {}, four);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(*a, *b);
}

// The voxels of a subtree as a sorted list, transformed by t inside a cube of
// side `side`.
std::vector<Voxel> transformed(const std::vector<Voxel>& v, NodeTransform t, uint32_t side) {
  std::vector<Voxel> out;
  out.reserve(v.size());
  for (const Voxel& p : v) {
    Voxel q{};
    for (int a = 0; a < 3; ++a) {
      const uint32_t c = p[static_cast<size_t>(t.sourceAxis(a))];
      q[static_cast<size_t>(a)] = t.reflects(a) ? side - 1 - c : c;
    }
    out.push_back(q);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Every node of each height of `dag` expanded to its voxels, canonicalised
// by brute force over the 48 transforms: the number of classes per height.
std::vector<size_t> bruteForceClasses(const Dag& dag) {
  std::vector<size_t> classes(static_cast<size_t>(dag.levels + 1), 0);
  for (int h = kLeafHeight; h < dag.levels; ++h) {
    std::set<std::vector<Voxel>> seen;
    const uint32_t side = 1u << h;
    std::set<uint32_t> done;
    forEachNodeAt(dag, h, [&](uint32_t node, uint32_t x, uint32_t y, uint32_t z) {
      if (!done.insert(node).second) return;
      std::vector<Voxel> vox;
      forEachVoxel(dag, [&](uint32_t vx, uint32_t vy, uint32_t vz) {
        if (vx >= x && vx < x + side && vy >= y && vy < y + side && vz >= z && vz < z + side) {
          vox.push_back({vx - x, vy - y, vz - z});
        }
      });
      std::sort(vox.begin(), vox.end());
      std::vector<Voxel> best = vox;
      for (int t = 1; t < NodeTransform::kCount; ++t) {
        best = std::min(best, transformed(vox, NodeTransform::fromIndex(t), side));
      }
      seen.insert(best);
    });
    classes[static_cast<size_t>(h)] = seen.size();
  }
  return classes;
}

TEST(SymmetrySearch, MergesExactlyTheSubtreesEqualUpToASymmetry) {
  // Small scenes with much symmetry (the invariance cases the paper's tool
  // misses: a reflection-symmetric node whose mirrored children are
  // themselves invariant) and random ones.
  std::vector<NamedScene> all = {{"sierpinski", 5, test::sierpinskiScene(5)},
                                 {"shell", 5, test::sphereShellScene(5, 9, 13)},
                                 {"random", 5, test::randomScene(5, 900, 7)}};
  std::vector<Voxel> sym;  // an x-symmetric scene built of x-symmetric parts
  for (uint32_t y = 0; y < 32; ++y) {
    for (uint32_t x = 0; x < 32; ++x) {
      if ((x * 7 + y * 3) % 5 == 0) {
        sym.push_back({x, y, (x * y) % 32});
        sym.push_back({31 - x, y, (x * y) % 32});
      }
    }
  }
  all.push_back({"mirrored", 5, sym});
  for (const NamedScene& s : all) {
    SCOPED_TRACE(s.name);
    const Dag dag = test::dagFromVoxels(s.levels, s.voxels);
    const detail::compact::RefDag ref = detail::compact::reduceSymmetric(dag, 2);
    const std::vector<size_t> expected = bruteForceClasses(dag);
    for (int h = kLeafHeight; h < dag.levels; ++h) {
      EXPECT_EQ(ref.nodeCount(h), expected[static_cast<size_t>(h)]) << "height " << h;
    }
    EXPECT_TRUE(test::sameDag(detail::compact::expand(ref), dag));
  }
}

TEST(SymmetrySearch, ATransformedCopyIsStoredOnce) {
  // Two children of the root: a random subtree and each of the 48
  // transforms of it in turn. Below the root, the symmetric encoding stores
  // exactly the nodes of one copy.
  const std::vector<Voxel> part = test::randomScene(5, 300, 9);
  const Dag alone = test::dagFromVoxels(6, part);
  const detail::compact::RefDag one = detail::compact::reduceSymmetric(alone, 1);
  for (int t = 0; t < NodeTransform::kCount; ++t) {
    std::vector<Voxel> both = part;
    for (const Voxel& p : transformed(part, NodeTransform::fromIndex(t), 32)) {
      both.push_back({p[0] + 32, p[1], p[2]});
    }
    const Dag dag = test::dagFromVoxels(6, both);
    const detail::compact::RefDag ref = detail::compact::reduceSymmetric(dag, 1);
    for (int h = kLeafHeight; h < 6; ++h) {
      EXPECT_EQ(ref.nodeCount(h), one.nodeCount(h)) << "transform " << t << " height " << h;
    }
    // The symmetry pass alone: the copy costs one more pointer word at the root.
    auto a = symmetryAloneBytes(alone);
    auto b = symmetryAloneBytes(dag);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(*b, *a + 4) << "transform " << t;
  }
}

// ---------------------------------------------------------------------------
// Damaged files

class CompactDamage : public ::testing::Test {
 protected:
  void SetUp() override {
    dag_ = test::dagFromVoxels(7, test::sphereShellScene(7, 30, 44));
    auto b = encodeFile(dag_, {}, with(NodeEncoding::kSymmetric));
    ASSERT_TRUE(b);
    bytes_ = *b;
    raw_ = test::parseRaw(bytes_);
  }
  // The file with XNOD's payload changed by `edit`, resealed.
  template <class Edit>
  std::vector<uint8_t> withNodes(Edit edit) {
    RawFile f = raw_;
    std::vector<uint8_t> p = test::payloadOf(*f.find("XNOD"));
    edit(p);
    test::setRawPayload(*f.find("XNOD"), p);
    return test::assembleRaw(f);
  }
  Result<FileContents> decode(const std::vector<uint8_t>& b) {
    return decodeFile(b.data(), b.size(), "damaged.lsvdag");
  }
  Dag dag_;
  std::vector<uint8_t> bytes_;
  RawFile raw_;
};

TEST_F(CompactDamage, OldReadersRefuseTheFileByName) {
  RawFile f = raw_;
  f.minor = 0;  // a 1.0 file cannot hold XNOD: it is an unknown required section
  EXPECT_TRUE(failsWith(decode(test::assembleRaw(f)), StatusCode::kUnsupportedFormat,
                        "unknown required section 'XLVL'"));
}

TEST_F(CompactDamage, BothEncodingsOrNeitherAreRefused) {
  RawFile f = raw_;
  f.sections.erase(f.sections.begin() + static_cast<std::ptrdiff_t>(f.indexOf("XNOD")));
  EXPECT_TRUE(failsWith(decode(test::assembleRaw(f)), StatusCode::kCorruptFile,
                        "missing required section 'XNOD'"));
  auto svdag = encodeFile(dag_, {});
  ASSERT_TRUE(svdag);
  RawFile s = test::parseRaw(*svdag);
  RawFile both = raw_;
  both.sections.push_back(*s.find("LVLS"));
  EXPECT_TRUE(
      failsWith(decode(test::assembleRaw(both)), StatusCode::kCorruptFile, "two node encodings"));
}

TEST_F(CompactDamage, HeadsTablesAndPointersAreChecked) {
  // XLVL rows: the root's height starts at byte 0 of XNOD.
  using namespace detail::compact;
  EXPECT_TRUE(failsWith(decode(withNodes([](std::vector<uint8_t>& p) { p[kHeadRadixAt] = 7; })),
                        StatusCode::kCorruptFile, "radix 7"));
  EXPECT_TRUE(failsWith(decode(withNodes([](std::vector<uint8_t>& p) { p[kHeadWidth2At] = 0; })),
                        StatusCode::kCorruptFile, "pointer widths"));
  EXPECT_TRUE(failsWith(decode(withNodes([](std::vector<uint8_t>& p) { p[kHeadReservedAt] = 1; })),
                        StatusCode::kCorruptFile, "reserved byte"));
  EXPECT_TRUE(
      failsWith(decode(withNodes([](std::vector<uint8_t>& p) { p[kHeadTableCountAt + 1] = 9; })),
                StatusCode::kCorruptFile, "table count"));
  // The root's header (after its head and table): no children.
  EXPECT_TRUE(failsWith(decode(withNodes([](std::vector<uint8_t>& p) {
                          const uint32_t t = p[kHeadTableCountAt];
                          const size_t at = kHeadSize + kEntrySize * t;
                          p[at] = 0;
                          p[at + 1] = 0;
                        })),
                        StatusCode::kCorruptFile, "has no children"));
  // A flag in XLVL that says the opposite of the radix.
  RawFile f = raw_;
  std::vector<uint8_t> lv = test::payloadOf(*f.find("XLVL"));
  lv[4] = 0;
  test::setRawPayload(*f.find("XLVL"), lv);
  EXPECT_TRUE(failsWith(decode(test::assembleRaw(f)), StatusCode::kCorruptFile,
                        "XLVL flags say the opposite"));
  lv[4] = 2;
  test::setRawPayload(*f.find("XLVL"), lv);
  EXPECT_TRUE(
      failsWith(decode(test::assembleRaw(f)), StatusCode::kCorruptFile, "reserved bits set"));
}

TEST_F(CompactDamage, RandomDamageFailsCleanlyOrDecodes) {
  // Every byte of XNOD in turn, then random bytes: decoding and full
  // validation fail with kCorruptFile or succeed, never crash or read
  // outside the section (AddressSanitizer); a file that passes full
  // validation is the canonical encoding of the voxels it decodes to.
  testing::Rng rng(17);
  const size_t n = test::payloadOf(*raw_.find("XNOD")).size();
  size_t decoded = 0, refused = 0;
  for (size_t i = 0; i < n + 400; ++i) {
    const size_t at = i < n ? i : rng.below(static_cast<uint32_t>(n));
    const uint8_t v = static_cast<uint8_t>(i < n ? 0xFF : rng.below(256));
    const std::vector<uint8_t> b = withNodes([&](std::vector<uint8_t>& p) { p[at] ^= v; });
    auto file = decode(b);
    auto report = validateEncodedFile(b.data(), b.size(), ValidationMode::kFull);
    if (file) {
      ++decoded;
      if (report) {
        // Another valid file (the checksum, resealed here, is what catches
        // such damage): then it is the canonical encoding of what it holds.
        auto again = encodeFile(file->dag, {}, with(NodeEncoding::kSymmetric));
        ASSERT_TRUE(again);
        EXPECT_EQ(*again, b) << "byte " << at;
      }
    } else {
      ++refused;
      EXPECT_EQ(file.status().code(), StatusCode::kCorruptFile) << file.status().toString();
      EXPECT_FALSE(report);
    }
  }
  EXPECT_GT(refused, n / 2);
}

}  // namespace
}  // namespace lsvdag
