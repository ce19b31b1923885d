// The field calculator: `capsim field | wrench | jacobian | map build | map error`. Thin
// front end over magnetics/: parse and validate every argument here (one-line UsageError naming it,
// exit 2, nothing on stdout), call the library, print JSON with every double at 17 significant
// digits
// (%.17g round-trips binary64 exactly, so a reader recovers the library's values bit for bit).
#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "magnetics/cylinder_field.h"
#include "magnetics/cylinder_magnet.h"
#include "magnetics/dipole_field.h"
#include "magnetics/field_map.h"
#include "magnetics/field_map_error.h"
#include "magnetics/field_map_io.h"
#include "magnetics/wrench.h"
#include "app/command_registry.h"

namespace capsim::app {
namespace {

namespace mag = capsim::magnetics;

// ---- parsing ---------------------------------------------------------------------------------

std::string Quoted(const std::string& s) { return "\"" + s + "\""; }

bool ParseFiniteDouble(const std::string& text, double* value) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  // from_chars rejects a leading '+', which users reasonably type
  if (begin != end && *begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, *value);
  return begin != end && result.ec == std::errc() && result.ptr == end && std::isfinite(*value);
}

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    std::string part =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    // tolerate spaces around the numbers ("0, 0, 0.1")
    const std::size_t a = part.find_first_not_of(' ');
    const std::size_t b = part.find_last_not_of(' ');
    parts.push_back(a == std::string::npos ? std::string() : part.substr(a, b - a + 1));
    if (comma == std::string::npos) return parts;
    start = comma + 1;
  }
}

// "X,Y,Z" -> three finite numbers, or UsageError naming `option` and `what` the numbers mean.
Eigen::Vector3d ParseTriple(const std::string& option, const std::string& text, const char* what) {
  const std::vector<std::string> parts = SplitCommas(text);
  Eigen::Vector3d v;
  bool ok = parts.size() == 3;
  for (int k = 0; ok && k < 3; ++k) ok = ParseFiniteDouble(parts[k], &v[k]);
  if (!ok) {
    throw UsageError(option + ": expected " + what + ", got " + Quoted(text));
  }
  return v;
}

double ParsePositive(const std::string& option, const std::string& text, const char* unit) {
  double v = 0;
  if (!ParseFiniteDouble(text, &v) || !(v > 0)) {
    throw UsageError(option + ": expected a finite number > 0 (" + unit + "), got " + Quoted(text));
  }
  return v;
}

double ParseNonNegative(const std::string& option, const std::string& text, const char* unit) {
  double v = 0;
  if (!ParseFiniteDouble(text, &v) || !(v >= 0)) {
    throw UsageError(option + ": expected a finite number >= 0 (" + unit + "), got " +
                     Quoted(text));
  }
  return v;
}

int ParseCount(const std::string& option, const std::string& text, int lo, int hi) {
  int v = 0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, v);
  if (text.empty() || result.ec != std::errc() || result.ptr != end || v < lo || v > hi) {
    throw UsageError(option + ": expected an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "], got " + Quoted(text));
  }
  return v;
}

// A magnetization direction: finite and non-zero, returned normalized.
Eigen::Vector3d ParseDirection(const std::string& option, const std::string& text) {
  const Eigen::Vector3d v =
      ParseTriple(option, text, "a direction X,Y,Z (three finite numbers, not all zero)");
  const double n = v.norm();
  if (!(n > 0) || !std::isfinite(n)) {
    throw UsageError(option + ": expected a non-zero direction X,Y,Z, got " + Quoted(text));
  }
  return v / n;
}

// "R,L,Br" for --epm / --capsule.
mag::CylinderMagnet ParseMagnetTriple(const std::string& option, const std::string& text) {
  const char* what = "R,L,Br (radius > 0 in m, length > 0 in m, remanence != 0 in T)";
  const Eigen::Vector3d v = ParseTriple(option, text, what);
  if (!(v[0] > 0) || !(v[1] > 0) || v[2] == 0) {
    throw UsageError(option + ": expected " + what + ", got " + Quoted(text));
  }
  return {v[0], v[1], v[2]};
}

