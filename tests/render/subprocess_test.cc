#include "render/subprocess.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "render/render_error.h"

namespace capsim::render {
namespace {

using ::testing::HasSubstr;

TEST(Subprocess, FindsProgramsInPath) {
  EXPECT_FALSE(FindExecutable("sh").empty());
  EXPECT_EQ(FindExecutable("capsim-no-such-program-xyz"), "");
  EXPECT_EQ(FindExecutable("/nonexistent/ffmpeg"), "");
  EXPECT_EQ(FindExecutable(""), "");
}

// Arguments reach the program verbatim: spaces, quotes and $ are not interpreted by any shell.
TEST(Subprocess, PassesArgumentsWithoutAShell) {
  std::string out;
  std::string err;
  EXPECT_EQ(RunProcess({"printf", "%s|", "a b", "'q'", "$HOME", ";ls"}, &out, &err), 0);
  EXPECT_EQ(out, "a b|'q'|$HOME|;ls|");
}

TEST(Subprocess, ReportsExitCodeAndStderr) {
  std::string err;
  EXPECT_NE(RunProcess({"ls", "/nonexistent/capsim"}, nullptr, &err), 0);
  EXPECT_THAT(err, HasSubstr("nonexistent"));
}

// More data than a pipe buffer holds, echoed back: Write drains stdout while writing, no deadlock.
TEST(Subprocess, PipesLargeInputThroughCat) {
  Subprocess cat({"cat"}, true);
  std::vector<std::uint8_t> data(1 << 20);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 31);
  ASSERT_TRUE(cat.Write(data.data(), data.size()));
  EXPECT_EQ(cat.Wait(), 0);
  ASSERT_EQ(cat.out().size(), data.size());
  EXPECT_TRUE(std::equal(data.begin(), data.end(), cat.out().begin(),
                         [](std::uint8_t a, char b) { return a == static_cast<std::uint8_t>(b); }));
}

// A child that exits without reading makes Write return false instead of SIGPIPE killing us.
TEST(Subprocess, WriteToExitedChildFailsWithoutSignal) {
  Subprocess child({"true"}, true);
  std::vector<std::uint8_t> data(1 << 20, 7);
  bool ok = true;
  for (int i = 0; i < 8 && ok; ++i) ok = child.Write(data.data(), data.size());
  EXPECT_FALSE(ok);
  EXPECT_EQ(child.Wait(), 0);
}

TEST(Subprocess, MissingProgramThrowsNamingIt) {
  EXPECT_THAT([] { Subprocess p({"capsim-no-such-program-xyz"}, false); },
              ::testing::ThrowsMessage<RenderError>(
                  HasSubstr("capsim-no-such-program-xyz: program not found")));
}

}  // namespace
}  // namespace capsim::render
