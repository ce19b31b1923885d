#pragma once
// `capsim plot` and `capsim sweep plot` draw with matplotlib: they run `python3 -m capsim.plot`
// (python/capsim/plot.py) with the capsim package built next to this program (build/python) on
// PYTHONPATH, and pass its output on. Its one-line errors (exit 2) become this program's
// InputError; a Python without numpy or matplotlib is an environment error too.
#include <string>
#include <vector>

namespace capsim::app {

// Runs python3 -m capsim.plot ARGS...; prints what it printed. Throws InputError with its message
// if it fails. $CAPSIM_PYTHON names the interpreter (default /usr/bin/python3, else python3 on
// PATH).
void RunPythonPlot(const std::vector<std::string>& args);

}  // namespace capsim::app