// --magnet epm|capsule, or all three of --radius --length --remanence; default the paper's EPM.
struct MagnetOptions {
  std::string magnet;
  std::string radius, length, remanence;
  CLI::Option* magnet_opt = nullptr;
  CLI::Option* radius_opt = nullptr;
  CLI::Option* length_opt = nullptr;
  CLI::Option* remanence_opt = nullptr;

  void Add(CLI::App* cmd) {
    magnet_opt = cmd->add_option("--magnet", magnet, "epm | capsule: one of the paper's magnets");
    radius_opt = cmd->add_option("--radius", radius, "cylinder radius R, m");
    length_opt = cmd->add_option("--length", length, "cylinder length L, m");
    remanence_opt = cmd->add_option("--remanence", remanence, "remanence Br, T");
  }
  bool AnyGiven() const {
    return magnet_opt->count() + radius_opt->count() + length_opt->count() +
               remanence_opt->count() >
           0;
  }
  mag::CylinderMagnet Resolve() const {
    const bool custom = radius_opt->count() + length_opt->count() + remanence_opt->count() > 0;
    if (magnet_opt->count() > 0) {
      if (custom) {
        throw UsageError(
            "--magnet: expected either --magnet or --radius/--length/--remanence, "
            "not both");
      }
      if (magnet == "epm") return mag::kPaperEpm;
      if (magnet == "capsule") return mag::kPaperCapsule;
      throw UsageError("--magnet: expected epm or capsule, got " + Quoted(magnet));
    }
    if (!custom) return mag::kPaperEpm;
    if (radius_opt->count() == 0)
      throw UsageError(
          "--radius: missing; --length and --remanence "
          "need --radius too");
    if (length_opt->count() == 0)
      throw UsageError(
          "--length: missing; --radius and --remanence "
          "need --length too");
    if (remanence_opt->count() == 0) {
      throw UsageError("--remanence: missing; --radius and --length need --remanence too");
    }
    mag::CylinderMagnet m;
    m.radius = ParsePositive("--radius", radius, "m");
    m.length = ParsePositive("--length", length, "m");
    double br = 0;
    if (!ParseFiniteDouble(remanence, &br) || br == 0) {
      throw UsageError("--remanence: expected a finite non-zero number (T), got " +
                       Quoted(remanence));
    }
    m.remanence = br;
    return m;
  }
};

// ---- output ----------------------------------------------------------------------------------

