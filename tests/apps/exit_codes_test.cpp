// One exit-status convention for every tool (docs/user-guide.md, "Exit
// status"): each row of the guide's table, run on every tool it applies to.
// Interruption (130) is tested in interrupt_test.cpp and render_test.cpp.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/run_app.h"
#include "support/test_support.h"

namespace lsvdag::testing {
namespace {

const std::string kConvert = LSVDAG_CONVERT_EXE;
const std::string kInfo = LSVDAG_INFO_EXE;
const std::string kValidate = LSVDAG_VALIDATE_EXE;
const std::string kDiff = LSVDAG_DIFF_EXE;
const std::string kRender = LSVDAG_RENDER_EXE;
const std::string kSample = LSVDAG_SAMPLE_MESH;

struct Row {
  std::string what;
  std::string exe;
  std::vector<std::string> args;
  int code;
  std::string says;  // a part of stderr ("" for success)
};

class ExitCodes : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = dir_.file("scene.lsvdag");
    ASSERT_EQ(runApp(kConvert, {kSample, scene_, "--levels", "6", "-q"}).exitCode, 0);
    other_ = dir_.file("other.lsvdag");
    ASSERT_EQ(runApp(kConvert, {kSample, other_, "--levels", "7", "-q"}).exitCode, 0);
    damaged_ = dir_.write("damaged.lsvdag", "LSVDAG\r\n\x01\x00 not really");
    text_ = dir_.write("text.lsvdag", "just some text\n");
  }
  void check(const std::vector<Row>& rows) {
    for (const Row& row : rows) {
      SCOPED_TRACE(row.what + ": " + row.exe.substr(row.exe.rfind('/') + 1));
      const AppRun r = runApp(row.exe, row.args);
      EXPECT_EQ(r.exitCode, row.code) << r.err;
      if (!row.says.empty()) {
        EXPECT_NE(r.err.find(row.says), std::string::npos) << r.err;
      }
      if (row.code == 0) {
        EXPECT_TRUE(r.err.empty()) << r.err;
      }
    }
  }
  std::string png() const { return dir_.file("out.png"); }
  TempDir dir_;
  std::string scene_, other_, damaged_, text_;
};

TEST_F(ExitCodes, SuccessIsZero) {
  check({
      {"success", kConvert, {scene_, dir_.file("o.svdag"), "-q"}, 0, ""},
      {"success", kInfo, {scene_}, 0, ""},
      {"success", kValidate, {scene_}, 0, ""},
      {"success (whatever the difference)", kDiff, {scene_, scene_}, 0, ""},
      {"success", kRender, {scene_, "-o", png(), "-q", "--width", "32", "--height", "24"}, 0, ""},
  });
}

TEST_F(ExitCodes, UsageErrorsAreTwo) {
  check({
      {"unknown option", kConvert, {scene_, dir_.file("o.svdag"), "--bogus"}, 2, "--bogus"},
      {"unknown option", kInfo, {scene_, "--bogus"}, 2, "--bogus"},
      {"unknown option", kValidate, {scene_, "--bogus"}, 2, "--bogus"},
      {"unknown option", kDiff, {scene_, scene_, "--bogus"}, 2, "--bogus"},
      {"unknown option", kRender, {scene_, "-o", png(), "--bogus"}, 2, "--bogus"},
      {"missing argument", kConvert, {scene_}, 2, "output is required"},
      {"missing argument", kInfo, {}, 2, "file is required"},
      {"missing argument", kValidate, {}, 2, "file is required"},
      {"missing argument", kDiff, {scene_}, 2, "required"},
      {"missing argument", kRender, {scene_}, 2, "-o"},
  });
}

TEST_F(ExitCodes, AnOptionThatDoesNotFitTheInputIsTwo) {
  const std::string past = "--lod 9 exceeds the 6 levels of " + scene_;
  check({
      {"--lod past the levels", kConvert, {scene_, dir_.file("o.lsvdag"), "--lod", "9"}, 2, past},
      {"--lod past the levels", kConvert, {scene_, dir_.file("o.vdb"), "--lod", "9"}, 2, past},
      {"--lod past the levels",
       kInfo,
       {scene_, "--contains", "1", "1", "1", "--lod", "9"},
       2,
       past},
      {"--lod past the levels", kRender, {scene_, "-o", png(), "--lod", "9"}, 2, past},
      {"an option for another input",
       kConvert,
       {scene_, dir_.file("o.lsvdag"), "--grid", "g"},
       2,
       "--grid"},
  });
  EXPECT_FALSE(fileExists(dir_.file("o.lsvdag")));
  EXPECT_FALSE(fileExists(png()));
}

