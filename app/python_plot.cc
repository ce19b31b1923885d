// capsim plot through matplotlib (see python_plot.h).
#include "app/python_plot.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "common/input_error.h"
#include "common/last_line.h"
#include "render/render_error.h"
#include "render/subprocess.h"

namespace capsim::app {
namespace fs = std::filesystem;

void RunPythonPlot(const std::vector<std::string>& args) {
  const fs::path package = fs::read_symlink("/proc/self/exe").parent_path() / "python";
  if (!fs::is_regular_file(package / "capsim" / "plot.py"))
    throw InputError("plot: " + (package / "capsim").string() +
                     ": the capsim Python package is not built next to this program (scripts/build full)");
  std::string python = "python3";
  if (const char* p = std::getenv("CAPSIM_PYTHON"); p && *p) python = p;
  else if (::access("/usr/bin/python3", X_OK) == 0) python = "/usr/bin/python3";
  const char* old = std::getenv("PYTHONPATH");
  const std::string path = package.string() + (old && *old ? ":" + std::string(old) : std::string());
  ::setenv("PYTHONPATH", path.c_str(), 1);
  std::vector<std::string> argv = {python, "-m", "capsim.plot"};
  argv.insert(argv.end(), args.begin(), args.end());
  int code = 0;
  std::string out, err;
  try {
    render::Subprocess child(argv, false);
    code = child.Wait();
    out = child.out();
    err = child.err();
  } catch (const render::RenderError& e) {
    throw InputError(std::string("plot: ") + e.what());
  }
  std::fputs(out.c_str(), stdout);
  if (code == 0) return;
  std::string message = LastLine(err);
  const std::string prefix = "capsim.plot: ";
  if (message.compare(0, prefix.size(), prefix) == 0) message = message.substr(prefix.size());
  throw InputError("plot: " + (message.empty() ? python + " -m capsim.plot exited " + std::to_string(code) : message));
}

}  // namespace capsim::app
