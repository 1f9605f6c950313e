// Versioning and section rules: another major is refused, a newer minor is
// read, unknown optional sections are skipped, unknown required ones refused,
// each with its own message.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "lsvdag/format.h"
#include "support/expect.h"
#include "support/raw_file.h"
#include "support/scenes.h"

namespace lsvdag {
namespace {

using test::failsWith;
using test::RawFile;
using test::RawSection;

class Compat : public ::testing::Test {
 protected:
  void SetUp() override {
    dag_ = test::dagFromVoxels(5, test::fewVoxelsScene());
    auto b = encodeFile(dag_, {{kMetaProducer, "compat test"}, {kMetaSource, "few voxels"}});
    ASSERT_TRUE(b);
    bytes_ = *b;
    raw_ = test::parseRaw(bytes_);
  }
  Result<FileContents> decode(const std::vector<uint8_t>& b) {
    return decodeFile(b.data(), b.size(), "compat.lsvdag");
  }
  Result<ValidationReport> validate(const std::vector<uint8_t>& b, ValidationMode mode) {
    return validateEncodedFile(b.data(), b.size(), mode, "compat.lsvdag");
  }
  static RawSection section(const std::string& tag, uint32_t flags, std::vector<uint8_t> bytes) {
    RawSection s;
    s.tag = tag;
    test::setRawPayload(s, std::move(bytes));
    s.flags |= flags;
    return s;
  }

