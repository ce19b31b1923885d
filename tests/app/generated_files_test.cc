// Files committed as a script's output are that script's output: re-running the script into a
// temporary folder gives them byte for byte (edit the script, not its outputs).
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/app/cli_runner.h"

namespace capsim::cli_test {
namespace {

namespace fs = std::filesystem;

// Runs `python3 SCRIPT OUT_DIR` and compares each of `files` in OUT_DIR (empty: every file the
// script wrote) with the committed one.
void ExpectScriptReproduces(const std::string& script, const std::string& committed_dir,
                            std::vector<std::string> files) {
  const fs::path out = TempPath(fs::path(script).stem().string());
  fs::remove_all(out);
  const std::string cmd = "python3 '" + SourcePath(script) + "' '" + out.string() + "' > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  if (files.empty()) {
    for (const auto& e : fs::recursive_directory_iterator(out))
      if (e.is_regular_file()) files.push_back(fs::relative(e.path(), out).string());
  }
  ASSERT_FALSE(files.empty()) << script << " wrote nothing";
  for (const std::string& f : files) {
    const std::string committed = SourcePath(committed_dir + "/" + f);
    EXPECT_TRUE(ReadAll((out / f).string()) == ReadAll(committed))
        << committed << " is not what " << script << " writes: run it and commit its output";
  }
  fs::remove_all(out);
}

TEST(GeneratedFiles, TheColonPhantomIsMakeColonsOutput) {
  ExpectScriptReproduces("scripts/make_colon.py", "scenes/colon", {"lumen.obj", "path.csv"});
}

TEST(GeneratedFiles, TheArmsMeshesAreMakeMeshesOutput) {
  ExpectScriptReproduces("scripts/make_meshes.py", "urdf/meshes", {});
}

}  // namespace
}  // namespace capsim::cli_test
