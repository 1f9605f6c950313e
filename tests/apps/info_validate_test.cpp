// lsvdag-info and lsvdag-validate, run as programs: exit codes, messages, JSON.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "lsvdag/format.h"
#include "support/run_app.h"
#include "support/scenes.h"

namespace lsvdag {
namespace {

const std::string kInfo = LSVDAG_INFO_EXE;
const std::string kValidate = LSVDAG_VALIDATE_EXE;
const std::string kGolden = LSVDAG_GOLDEN_DIR;

using testing::AppRun;

AppRun run(const std::string& exe, const std::vector<std::string>& args) {
  return testing::runApp(exe, args);
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// A strict JSON syntax check (RFC 8259), enough to prove the output parses.
class JsonChecker {
 public:
  explicit JsonChecker(const std::string& s) : s_(s) {}
  bool valid() {
    ws();
    if (!value()) return false;
    ws();
    return i_ == s_.size();
  }

 private:
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r'))
      ++i_;
  }
  bool lit(const char* w) {
    const std::string word = w;
    if (s_.compare(i_, word.size(), word) != 0) return false;
    i_ += word.size();
    return true;
  }
  bool value() {
    if (i_ >= s_.size()) return false;
    const char c = s_[i_];
    if (c == '{') return object();
    if (c == '[') return array();
    if (c == '"') return string();
    if (c == 't') return lit("true");
    if (c == 'f') return lit("false");
    if (c == 'n') return lit("null");
    return number();
  }
  bool object() {
    ++i_;
    ws();
    if (i_ < s_.size() && s_[i_] == '}') return ++i_, true;
    while (true) {
      ws();
      if (!string()) return false;
      ws();
      if (i_ >= s_.size() || s_[i_] != ':') return false;
      ++i_;
      ws();
      if (!value()) return false;
      ws();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      return i_ < s_.size() && s_[i_++] == '}';
    }
  }
  bool array() {
    ++i_;
    ws();
    if (i_ < s_.size() && s_[i_] == ']') return ++i_, true;
    while (true) {
      ws();
      if (!value()) return false;
      ws();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      return i_ < s_.size() && s_[i_++] == ']';
    }
  }
  bool string() {
    if (i_ >= s_.size() || s_[i_] != '"') return false;
    ++i_;
    while (i_ < s_.size()) {
      const unsigned char c = static_cast<unsigned char>(s_[i_++]);
      if (c == '"') return true;
      if (c < 0x20) return false;
      if (c == '\\') {
        if (i_ >= s_.size()) return false;
        const char e = s_[i_++];
        if (e == 'u') {
          for (int k = 0; k < 4; ++k) {
            if (i_ >= s_.size() || !std::isxdigit(static_cast<unsigned char>(s_[i_++])))
              return false;
          }
        } else if (!contains("\"\\/bfnrt", std::string(1, e))) {
          return false;
        }
      }
    }
    return false;
  }
  bool number() {
    const size_t start = i_;
    if (i_ < s_.size() && s_[i_] == '-') ++i_;
    while (i_ < s_.size() && (std::isdigit(static_cast<unsigned char>(s_[i_])) || s_[i_] == '.' ||
                              s_[i_] == 'e' || s_[i_] == 'E' || s_[i_] == '+' || s_[i_] == '-')) {
      ++i_;
    }
    return i_ > start && std::isdigit(static_cast<unsigned char>(s_[i_ - 1]));
  }
  const std::string& s_;
  size_t i_ = 0;
};

const std::string kFew = kGolden + "/v1.0/few_voxels_l5.lsvdag";

TEST(InfoApp, PrintsASummary) {
  const AppRun r = run(kInfo, {kFew});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "format      1.0")) << r.out;
  EXPECT_TRUE(contains(r.out, "levels      5")) << r.out;
  EXPECT_TRUE(contains(r.out, "voxels      7")) << r.out;
  EXPECT_TRUE(contains(r.out, "NODE")) << r.out;
  EXPECT_TRUE(contains(r.out, "producer = ")) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(InfoApp, PrintsJson) {
  const AppRun r = run(kInfo, {kFew, "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(JsonChecker(r.out).valid()) << r.out;
  for (const char* key :
       {"\"format_version\": \"1.0\"", "\"levels\": 5", "\"voxels\": 7",
        "\"nodes\": ", "\"nodes_per_height\": [0, 0, ", "\"bytes_svdag\": ", "\"bytes_paper\": ",
        "\"file_bytes\": ", "\"grid\": {\"origin\": [-1.5, 2, 0.25], \"voxel_size\": 0.125}",
        "\"metadata\": {", "\"producer\": ", "\"sections\": ["}) {
    EXPECT_TRUE(contains(r.out, key)) << key << " missing in " << r.out;
  }
}

TEST(InfoApp, JsonEscapesMetadata) {
  const std::string path = ::testing::TempDir() + "lsvdag-info-escape.lsvdag";
  const Dag dag = test::dagFromVoxels(3, {{1, 2, 3}});
  ASSERT_TRUE(writeFile(path, dag, {{"we\"ird", "a\\b\nc\td\x01 \xC3\xBC"}}).isOk());
  const AppRun r = run(kInfo, {path, "--json"});
  std::remove(path.c_str());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(JsonChecker(r.out).valid()) << r.out;
  EXPECT_TRUE(contains(r.out, "\"we\\\"ird\": \"a\\\\b\\nc\\td\\u0001 \xC3\xBC\"")) << r.out;
  EXPECT_TRUE(contains(r.out, "\"nodes_per_height\": [0, 0, 1, 1]")) << r.out;
}

TEST(InfoApp, FailsOnBadFiles) {
  AppRun r = run(kInfo, {kGolden + "/invalid/bad_child_pointer.lsvdag"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(contains(r.err, "does not point at a height-")) << r.err;
  EXPECT_TRUE(r.out.empty());
  r = run(kInfo, {"/nonexistent.lsvdag"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(contains(r.err, "/nonexistent.lsvdag: cannot open")) << r.err;
}

TEST(InfoApp, ContainsAnswersOnePointQuery) {
  const std::string path = ::testing::TempDir() + "lsvdag-info-contains.lsvdag";
  ASSERT_TRUE(writeFile(path, test::dagFromVoxels(5, {{1, 2, 3}, {30, 31, 17}}), {}).isOk());
  struct Case {
    std::vector<std::string> args;
    std::string out;
  };
  for (const Case& c : std::vector<Case>{
           {{"--contains", "1", "2", "3"}, "voxel (1, 2, 3): set\n"},
           {{"--contains", "1", "2", "2"}, "voxel (1, 2, 2): empty\n"},
           {{"--contains", "30", "31", "17"}, "voxel (30, 31, 17): set\n"},
           {{"--contains", "0", "2", "2", "--lod", "1"}, "cell at lod 1 of (0, 2, 2): set\n"},
           {{"--contains", "0", "0", "0", "--lod", "2"}, "cell at lod 2 of (0, 0, 0): set\n"},
           {{"--contains", "0", "0", "4", "--lod", "2"}, "cell at lod 2 of (0, 0, 4): empty\n"},
           {{"--contains", "0", "0", "0", "--lod", "5"}, "cell at lod 5 of (0, 0, 0): set\n"},
           {{"--contains", "99", "0", "0"}, "voxel (99, 0, 0): empty\n"},
           // Outside on the negative side: empty too, not a parse error.
           {{"--contains", "-1", "2", "3"}, "voxel (-1, 2, 3): empty\n"},
           {{"--contains", "1", "-2", "3", "--lod", "1"}, "cell at lod 1 of (1, -2, 3): empty\n"},
           {{"--contains", "4294967296", "0", "0"}, "voxel (4294967296, 0, 0): empty\n"}}) {
    std::vector<std::string> args{path};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const AppRun r = run(kInfo, args);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.out, c.out);
  }
  AppRun r = run(kInfo, {path, "--contains", "1", "2", "3", "--json"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(JsonChecker(r.out).valid()) << r.out;
  EXPECT_TRUE(contains(r.out, "\"contains\": true")) << r.out;
  // A level of detail past the scene's levels, or without a query, is a
  // usage error, as in every tool.
  r = run(kInfo, {path, "--contains", "1", "2", "3", "--lod", "6"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(contains(r.err, "--lod 6 exceeds the 5 levels of " + path)) << r.err;
  r = run(kInfo, {path, "--lod", "1"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(contains(r.err, "--lod needs --contains")) << r.err;
  EXPECT_EQ(run(kInfo, {path, "--contains", "1", "2"}).exitCode, 2);
  r = run(kInfo, {"/nonexistent.lsvdag", "--contains", "1", "2", "3"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(contains(r.err, "/nonexistent.lsvdag")) << r.err;
  std::remove(path.c_str());
}

TEST(InfoApp, UsageErrorsExitWith2) {
  EXPECT_EQ(run(kInfo, {}).exitCode, 2);
  const AppRun r = run(kInfo, {kFew, "--no-such-flag"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_FALSE(r.err.empty());
  EXPECT_EQ(run(kInfo, {kFew, kFew}).exitCode, 2);
}

TEST(InfoApp, HelpAndVersion) {
  AppRun r = run(kInfo, {"--help"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_TRUE(contains(r.out, "--json")) << r.out;
  r = run(kInfo, {"--version"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_TRUE(contains(r.out, "lsvdag-info")) << r.out;
  EXPECT_TRUE(contains(r.out, "format 1.2")) << r.out;
}

TEST(ValidateApp, ValidFilesExitWith0) {
  // Every byte by default; --full (the default, still accepted) the same.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{kFew}, std::vector<std::string>{kFew, "--full"}}) {
    AppRun r = run(kValidate, args);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_TRUE(contains(r.out, kFew + ": valid (full check")) << r.out;
    EXPECT_TRUE(contains(r.out, "7 voxels")) << r.out;
  }
  AppRun r = run(kValidate, {kFew, "--quick"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(contains(r.out, kFew + ": valid (header and table of contents")) << r.out;
  EXPECT_TRUE(contains(r.out, "without --quick")) << r.out;
}

TEST(ValidateApp, InvalidFilesExitWith1AndNameTheCheck) {
  const std::string bad = kGolden + "/invalid/section_checksum.lsvdag";
  // The header alone is intact; only the full check finds the damaged section.
  EXPECT_EQ(run(kValidate, {bad, "--quick"}).exitCode, 0);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{bad}, std::vector<std::string>{bad, "--full"}}) {
    AppRun r = run(kValidate, args);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_TRUE(contains(r.err, "NODE section: checksum mismatch")) << r.err;
    EXPECT_TRUE(contains(r.err, "at byte") || contains(r.err, "over bytes")) << r.err;
  }
  AppRun r = run(kValidate, {kGolden + "/invalid/bad_magic.lsvdag", "--quick"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(contains(r.err, "bad magic")) << r.err;
  r = run(kValidate, {kGolden + "/invalid/non_canonical_order.lsvdag"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(contains(r.err, "canonical order")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// A file that cannot be read is a failure (1) as in every tool; usage
// errors are 2.
TEST(ValidateApp, UnreadableFilesExitWith1AndUsageErrorsWith2) {
  AppRun r = run(kValidate, {"/nonexistent.lsvdag"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(contains(r.err, "cannot open")) << r.err;
  EXPECT_EQ(run(kValidate, {::testing::TempDir()}).exitCode, 1);
  EXPECT_EQ(run(kValidate, {}).exitCode, 2);
  EXPECT_EQ(run(kValidate, {kFew, "--bogus"}).exitCode, 2);
  EXPECT_EQ(run(kValidate, {kFew, "--quick", "--full"}).exitCode, 2);
  r = run(kValidate, {"--version"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_TRUE(contains(r.out, "format 1.2")) << r.out;
  r = run(kValidate, {"--help"});
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_TRUE(contains(r.out, "--quick")) << r.out;
  EXPECT_TRUE(contains(r.out, "(the default)")) << r.out;
}

}  // namespace
}  // namespace lsvdag