std::string Num(double v) {
  if (!std::isfinite(v)) throw RunFailure("internal error: non-finite result");
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

template <typename Vec>
std::string Array(const Vec& v) {
  std::string s = "[";
  for (int k = 0; k < static_cast<int>(v.size()); ++k) s += (k ? ", " : "") + Num(v[k]);
  return s + "]";
}

std::string JsonString(const std::string& text) {
  std::string s = "\"";
  for (unsigned char c : text) {
    if (c == '"' || c == '\\') {
      s += '\\';
      s += static_cast<char>(c);
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      s += buf;
    } else {
      s += static_cast<char>(c);
    }
  }
  return s + "\"";
}

void Print(const std::string& json) {
  std::fputs(json.c_str(), stdout);
  std::fputs("\n", stdout);
}

// ---- capsim field ----------------------------------------------------------------------------

struct FieldArgs {
  std::string model = "exact";
  MagnetOptions magnet;
  std::string map_file;
  std::string at;
  CLI::Option* map_opt = nullptr;
};

void RunField(const FieldArgs& args) {
  const Eigen::Vector3d p_EoQ_E =
      ParseTriple("--at", args.at, "a point X,Y,Z in the magnet frame (three finite numbers, m)");
  Eigen::Vector3d B_Q_E;
  if (args.model == "map") {
    if (args.map_opt->count() == 0) throw UsageError("--map: required with --model map");
    if (args.magnet.AnyGiven()) {
      throw UsageError("--magnet: not used with --model map (the map file names its magnet)");
    }
    mag::FieldMap map;
    const mag::FieldMapIoResult io = mag::LoadFieldMap(args.map_file, &map);
    if (!io.ok()) throw UsageError("--map: " + io.message);
    const mag::FieldMapStatus status = map.Lookup(p_EoQ_E, &B_Q_E);
    if (status != mag::FieldMapStatus::kOk) {
      throw UsageError("--at: " + std::string(mag::FieldMapStatusName(status)) +
                       "; expected rho <= " + Num(map.rho_max()) +
                       " m and |z| <= " + Num(map.z_max()) + " m, away from the side wall");
    }
  } else {
    if (args.map_opt->count() > 0) {
      throw UsageError("--map: only used with --model map, got --model " + args.model);
    }
    const mag::CylinderMagnet magnet = args.magnet.Resolve();
    if (args.model == "exact") {
      if (!mag::IsFieldDefined(magnet, p_EoQ_E)) {
        throw UsageError(
            "--at: on the magnet's edge ring (rho = R, |z| = L/2), where the field is "
            "undefined; expected a point off it");
      }
      B_Q_E = mag::CalcCylinderField(magnet, p_EoQ_E);
    } else if (args.model == "dipole") {
      if (p_EoQ_E.isZero(0)) {
        throw UsageError(
            "--at: at the dipole itself (0,0,0), where its field is undefined; "
            "expected a non-zero point");
      }
      const Eigen::Vector3d m_E(0, 0, mag::DipoleMomentMagnitude(magnet));
      B_Q_E = mag::CalcDipoleField(m_E, p_EoQ_E);
    } else {
      throw UsageError("--model: expected exact, dipole or map, got " + Quoted(args.model));
    }
  }
  Print("{\"B\": " + Array(B_Q_E) + "}");
}

// ---- capsim wrench / jacobian ----------------------------------------------------------------

struct WrenchArgs {
  std::string model;
  std::string p, ma, mc;
  std::string epm, capsule;
  std::string exact_grid;
  CLI::Option* epm_opt = nullptr;
  CLI::Option* capsule_opt = nullptr;
  CLI::Option* grid_opt = nullptr;
};

struct WrenchInput {
  mag::WrenchModel model;
  mag::MagnetPair magnets;
  Eigen::Vector3d p, ma_hat, mc_hat;
};

WrenchInput ParseWrenchInput(const WrenchArgs& args) {
  WrenchInput in;
  if (!mag::ParseWrenchModel(args.model.c_str(), &in.model)) {
    throw UsageError("--model: expected dipole, exact-point or exact, got " + Quoted(args.model));
  }
  in.p =
      ParseTriple("--p", args.p, "p = p_c - p_a as X,Y,Z (three finite numbers, m, world frame)");
  in.ma_hat = ParseDirection("--ma", args.ma);
  in.mc_hat = ParseDirection("--mc", args.mc);
  if (args.epm_opt->count() > 0) in.magnets.epm = ParseMagnetTriple("--epm", args.epm);
  if (args.capsule_opt->count() > 0) {
    in.magnets.capsule = ParseMagnetTriple("--capsule", args.capsule);
  }
  if (args.grid_opt != nullptr && args.grid_opt->count() > 0) {
    const std::vector<std::string> parts = SplitCommas(args.exact_grid);
    if (parts.size() != 2) {
      throw UsageError("--exact-grid: expected AXIAL,AZIMUTHAL node counts, got " +
                       Quoted(args.exact_grid));
    }
    in.magnets.exact_axial_nodes = ParseCount("--exact-grid", parts[0], 1, 64);
    in.magnets.exact_azimuthal_nodes = ParseCount("--exact-grid", parts[1], 1, 1024);
  }
  if (in.p.isZero(0)) {
    throw UsageError("--p: coincident magnet centres (p = 0); expected a non-zero separation");
  }
  if (in.model != mag::WrenchModel::kDipole) {
    // the exact EPM field at the capsule centre, in the EPM's own (rho, z)
    const double z = in.p.dot(in.ma_hat);
    const double rho = (in.p - z * in.ma_hat).norm();
    if (!mag::IsFieldDefined(in.magnets.epm, Eigen::Vector3d(rho, 0, z))) {
      throw UsageError(
          "--p: the capsule magnet centre lies on the EPM's edge ring (rho = R, "
          "|z| = L/2), where its field is undefined; expected a point off it");
    }
  }
  const char* reason = mag::ValidateWrenchInput(in.magnets, in.p, in.ma_hat, in.mc_hat);
  if (reason != nullptr && reason[0] != '\0') throw UsageError(std::string("--") + reason);
  return in;
}

void RunWrench(const WrenchArgs& args) {
  const WrenchInput in = ParseWrenchInput(args);
  const mag::Wrench w = mag::CalcWrench(in.model, in.magnets, in.p, in.ma_hat, in.mc_hat);
  Print("{\"force\": " + Array(w.force) + ", \"torque\": " + Array(w.torque) + "}");
}

void RunJacobian(const WrenchArgs& args) {
  if (args.model == "exact") {
    throw UsageError(
        "--model: expected dipole or exact-point (the finite-finite exact model has "
        "no Jacobian), got \"exact\"");
  }
  const WrenchInput in = ParseWrenchInput(args);
  mag::Wrench w;
  mag::WrenchJacobian J_F;
  if (!mag::CalcWrenchAndJacobian(in.model, in.magnets, in.p, in.ma_hat, in.mc_hat, &w, &J_F)) {
    throw RunFailure("jacobian: the library could not evaluate J_F for model " + args.model);
  }
  std::string s = "{\"JF\": [";
  for (int r = 0; r < 6; ++r) {
    s += (r ? ", " : "") + Array(Eigen::Matrix<double, 9, 1>(J_F.row(r).transpose()));
  }
  Print(s + "]}");
}

// ---- capsim map build ------------------------------------------------------------------------

struct MapBuildArgs {
  MagnetOptions magnet;
  std::string rho_max, z_max, step, out;
  std::string error_samples = "5";
  std::string error_clearance;
  CLI::Option* clearance_opt = nullptr;
};

std::string ErrorJson(const mag::FieldMapErrorReport& r) {
  return "{\"clearance\": " + Num(r.clearance) + ", \"samples\": " + std::to_string(r.samples) +
         ", \"max_relative\": " + Num(r.max_relative_error) +
         ", \"rms_relative\": " + Num(r.rms_relative_error) + ", \"worst_at_rho_z\": [" +
         Num(r.worst_rho) + ", " + Num(r.worst_z) + "]}";
}

void RunMapBuild(const MapBuildArgs& args) {
  const mag::CylinderMagnet magnet = args.magnet.Resolve();
  mag::FieldMapGridSpec grid;
  grid.rho_max = ParsePositive("--rho-max", args.rho_max, "m");
  grid.z_max = ParsePositive("--z-max", args.z_max, "m");
  grid.step = ParsePositive("--step", args.step, "m");
  if (args.out.empty()) throw UsageError("--out: expected a file name, got \"\"");
  const int samples = ParseCount("--error-samples", args.error_samples, 1, 64);
  const double clearance = args.clearance_opt->count() > 0
                               ? ParseNonNegative("--error-clearance", args.error_clearance, "m")
                               : 2 * grid.step;
  const std::string spec_error = mag::ValidateFieldMapSpec(magnet, grid);
  if (!spec_error.empty()) throw UsageError("--" + spec_error);

  mag::FieldMap map;
  std::string error;
  if (!mag::BuildFieldMap(magnet, grid, &map, &error)) throw RunFailure("map build: " + error);
  mag::FieldMapErrorOptions all{samples, 0.0};
  mag::FieldMapErrorOptions clear{samples, clearance};
  const mag::FieldMapErrorReport report_all = mag::MeasureFieldMapError(map, all);
  const mag::FieldMapErrorReport report_clear = mag::MeasureFieldMapError(map, clear);
  const mag::FieldMapIoResult io = mag::SaveFieldMap(map, args.out);
  if (!io.ok()) throw UsageError("--out: " + io.message);

  int valid = 0;
  for (int j = 0; j + 1 < map.n_z(); ++j) {
    for (int i = 0; i + 1 < map.n_rho(); ++i) valid += map.IsCellValid(i, j) ? 1 : 0;
  }
  const int cells = (map.n_rho() - 1) * (map.n_z() - 1);
  std::string s = "{\"file\": " + JsonString(args.out);
  s += ", \"format\": " + JsonString(std::string(mag::kFieldMapFormatName) + " " +
                                     std::to_string(mag::kFieldMapFormatVersion));
  s += ", \"magnet\": {\"radius\": " + Num(magnet.radius) + ", \"length\": " + Num(magnet.length) +
       ", \"remanence\": " + Num(magnet.remanence) + "}";
  s += ", \"grid\": {\"step\": " + Num(map.step()) + ", \"n_rho\": " + std::to_string(map.n_rho()) +
       ", \"n_z\": " + std::to_string(map.n_z()) + ", \"rho_max\": " + Num(map.rho_max()) +
       ", \"z_max\": " + Num(map.z_max()) + ", \"valid_cells\": " + std::to_string(valid) +
       ", \"excluded_cells\": " + std::to_string(cells - valid) + "}";
  s += ", \"data_bytes\": " + std::to_string(map.data().size() * sizeof(double));
  s += ", \"interpolation_error\": {\"samples_per_cell_axis\": " + std::to_string(samples) +
       ", \"all_valid_cells\": " + ErrorJson(report_all) +
       ", \"clear_of_side_wall\": " + ErrorJson(report_clear) + "}}";
  Print(s);
}

// ---- capsim map error ------------------------------------------------------------------------

// The interpolation error as a function of step: builds a map per step in memory and measures it.
struct MapErrorArgs {
  MagnetOptions magnet;
  std::string rho_max, z_max, steps;
  std::string samples = "3";
  std::string clearance = "0";
};

void RunMapError(const MapErrorArgs& args) {
  const mag::CylinderMagnet magnet = args.magnet.Resolve();
  mag::FieldMapGridSpec grid;
  grid.rho_max = ParsePositive("--rho-max", args.rho_max, "m");
  grid.z_max = ParsePositive("--z-max", args.z_max, "m");
  std::vector<double> steps;
  for (const std::string& part : SplitCommas(args.steps)) {
    steps.push_back(ParsePositive("--steps", part, "m, comma-separated"));
  }
  for (double step : steps) {
    grid.step = step;
    const std::string spec_error = mag::ValidateFieldMapSpec(magnet, grid);
    if (!spec_error.empty()) throw UsageError("--steps: " + spec_error);
  }
  const int samples = ParseCount("--samples", args.samples, 1, 64);
  const double clearance = ParseNonNegative("--clearance", args.clearance, "m");
  const std::vector<mag::FieldMapErrorReport> reports =
      mag::MeasureFieldMapErrorVsStep(magnet, grid, steps, {samples, clearance});
  if (reports.size() != steps.size()) throw RunFailure("map error: out of memory");
  std::string s = "{\"magnet\": {\"radius\": " + Num(magnet.radius) +
                  ", \"length\": " + Num(magnet.length) +
                  ", \"remanence\": " + Num(magnet.remanence) +
                  "}, \"rho_max\": " + Num(grid.rho_max) + ", \"z_max\": " + Num(grid.z_max) +
                  ", \"samples_per_cell_axis\": " + std::to_string(samples) + ", \"by_step\": [";
  for (std::size_t k = 0; k < reports.size(); ++k) {
    s += (k ? ", " : "") + std::string("{\"step\": ") + Num(reports[k].step) +
         ", \"error\": " + ErrorJson(reports[k]) + "}";
  }
  Print(s + "]}");
}

// ---- registration ----------------------------------------------------------------------------

void AddWrenchOptions(CLI::App* cmd, const std::shared_ptr<WrenchArgs>& args) {
  cmd->add_option("--p", args->p, "p = p_c - p_a, EPM centre to capsule magnet centre, m (world)")
      ->required();
  cmd->add_option("--ma", args->ma, "EPM magnetization direction (normalized)")->required();
  cmd->add_option("--mc", args->mc, "capsule magnetization direction (normalized)")->required();
  args->epm_opt = cmd->add_option("--epm", args->epm, "EPM R,L,Br (m, m, T); default the paper's");
  args->capsule_opt =
      cmd->add_option("--capsule", args->capsule, "capsule magnet R,L,Br; default the paper's");
}

const CommandRegistration kRegisterFieldCommands([](CLI::App& app) {
  {
    auto args = std::make_shared<FieldArgs>();
    CLI::App* cmd =
        app.add_subcommand("field", "flux density B of a cylinder magnet, magnet frame");
    cmd->add_option("--model", args->model, "exact | dipole | map (default exact)");
    args->magnet.Add(cmd);
    args->map_opt = cmd->add_option("--map", args->map_file, "field-map file (--model map)");
    cmd->add_option("--at", args->at, "point X,Y,Z in the magnet frame, m")->required();
    cmd->callback([args] { RunField(*args); });
  }
  {
    auto args = std::make_shared<WrenchArgs>();
    args->model = "exact";
    CLI::App* cmd = app.add_subcommand("wrench", "force and torque of the EPM on the capsule");
    cmd->add_option("--model", args->model, "dipole | exact-point | exact (default exact)");
    AddWrenchOptions(cmd, args);
    args->grid_opt =
        cmd->add_option("--exact-grid", args->exact_grid,
                        "AXIAL,AZIMUTHAL Gauss nodes of the exact model (default 3,8)");
    cmd->callback([args] { RunWrench(*args); });
  }
  {
    auto args = std::make_shared<WrenchArgs>();
    args->model = "exact-point";
    CLI::App* cmd = app.add_subcommand("jacobian", "J_F = d[f; tau]/d[p, ma, mc] (6 x 9)");
    cmd->add_option("--model", args->model, "dipole | exact-point (default exact-point)");
    AddWrenchOptions(cmd, args);
    cmd->callback([args] { RunJacobian(*args); });
  }
  {
    auto args = std::make_shared<MapBuildArgs>();
    CLI::App* map = app.add_subcommand("map", "axisymmetric field maps");
    map->require_subcommand(1);
    CLI::App* cmd = map->add_subcommand("build", "sample a cylinder's field on a (rho, z) grid");
    args->magnet.Add(cmd);
    cmd->add_option("--rho-max", args->rho_max, "grid extent along rho, m")->required();
    cmd->add_option("--z-max", args->z_max, "grid extent along z, m")->required();
    cmd->add_option("--step", args->step, "grid step, m")->required();
    cmd->add_option("--out", args->out, "output file (written to FILE.tmp, then renamed)")
        ->required();
    cmd->add_option("--error-samples", args->error_samples,
                    "samples per cell axis for the error report (default 5)");
    args->clearance_opt = cmd->add_option("--error-clearance", args->error_clearance,
                                          "distance from the side wall for the second error "
                                          "figure, m (default 2 steps)");
    cmd->callback([args] { RunMapBuild(*args); });

    auto err = std::make_shared<MapErrorArgs>();
    CLI::App* ecmd = map->add_subcommand("error",
                                         "interpolation error against the exact model, "
                                         "as a function of step");
    err->magnet.Add(ecmd);
    ecmd->add_option("--rho-max", err->rho_max, "grid extent along rho, m")->required();
    ecmd->add_option("--z-max", err->z_max, "grid extent along z, m")->required();
    ecmd->add_option("--steps", err->steps, "grid steps to compare, m, comma-separated")
        ->required();
    ecmd->add_option("--samples", err->samples, "samples per cell axis (default 3)");
    ecmd->add_option("--clearance", err->clearance,
                     "skip samples closer than this to the side wall, m (default 0)");
    ecmd->callback([err] { RunMapError(*err); });
  }
});

}  // namespace
}  // namespace capsim::app
