// The committed golden files of format-spec/golden/: valid ones decode to the
// voxels their sidecar lists; every truncated prefix and every single-bit flip
// of them is rejected; invalid ones fail with the error their sidecar names.
#include <gtest/gtest.h>
#include <zstd.h>

#include <dirent.h>
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "lsvdag/format.h"
#include "lsvdag/view.h"
#include "support/expect.h"
#include "support/raw_file.h"
#include "support/scenes.h"

namespace lsvdag {
namespace {

const std::string kGoldenDir = LSVDAG_GOLDEN_DIR;

// Names (without extension) of the .lsvdag files in a golden folder.
std::vector<std::string> goldenNames(const std::string& sub) {
  std::vector<std::string> names;
  if (DIR* d = opendir((kGoldenDir + "/" + sub).c_str())) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      const std::string ext = ".lsvdag";
      if (n.size() > ext.size() && n.compare(n.size() - ext.size(), ext.size(), ext) == 0) {
        names.push_back(n.substr(0, n.size() - ext.size()));
      }
    }
    closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

// A sidecar: "key rest-of-line" lines; '#' starts a comment line.
std::multimap<std::string, std::string> readSidecar(const std::string& path) {
  std::multimap<std::string, std::string> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t sp = line.find(' ');
    out.emplace(line.substr(0, sp), sp == std::string::npos ? "" : line.substr(sp + 1));
  }
  return out;
}

std::string one(const std::multimap<std::string, std::string>& m, const std::string& key) {
  auto it = m.find(key);
  return it == m.end() ? std::string() : it->second;
}

TEST(Golden, FoldersAreNotEmpty) {
  EXPECT_GE(goldenNames("v1.0").size(), 4u) << kGoldenDir;
  EXPECT_GE(goldenNames("v1.1").size(), 3u) << kGoldenDir;
  EXPECT_GE(goldenNames("v1.2").size(), 3u) << kGoldenDir;
  EXPECT_GE(goldenNames("invalid").size(), 10u) << kGoldenDir;
}

class ValidGolden : public ::testing::TestWithParam<std::string> {
 protected:
  // GetParam() is "<version folder>/<name>".
  std::string path() const { return kGoldenDir + "/" + GetParam() + ".lsvdag"; }
  std::multimap<std::string, std::string> sidecar() const {
    return readSidecar(kGoldenDir + "/" + GetParam() + ".txt");
  }
};

TEST_P(ValidGolden, DecodesToTheExpectedVoxels) {
  const auto expect = sidecar();
  ASSERT_FALSE(expect.empty()) << "missing sidecar for " << GetParam();
  auto file = readFile(path());
  ASSERT_TRUE(file) << file.status().toString();
  const Dag& dag = file->dag;
  EXPECT_EQ(std::to_string(dag.levels), one(expect, "levels"));
  const std::vector<test::Voxel> voxels = test::sortedVoxels(dag);
  EXPECT_EQ(std::to_string(voxels.size()), one(expect, "voxels"));
  EXPECT_EQ(std::to_string(file->info.voxelCount), one(expect, "voxels"));
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016" PRIx64, test::coordinateHash(voxels));
  EXPECT_EQ(hash, one(expect, "coords_xxh64"));
  EXPECT_EQ(std::to_string(file->info.fileBytes), one(expect, "file_bytes"));
  const bool svdag = file->info.encoding == NodeEncoding::kSvdag;
  const SectionInfo* node = file->info.section(svdag ? "NODE" : "XNOD");
  ASSERT_NE(node, nullptr);
  EXPECT_EQ(node->compression == 1 ? "zstd" : "raw", one(expect, "compression"));
  if (expect.count("encoding") != 0) {
    EXPECT_EQ(encodingName(file->info.encoding), one(expect, "encoding"));
  } else {
    EXPECT_TRUE(svdag);
  }

  std::vector<test::Voxel> listed;
  auto range = expect.equal_range("voxel");
  for (auto it = range.first; it != range.second; ++it) {
    std::istringstream s(it->second);
    test::Voxel v{};
    s >> v[0] >> v[1] >> v[2];
    listed.push_back(v);
  }
  if (!listed.empty()) {
    EXPECT_EQ(listed, voxels);
  }

  range = expect.equal_range("nodes");
  for (auto it = range.first; it != range.second; ++it) {
    std::istringstream s(it->second);
    int h = 0;
    uint32_t n = 0;
    s >> h >> n;
    EXPECT_EQ(file->info.nodeCount(h), n) << "height " << h;  // stored nodes
  }
  Metadata meta;
  range = expect.equal_range("metadata");
  for (auto it = range.first; it != range.second; ++it) {
    const size_t eq = it->second.find('=');
    meta.emplace(it->second.substr(0, eq), it->second.substr(eq + 1));
  }
  EXPECT_EQ(file->info.metadata, meta);

  auto report = validateFile(path(), ValidationMode::kFull);
  EXPECT_TRUE(report) << report.status().toString();
  auto quick = validateFile(path(), ValidationMode::kQuick);
  EXPECT_TRUE(quick) << quick.status().toString();
  auto info = readFileInfo(path());
  ASSERT_TRUE(info) << info.status().toString();
  EXPECT_EQ(info->voxelCount, voxels.size());
}

TEST_P(ValidGolden, ReencodesToTheSameBytes) {
  const std::vector<uint8_t> bytes = test::readBytes(path());
  auto file = decodeFile(bytes.data(), bytes.size());
  ASSERT_TRUE(file) << file.status().toString();
  // Sections this writer does not know are not carried over on rewrite.
  bool unknownSections = false;
  for (const SectionInfo& s : file->info.sections) unknownSections |= !s.known;
  WriteOptions options;
  options.encoding = file->info.encoding;
  bool sameZstd = true;
  const bool svdag = file->info.encoding == NodeEncoding::kSvdag;
  if (file->info.section(svdag ? "NODE" : "XNOD")->compression == 1) {
    options.nodeCompression = SectionCompression::kZstd;
    options.zstdLevel = 19;
    // Frames are only byte-stable for the zstd version that made the file.
    sameZstd = one(sidecar(), "zstd_version") == std::to_string(ZSTD_versionNumber());
  }
  auto again = encodeFile(file->dag, file->info.metadata, options);
  ASSERT_TRUE(again) << again.status().toString();
  if (!unknownSections && sameZstd) {
    EXPECT_EQ(*again, bytes);
  }
  auto back = decodeFile(again->data(), again->size());
  ASSERT_TRUE(back) << back.status().toString();
  EXPECT_EQ(back->dag.leaves, file->dag.leaves);
  ASSERT_EQ(back->dag.interior.size(), file->dag.interior.size());
  for (size_t i = 0; i < back->dag.interior.size(); ++i) {
    EXPECT_EQ(back->dag.interior[i].masks, file->dag.interior[i].masks);
    EXPECT_EQ(back->dag.interior[i].children, file->dag.interior[i].children);
  }
  EXPECT_EQ(back->info.metadata, file->info.metadata);
  for (const SectionInfo& s : back->info.sections) EXPECT_TRUE(s.known) << s.tag;
  if (unknownSections) {
    EXPECT_LT(again->size(), bytes.size());
  }
}

TEST_P(ValidGolden, EveryTruncatedPrefixIsRejected) {
  const std::vector<uint8_t> bytes = test::readBytes(path());
  ASSERT_FALSE(bytes.empty());
  for (size_t n = 0; n < bytes.size(); ++n) {
    const std::vector<uint8_t> prefix(bytes.begin(), bytes.begin() + static_cast<ptrdiff_t>(n));
    auto read = decodeFile(prefix.data(), prefix.size(), "prefix");
    ASSERT_FALSE(read) << "prefix of " << n << " bytes was accepted";
    ASSERT_NE(read.status().code(), StatusCode::kInternal) << read.status().message();
    auto full = validateEncodedFile(prefix.data(), prefix.size(), ValidationMode::kFull, "prefix");
    ASSERT_FALSE(full) << "prefix of " << n << " bytes passed full validation";
    auto quick =
        validateEncodedFile(prefix.data(), prefix.size(), ValidationMode::kQuick, "prefix");
    ASSERT_FALSE(quick) << "prefix of " << n << " bytes passed header validation";
    ASSERT_FALSE(decodeFileInfo(prefix.data(), prefix.size(), "prefix"));
    if (n >= 8) {
      ASSERT_EQ(full.status().code(), StatusCode::kCorruptFile) << full.status().message();
    }
  }
}

// Point, box and ray queries over a view, as the tools make them.
void exercise(const DagView& view) {
  const uint32_t side = 1u << view.levels();
  for (uint32_t k = 0; k < 8; ++k) {
    (void)view.contains(k * side / 8, (7 - k) * side / 8, side / 2);
  }
  (void)view.countInBox({0, 0, 0}, {side, side, side});
  for (int r = 0; r < 16; ++r) {
    Ray ray;
    ray.origin = {-1.0, 0.3 * side, 0.7 * side};
    ray.direction = {1.0, 0.01 * r, -0.02 * r};
    (void)view.castRay(ray);
  }
}

TEST_P(ValidGolden, EverySingleBitFlipIsDetected) {
  std::vector<uint8_t> bytes = test::readBytes(path());
  ASSERT_FALSE(bytes.empty());
  for (size_t i = 0; i < bytes.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      bytes[i] = static_cast<uint8_t>(bytes[i] ^ (1u << bit));
      auto full = validateEncodedFile(bytes.data(), bytes.size(), ValidationMode::kFull, "flipped");
      ASSERT_FALSE(full) << "flip of bit " << bit << " of byte " << i << " went undetected";
      ASSERT_NE(full.status().code(), StatusCode::kInternal) << full.status().message();
      auto read = decodeFile(bytes.data(), bytes.size(), "flipped");
      ASSERT_FALSE(read) << "flip of bit " << bit << " of byte " << i << " was read";
      // What lsvdag-info and lsvdag-render do with it: the header read, and
      // a view (which does not check NODE at open) queried and ray cast;
      // wrong answers are allowed, reads out of bounds are not.
      (void)decodeFileInfo(bytes.data(), bytes.size(), "flipped");
      if (auto view = DagView::fromEncoded(bytes, {}, "flipped")) exercise(*view);
      bytes[i] = static_cast<uint8_t>(bytes[i] ^ (1u << bit));
    }
  }
}