TEST_F(ExitCodes, StandardStreamsAreRefusedAsUsage) {
  const std::string says = "'-' (standard input or output) is not supported";
  check({
      {"- as input", kConvert, {"-", dir_.file("o.lsvdag")}, 2, says},
      {"- as output", kConvert, {scene_, "-"}, 2, says},
      {"- as --stats-json", kConvert, {scene_, dir_.file("o.svdag"), "--stats-json", "-"}, 2, says},
      {"- as input", kInfo, {"-"}, 2, says},
      {"- as input", kValidate, {"-"}, 2, says},
      {"- as input", kDiff, {scene_, "-"}, 2, says},
      {"- as input", kRender, {"-", "-o", png()}, 2, says},
      {"- as output", kRender, {scene_, "-o", "-"}, 2, says},
  });
}

TEST_F(ExitCodes, RefusingToLoseDataIsTwo) {
  const std::string kept = dir_.write("kept.lsvdag", "keep me");
  const std::string keptPng = dir_.write("kept.png", "keep me too");
  check({
      {"output is the input", kConvert, {scene_, scene_}, 2, "is the input file"},
      {"output exists", kConvert, {scene_, kept}, 2, "Give --force (-f) to overwrite it"},
      {"output exists", kRender, {scene_, "-o", keptPng}, 2, "Give --force (-f) to overwrite it"},
  });
  EXPECT_EQ(readBytes(kept), "keep me");
  EXPECT_EQ(readBytes(keptPng), "keep me too");
  // With --force the picture is replaced.
  check({{"output replaced", kRender, {scene_, "-o", keptPng, "-f", "-q"}, 0, ""}});
  EXPECT_EQ(readBytes(keptPng).substr(1, 3), "PNG");
}

TEST_F(ExitCodes, AnInputThatCannotBeReadIsOne) {
  const std::string missing = dir_.file("missing.lsvdag");
  const std::string o = dir_.file("o.lsvdag");
  check({
      {"missing file", kConvert, {missing, o}, 1, missing + ": cannot open"},
      {"missing file", kInfo, {missing}, 1, missing + ": cannot open"},
      {"missing file", kValidate, {missing}, 1, missing + ": cannot open"},
      {"missing file", kDiff, {missing, scene_}, 1, missing + ": cannot open"},
      {"missing file", kRender, {missing, "-o", png()}, 1, missing + ": cannot open"},
      {"a folder", kConvert, {dir_.path(), o}, 1, "is a directory"},
      {"a folder", kInfo, {dir_.path()}, 1, "is a directory"},
      {"a folder", kValidate, {dir_.path()}, 1, "is a directory"},
      {"a folder", kDiff, {dir_.path(), scene_}, 1, "is a directory"},
      {"a folder", kRender, {dir_.path(), "-o", png()}, 1, "is a directory"},
  });
  EXPECT_FALSE(fileExists(o));
  EXPECT_FALSE(fileExists(png()));
}

TEST_F(ExitCodes, ADamagedOrForeignInputIsOne) {
  const std::string o = dir_.file("o.lsvdag");
  check({
      {"damaged", kConvert, {damaged_, o}, 1, damaged_ + ": "},
      {"damaged", kInfo, {damaged_}, 1, damaged_ + ": "},
      {"damaged", kValidate, {damaged_}, 1, damaged_ + ": "},
      {"damaged", kDiff, {damaged_, scene_}, 1, damaged_ + ": "},
      {"damaged", kRender, {damaged_, "-o", png()}, 1, damaged_ + ": "},
      {"another format", kConvert, {text_, o}, 1, "not an .lsvdag file"},
      {"another format", kInfo, {text_}, 1, "it is text"},
      {"another format", kValidate, {text_}, 1, "it is text"},
      {"another format", kDiff, {text_, scene_}, 1, "it is text"},
      {"another format", kRender, {text_, "-o", png()}, 1, "it is text"},
  });
  EXPECT_FALSE(fileExists(o));
  EXPECT_FALSE(fileExists(png()));
}

TEST_F(ExitCodes, AnOutputThatCannotBeWrittenIsOne) {
  const std::string folder = dir_.file("no/such/folder");
  check({
      {"missing folder", kConvert, {scene_, folder + "/o.lsvdag"}, 1, "does not exist"},
      {"missing folder", kRender, {scene_, "-o", folder + "/o.png"}, 1, folder},
  });
}

TEST_F(ExitCodes, ScenesThatCannotBeComparedAreOne) {
  check({
      {"levels differ", kDiff, {scene_, other_}, 1, "levels"},
      {"levels differ", kRender, {scene_, "-o", png(), "--compare", other_}, 1, "levels"},
  });
}

}  // namespace
}  // namespace lsvdag::testing