  Dag dag_;
  std::vector<uint8_t> bytes_;
  RawFile raw_;
};

TEST_F(Compat, TheTestAssemblerReproducesTheEncoder) { EXPECT_EQ(test::assembleRaw(raw_), bytes_); }

TEST_F(Compat, BadMagicUnknownMajorAndUnknownRequiredSectionHaveDistinctErrors) {
  std::vector<uint8_t> magic = bytes_;
  magic[3] = 'X';
  RawFile major = raw_;
  major.major = 2;
  RawFile required = raw_;
  required.sections.push_back(section("FUTR", 1, {1, 2, 3}));

  const Status a = test::statusOf(decode(magic));
  const Status b = test::statusOf(decode(test::assembleRaw(major)));
  const Status c = test::statusOf(decode(test::assembleRaw(required)));
  EXPECT_TRUE(failsWith(a, StatusCode::kUnsupportedFormat,
                        "compat.lsvdag: not an .lsvdag file: bad magic"));
  EXPECT_TRUE(failsWith(b, StatusCode::kUnsupportedFormat,
                        "compat.lsvdag: unsupported major version 2 (this reader supports 1)"));
  EXPECT_TRUE(failsWith(c, StatusCode::kUnsupportedFormat,
                        "compat.lsvdag: unknown required section 'FUTR'"));
  EXPECT_NE(a.message(), b.message());
  EXPECT_NE(b.message(), c.message());
  // The same errors from header-only validation.
  EXPECT_TRUE(failsWith(validate(magic, ValidationMode::kQuick), StatusCode::kUnsupportedFormat,
                        "bad magic"));
  EXPECT_TRUE(failsWith(validate(test::assembleRaw(major), ValidationMode::kQuick),
                        StatusCode::kUnsupportedFormat, "major version 2"));
  EXPECT_TRUE(failsWith(validate(test::assembleRaw(required), ValidationMode::kQuick),
                        StatusCode::kUnsupportedFormat, "unknown required section"));
}

// A file of another kind is named by its kind, never shown as raw bytes.
TEST_F(Compat, AFileOfAnotherKindIsNamedNotQuoted) {
  auto bytesOf = [](std::initializer_list<int> head, size_t size) {
    std::vector<uint8_t> b(size, 0);
    size_t i = 0;
    for (int v : head) b[i++] = static_cast<uint8_t>(v);
    return b;
  };
  std::vector<uint8_t> svdag(44 + 4 * 10, 0x9A);
  svdag[40] = 10;
  svdag[41] = svdag[42] = svdag[43] = 0;
  const std::string text = "v 0 0 0\nf 1 2 3\n";
  struct Case {
    std::vector<uint8_t> bytes;
    const char* says;
  } cases[] = {
      {bytesOf({0x89, 'P', 'N', 'G', 13, 10, 26, 10}, 64), "it is a PNG image"},
      {bytesOf({0x28, 0xB5, 0x2F, 0xFD}, 64), "it is zstd-compressed"},
      {bytesOf({0x1F, 0x8B, 8}, 64), "it is gzip-compressed"},
      {bytesOf({0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0, 0xE0}, 64), "it is an OpenVDB file"},
      {bytesOf({'p', 'l', 'y', '\n'}, 64), "it is a PLY mesh"},
      {svdag, "it looks like the paper tool's .svdag (name it .svdag)"},
      {std::vector<uint8_t>(text.begin(), text.end()), "it is text"},
      {bytesOf({0xC3, 0x28, 0xFF, 0x01}, 64), "no known format starts with bytes c3 28 ff 01 00"},
  };
  for (const Case& c : cases) {
    const Status s = test::statusOf(decode(c.bytes));
    EXPECT_TRUE(failsWith(s, StatusCode::kUnsupportedFormat,
                          "compat.lsvdag: not an .lsvdag file: bad magic at byte 0"));
    EXPECT_NE(s.message().find(c.says), std::string::npos) << s.message();
    for (char ch : s.message()) {
      EXPECT_TRUE(ch >= 0x20 && ch < 0x7F) << "a byte outside printable ASCII: " << s.message();
    }
  }
}

TEST_F(Compat, OtherMajorVersionsAreRefusedBeforeAnythingElse) {
  for (uint16_t m : {uint16_t{0}, uint16_t{3}, uint16_t{0xFFFF}}) {
    std::vector<uint8_t> b = bytes_;
    test::putLE16(b, 8, m);  // header checksum not updated: the version is checked first
    EXPECT_TRUE(failsWith(decode(b), StatusCode::kUnsupportedFormat,
                          "unsupported major version " + std::to_string(m)));
  }
}

TEST_F(Compat, UnknownOptionalSectionsAreSkipped) {
  RawFile f = raw_;
  f.sections.insert(f.sections.begin(), section("XTRA", 0, {'h', 'i'}));
  RawSection odd = section("ODDC", 0, {1, 2, 3, 4});
  odd.flags = 5u << 4;  // an unknown compression method, in an optional section
  odd.rawLength = 1u << 30;
  f.sections.push_back(odd);
  const std::vector<uint8_t> b = test::assembleRaw(f);
  auto file = decode(b);
  ASSERT_TRUE(file) << file.status().toString();
  EXPECT_TRUE(test::sameDag(file->dag, dag_));
  ASSERT_EQ(file->info.sections.size(), 6u);
  EXPECT_FALSE(file->info.section("XTRA")->known);
  EXPECT_FALSE(file->info.section("ODDC")->known);
  EXPECT_TRUE(validate(b, ValidationMode::kFull))
      << validate(b, ValidationMode::kFull).status().toString();
  // They are still covered by their checksums.
  std::vector<uint8_t> damaged = b;
  damaged[file->info.section("XTRA")->offset] ^= 1;
  EXPECT_TRUE(failsWith(validate(damaged, ValidationMode::kFull), StatusCode::kCorruptFile,
                        "XTRA section: checksum mismatch"));
  EXPECT_TRUE(validate(damaged, ValidationMode::kQuick));
}

TEST_F(Compat, NewerMinorVersionIsReadAsFarAsItIsUnderstood) {
  // What a hypothetical 1.2 might do: a longer fixed header, longer TOC
  // entries, longer GRID/LVLS/META payloads and a new optional section.
  RawFile f = raw_;
  f.minor = kFormatVersion.minor + 1;
  f.fixedHeaderSize = 48;
  f.tocEntrySize = 48;
  for (const char* tag : {"GRID", "LVLS", "META"}) {
    RawSection* s = f.find(tag);
    std::vector<uint8_t> p = test::payloadOf(*s);
    p.insert(p.end(), {0xAB, 0xCD, 0xEF, 0x01});
    test::setRawPayload(*s, p);
  }
  f.sections.push_back(section("NEW1", 0, {7, 7, 7}));
  const std::vector<uint8_t> b = test::assembleRaw(f);
  auto file = decode(b);
  ASSERT_TRUE(file) << file.status().toString();
  EXPECT_EQ(file->info.version, (FormatVersion{1, f.minor}));
  EXPECT_TRUE(test::sameDag(file->dag, dag_));
  EXPECT_EQ(file->info.metadata.at(kMetaProducer), "compat test");
  auto report = validate(b, ValidationMode::kFull);
  ASSERT_TRUE(report) << report.status().toString();
  EXPECT_EQ(report->version, (FormatVersion{1, f.minor}));
  // Re-encoding writes the oldest version with the file's features (1.0 for svdag).
  auto again = encodeFile(file->dag, file->info.metadata);
  ASSERT_TRUE(again);
  EXPECT_EQ(*again, bytes_);
}

TEST_F(Compat, AMinorZeroFileMustHaveTheExactLayout) {
  RawFile entry = raw_;
  entry.tocEntrySize = 48;
  EXPECT_TRUE(failsWith(decode(test::assembleRaw(entry)), StatusCode::kCorruptFile,
                        "table-of-contents entry size 48"));
  RawFile fixed = raw_;
  fixed.fixedHeaderSize = 40;
  EXPECT_TRUE(failsWith(decode(test::assembleRaw(fixed)), StatusCode::kCorruptFile, "header size"));
  RawFile grid = raw_;
  std::vector<uint8_t> p = test::payloadOf(*grid.find("GRID"));
  p.resize(p.size() + 8, 0);
  test::setRawPayload(*grid.find("GRID"), p);
  EXPECT_TRUE(failsWith(decode(test::assembleRaw(grid)), StatusCode::kCorruptFile,
                        "GRID section: length 56, expected 48"));
  RawFile meta = raw_;
  p = test::payloadOf(*meta.find("META"));
  p.push_back(0);
  test::setRawPayload(*meta.find("META"), p);
  EXPECT_TRUE(
      failsWith(decode(test::assembleRaw(meta)), StatusCode::kCorruptFile, "after the last entry"));
}

TEST_F(Compat, KnownSectionsMustCarryTheirRequiredFlag) {
  RawFile grid = raw_;
  grid.find("GRID")->flags &= ~1u;
  EXPECT_TRUE(failsWith(decode(test::assembleRaw(grid)), StatusCode::kCorruptFile,
                        "do not mark it required"));
  RawFile meta = raw_;
  meta.find("META")->flags |= 1u;
  EXPECT_TRUE(
      failsWith(decode(test::assembleRaw(meta)), StatusCode::kCorruptFile, "mark it required"));
}

TEST_F(Compat, SectionOrderAndExtraZeroPaddingAreAccepted) {
  RawFile f = raw_;
  std::swap(f.sections[0], f.sections[3]);  // NODE first, GRID last
  const std::vector<uint8_t> b = test::assembleRaw(f, 24);
  auto file = decode(b);
  ASSERT_TRUE(file) << file.status().toString();
  EXPECT_TRUE(test::sameDag(file->dag, dag_));
  EXPECT_TRUE(validate(b, ValidationMode::kFull));
}

TEST_F(Compat, TableOfContentsRules) {
  RawFile dup = raw_;
  dup.sections.push_back(section("XTRA", 0, {}));
  dup.sections.push_back(section("XTRA", 0, {}));
  EXPECT_TRUE(failsWith(decode(test::assembleRaw(dup)), StatusCode::kCorruptFile,
                        "a second section with this tag"));
  RawFile tag = raw_;
  tag.sections.push_back(section("X\x01YZ", 0, {}));
  EXPECT_TRUE(failsWith(decode(test::assembleRaw(tag)), StatusCode::kCorruptFile,
                        "is not 4 printable ASCII characters"));
  RawFile none = raw_;
  none.sections.clear();
  EXPECT_TRUE(
      failsWith(decode(test::assembleRaw(none)), StatusCode::kCorruptFile, "section count 0"));
  RawFile flags = raw_;
  flags.headerFlags = 1;
  EXPECT_TRUE(failsWith(decode(test::assembleRaw(flags)), StatusCode::kCorruptFile,
                        "reserved header flags"));
  RawFile rawLength = raw_;
  rawLength.find("GRID")->rawLength = 40;
  EXPECT_TRUE(failsWith(decode(test::assembleRaw(rawLength)), StatusCode::kCorruptFile,
                        "differs from the stored length"));

  std::vector<uint8_t> misaligned = bytes_;
  const size_t lvls = test::tocEntryAt(raw_.indexOf("LVLS"));
  test::putLE64(misaligned, lvls + 8, test::getLE64(misaligned, lvls + 8) + 4);
  test::resealHeader(misaligned);
  EXPECT_TRUE(failsWith(validate(misaligned, ValidationMode::kQuick), StatusCode::kCorruptFile,
                        "is not a multiple of 8"));
  std::vector<uint8_t> past = bytes_;
  const size_t node = test::tocEntryAt(raw_.indexOf("NODE"));
  test::putLE64(past, node + 16, 1u << 20);
  test::resealHeader(past);
  EXPECT_TRUE(failsWith(validate(past, ValidationMode::kQuick), StatusCode::kCorruptFile,
                        "runs past the end of the file"));
  std::vector<uint8_t> huge = bytes_;
  test::putLE64(huge, node + 8, ~uint64_t{7});
  test::resealHeader(huge);
  EXPECT_TRUE(failsWith(validate(huge, ValidationMode::kQuick), StatusCode::kCorruptFile,
                        "runs past the end of the file"));
}

TEST_F(Compat, AHugeTableOfContentsCostsLinearTime) {
  // 60,000 empty optional sections: a quadratic duplicate check would take
  // minutes; the file must still decode in a moment.
  RawFile f = raw_;
  for (uint32_t i = 0; i < 60000; ++i) {
    std::string tag(4, 'a');
    uint32_t v = i;
    for (char& c : tag) {
      c = static_cast<char>('a' + v % 26);  // lower case: no clash with GRID etc.
      v /= 26;
    }
    f.sections.push_back(section(tag, 0, {}));
  }
  const std::vector<uint8_t> b = test::assembleRaw(f);
  auto file = decode(b);
  ASSERT_TRUE(file) << file.status().toString();
  EXPECT_EQ(file->info.sections.size(), 60004u);
  EXPECT_TRUE(validate(b, ValidationMode::kFull));
}

TEST_F(Compat, ZstdSectionsAnywhereAreDecoded) {
  RawFile f = raw_;
  for (RawSection& s : f.sections) {
    const std::vector<uint8_t> p = test::payloadOf(s);
    test::setZstdPayload(s, p);
  }
  const std::vector<uint8_t> b = test::assembleRaw(f);
  auto file = decode(b);
  ASSERT_TRUE(file) << file.status().toString();
  EXPECT_TRUE(test::sameDag(file->dag, dag_));
  EXPECT_EQ(file->info.metadata.at(kMetaSource), "few voxels");
  auto report = validate(b, ValidationMode::kFull);
  EXPECT_TRUE(report) << report.status().toString();
}

}  // namespace
}  // namespace lsvdag