std::string paramName(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param;
  for (char& c : n) {
    if (c == '/' || c == '.') c = '_';
  }
  return n;
}

std::vector<std::string> inFolder(const std::string& sub) {
  std::vector<std::string> out;
  for (const std::string& n : goldenNames(sub)) out.push_back(sub + "/" + n);
  return out;
}

INSTANTIATE_TEST_SUITE_P(V1_0, ValidGolden, ::testing::ValuesIn(inFolder("v1.0")), paramName);
INSTANTIATE_TEST_SUITE_P(V1_1, ValidGolden, ::testing::ValuesIn(inFolder("v1.1")), paramName);
INSTANTIATE_TEST_SUITE_P(V1_2, ValidGolden, ::testing::ValuesIn(inFolder("v1.2")), paramName);

class InvalidGolden : public ::testing::TestWithParam<std::string> {};

TEST_P(InvalidGolden, FailsWithTheDocumentedError) {
  const std::string base = kGoldenDir + "/invalid/" + GetParam();
  const auto expect = readSidecar(base + ".txt");
  ASSERT_FALSE(expect.empty()) << "missing sidecar for " << GetParam();
  const std::string codeName = one(expect, "code");
  const std::string message = one(expect, "message");
  const std::string rejectedBy = one(expect, "rejected_by");
  StatusCode code = StatusCode::kInternal;
  for (StatusCode c : {StatusCode::kCorruptFile, StatusCode::kUnsupportedFormat}) {
    if (codeName == statusCodeName(c)) code = c;
  }
  ASSERT_NE(code, StatusCode::kInternal) << "unknown code '" << codeName << "'";
  const std::string path = base + ".lsvdag";

  auto check = [&](const std::string& stage, const Status& st) {
    if (rejectedBy.find(stage) != std::string::npos) {
      EXPECT_TRUE(test::failsWith(st, code, message)) << stage;
      EXPECT_EQ(st.message().rfind(path, 0), 0u)
          << "message should start with the file name: " << st.message();
    } else {
      EXPECT_TRUE(st.isOk()) << stage << ": " << st.toString();
    }
  };
  check("header", test::statusOf(validateFile(path, ValidationMode::kQuick)));
  check("read", test::statusOf(readFile(path)));
  check("full", test::statusOf(validateFile(path, ValidationMode::kFull)));
  EXPECT_NE(rejectedBy.find("full"), std::string::npos)
      << "full validation rejects every invalid file";
}

INSTANTIATE_TEST_SUITE_P(Invalid, InvalidGolden, ::testing::ValuesIn(goldenNames("invalid")),
                         paramName);

}  // namespace
}  // namespace lsvdag
