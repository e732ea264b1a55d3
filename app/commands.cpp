#include "commands.h"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "cubist/energy.h"
#include "cubist/error.h"
#include "cubist/mesh_io.h"
#include "cubist/sample_meshes.h"
#include "cubist/style.h"
#include "cubist/stylizer.h"
#include "cubist/subdivide.h"
#include "material_files.h"
#include "io/ply_io.h"
#include "io/surface_stash.h"
#include "png_writer.h"
#include "progress.h"
#include "render_command.h"
#include "report.h"
#include "stylize_inputs.h"
#include "util/timer.h"
#include "geometry/vertex_geometry.h"

namespace cubist::cli {

namespace {

// The name that sends --stats or --log to stdout instead of a file.
const std::string standard_output = "-";

// A report written atomically into its file, or to stdout.
void write_report(const std::string& path, const std::string& text) {
  if (path == standard_output) {
    std::fputs(text.c_str(), stdout);
    std::fflush(stdout);
  } else {
    write_file_atomically(path, text);
  }
}

// An output format cubist writes, known from the extension before any work.
void check_output_format(const std::string& path) {
  try {
    format_from_extension(path);
  } catch (const InputError& error) {
    throw UsageError(error.what());
  }
}

// Every output goes into an existing folder this process may write and is not itself a folder;
// no two outputs are the same file (a .gltf's buffer files included), and none is an input (a
// glTF's buffers and the control files included): checked before the work, so that a run writes
// all or nothing and never over what it reads.
void check_outputs(const std::vector<std::string>& inputs,
                   const std::vector<std::pair<std::string, std::string>>& outputs) {
  std::vector<std::pair<std::filesystem::path, std::string>> seen;  // the file, what it is to this run
  std::error_code ec;
  for (const std::string& input : inputs)
    if (!input.empty() && input != standard_output)
      seen.emplace_back(std::filesystem::weakly_canonical(input, ec), "an input");
  for (const auto& [option, output] : outputs) {
    if (output.empty() || output == standard_output) continue;
    for (const std::string& path : option == "-o" ? files_written(output) : std::vector<std::string>{output}) {
      const std::string what = option + " " + output + (path == output ? "" : " (its buffer " + path + ")");
      const std::filesystem::path folder = std::filesystem::path(path).parent_path().empty()
                                               ? std::filesystem::path(".")
                                               : std::filesystem::path(path).parent_path();
      if (!std::filesystem::is_directory(folder, ec))
        throw InputError(what + ": the folder " + folder.string() + " does not exist");
      if (access(folder.c_str(), W_OK) != 0)
        throw InputError(what + ": the folder " + folder.string() + " is not writable");
      if (std::filesystem::is_directory(path, ec)) throw InputError(what + ": is a folder, not a file");
      const std::filesystem::path canonical = std::filesystem::weakly_canonical(path, ec);
      const auto same = std::find_if(seen.begin(), seen.end(), [&](const auto& s) { return s.first == canonical; });
      if (same != seen.end())
        throw InputError(what + ": the same file as " + same->second + " of this run");
      seen.emplace_back(canonical, "another output");
    }
  }
}

// The files `cubist stylize` reads besides the mesh.
std::vector<std::string> control_files(const StylizeArgs& args) {
  std::vector<std::string> files = {args.lambda_file, args.pin_file, args.orientation_file};
  if (!is_named_style(args.style)) files.push_back(args.style);
  return files;
}

std::vector<std::pair<std::string, std::string>> stylize_outputs(const StylizeArgs& args) {
  return {{"-o", args.output}, {"--stats", args.stats}, {"--log", args.log}, {"--render", args.render}};
}

// One line naming what of `input` did not reach `output`.
void warn_of_losses(const std::vector<std::string>& lost, const std::string& input,
                    const std::string& output) {
  if (lost.empty()) return;
  std::string names;
  for (const std::string& name : lost) names += (names.empty() ? "" : "; ") + name;
  std::fprintf(stderr, "cubist: warning: %s: not carried over from %s: %s\n", output.c_str(), input.c_str(),
               names.c_str());
}
}  // namespace

int apply_threads(int threads) {
  // More threads than a few per core only wait on each other; far more exhaust the runtime
  // (--threads 100000 crashed in libgomp).
  const int most = 4 * std::max(1, omp_get_num_procs());
  if (threads > most)
    throw UsageError("--threads " + std::to_string(threads) + ": at most " + std::to_string(most) +
                     " (four per core)");
  if (threads > 0) omp_set_num_threads(threads);
  return omp_get_max_threads();
}

// Every output named is writable and of a known kind before anything is computed.
void check_stylize_outputs(const StylizeArgs& args) {
  check_output_format(args.output);
  if (args.stats == standard_output && args.log == standard_output)
    throw UsageError("--stats - and --log -: only one of them can go to stdout");
  std::vector<std::string> inputs = control_files(args);
  inputs.push_back(args.input);
  check_outputs(inputs, stylize_outputs(args));
  if (!args.render.empty()) {
    require_png_path(args.render, "--render writes a .png file");
    check_view_args(args.render_look);
  }
}

// The result in the input's own file kind or another, with a note for what does not carry over.
void write_result(const StylizeArgs& args, const MeshFile& mesh, const Vertices& U) {
  write_mesh(args.output, mesh, U);
  if (mesh.ply && format_from_extension(args.output) == MeshFormat::ply && !args.quiet)
    if (const std::vector<std::string> widened = ply_widened_properties(*mesh.ply); !widened.empty()) {
      std::string names;
      for (const std::string& name : widened) names += (names.empty() ? "" : ", ") + name;
      std::fprintf(stderr, "cubist: note: %s: %s are integers in %s; written as double\n",
                   args.output.c_str(), names.c_str(), args.input.c_str());
    }
  const std::vector<std::string> material_notes = carry_material_libraries(mesh, args.output);
  if (!args.quiet)
    for (const std::string& note : material_notes) std::fprintf(stderr, "cubist: note: %s\n", note.c_str());
  if (!args.quiet)
    warn_of_losses(lost_in_conversion(mesh, format_from_extension(args.output)), args.input, args.output);
}

int run_stylize(const StylizeArgs& args) {
  check_stylize_outputs(args);
  RunReport report;
  report.threads = apply_threads(args.threads);
  report.input = args.input;
  report.output = args.output;
  report.options = stylize_options(args);
  report.controls = {{"style", args.style},
                     {"lambda_file", args.lambda_file},
                     {"lambda_colour", args.lambda_colour},
                     {"lambda_attribute", args.lambda_attribute},
                     {"lambda_regions", args.lambda_regions},
                     {"orientation", args.orientation},
                     {"orientation_axis", args.orientation_axis},
                     {"orientation_file", args.orientation_file},
                     {"orientation_regions", args.orientation_regions},
                     {"axis_weights", args.axis_weights},
                     {"pin_file", args.pin_file}};

  auto start = Clock::now();
  MeshFile mesh = read_mesh(args.input, {.gltf_mesh = args.gltf_mesh});
  std::vector<std::string> inputs = control_files(args);
  for (const std::string& file : files_read(mesh)) inputs.push_back(file);
  check_outputs(inputs, stylize_outputs(args));  // now with the glTF's buffers
  report.seconds.read = seconds_since(start);
  report.vertices = static_cast<int>(mesh.V.rows());
  report.faces = static_cast<int>(mesh.F.rows());
  report.polygons = mesh.polygon_count();

  start = Clock::now();
  PreparedMesh prepared = prepare_input(args, mesh);
  const BackendChoice backend = choose_backend(args.backend, prepared.solved().V.rows());
  report.backend = backend.name;
  const StylizeControls controls = read_controls(args, mesh, report.options);
  MeshStylizer stylizer = input_stylizer(args, std::move(prepared), report.options, controls, backend.factory);
  report.input_summary = stylizer.summary();
  if (!args.gltf_mesh.empty() && mesh.format != MeshFormat::gltf && mesh.format != MeshFormat::glb)
    report.input_summary.warnings.push_back("--mesh " + args.gltf_mesh + " is ignored: only a glTF file has meshes by name");
  report.weld_fraction = args.no_weld ? -1.0 : args.weld_tolerance;
  report.user_pins = static_cast<int>(controls.pins.size());
  report.seconds.setup = seconds_since(start);
  // The solver has the triangles now: the file's are made again for the writing and the final
  // measures, rather than kept through the iterations, and its positions and polygons are held
  // in less room where they can be given back exactly (an STL soup: floats, and no corner list).
  mesh.F = Faces();
  SurfaceStash stash = stash_surface(mesh);

  start = Clock::now();
  Progress progress(!args.quiet && isatty(fileno(stdout)), report.options);
  while (!stylizer.finished()) progress.show(stylizer.step(), stylizer.solver().elapsed_s());
  progress.clear();
  report.seconds.iterate = seconds_since(start);
  const Stylizer& solver = stylizer.solver();
  report.converged = solver.converged();
  report.stop_reason = to_string(solver.stop_reason());
  report.iterations = solver.iterations();
  report.final_reldV = solver.iterations() > 0 ? solver.history().back().reldV : 0.0;

  start = Clock::now();
  // Nothing steps again: the factorisation would otherwise be held while the output is made
  // (a GLB or STL of a million vertices is written from a copy of some 100 MB).
  stylizer.release_factorisation();
  restore_surface(mesh, stash);
  mesh.F = fan_triangles(mesh);
  const Vertices U = stylizer.positions();
  write_result(args, mesh, U);
  report.seconds.write = seconds_since(start);
  // Measured after the output is safe, and outside the timings above: the file's own surface's.
  // Only for someone to read: a quiet run without --stats skips the tight energy evaluation (on
  // a 3k-vertex mesh a quarter of the whole process).
  if (!args.quiet || !args.stats.empty()) {
    report.energy = stylizer.energy();
    // Against the polyhedron the run aimed at (turned under --orientation, the style's under --style).
    const PolyhedralStyle* style = report.options.style.polyhedron.get();
    report.rest_cubeness = cubeness(mesh.V, mesh.F, report.options.style.axes, style);
    report.result_cubeness = cubeness(U, mesh.F, report.options.style.axes, style);
    report.flipped_faces = flipped_faces(mesh.V, U, mesh.F);
  }
  if (!args.stats.empty()) write_report(args.stats, stats_json(report, solver).dump(1) + "\n");
  if (!args.log.empty()) write_report(args.log, history_csv(solver));
  std::string rendered;
  if (!args.render.empty()) {
    ViewArgs look = args.render_look;
    look.up_axis = report.options.up_axis;
    rendered = render_before_after(args.render, mesh.V, U, mesh.F, look, args.backend.device);
  }
  // The note comes once the run succeeded, so that a failing run prints its one error line only.
  if (!backend.note.empty() && !args.quiet) std::fprintf(stderr, "cubist: note: %s\n", backend.note.c_str());
  // With a report on stdout the summary goes to stderr, so that stdout holds the report alone.
  FILE* summary = args.stats == standard_output || args.log == standard_output ? stderr : stdout;
  if (!args.quiet) std::fputs(summary_text(report, solver).c_str(), summary);
  if (!args.quiet && !rendered.empty()) std::fprintf(summary, "%s\n", rendered.c_str());
  if (const int errors = backend.validation_errors(); errors > 0)
    throw InternalError(std::to_string(errors) + " Vulkan validation errors (see above)");
  return 0;
}

int run_energy(const EnergyArgs& args) {
  if (!std::isfinite(args.lambda) || args.lambda < 0.0)
    throw InputError("lambda must be a finite number >= 0");
  StyleFrame style;
  style.polyhedron = style_polyhedron(args.style);
  const MeshFile rest = read_mesh(args.rest);
  const MeshFile deformed = read_mesh(args.deformed);
  if (rest.V.rows() != deformed.V.rows() || rest.F.rows() != deformed.F.rows())
    throw InputError(args.deformed + ": has " + std::to_string(deformed.V.rows()) + " vertices and " +
                     std::to_string(deformed.F.rows()) + " triangles, " + args.rest + " has " +
                     std::to_string(rest.V.rows()) + " and " + std::to_string(rest.F.rows()));
  if (rest.F != deformed.F) throw InputError(args.deformed + ": its faces differ from those of " + args.rest);
  const Frame frame = normalising_frame(rest.V, rest.F);
  const Vertices V = frame.to_normalised(rest.V);
  const Vertices as_input = frame.to_normalised(deformed.V);
  std::string chosen = args.frame;
  if (chosen == "auto") {
    // A result stays close to its rest shape vertex by vertex: take the reading of DEFORMED's
    // coordinates that puts it nearer to the normalised rest mesh.
    const double normalized_gap = (deformed.V - V).squaredNorm();
    const double input_gap = (as_input - V).squaredNorm();
    chosen = normalized_gap < input_gap ? "normalized" : "input";
    if (std::max(normalized_gap, input_gap) < 4.0 * std::min(normalized_gap, input_gap) && !args.quiet)
      std::fprintf(stderr,
                   "cubist: note: %s could be in either frame, read as %s; pass --frame "
                   "to choose\n",
                   args.deformed.c_str(), chosen.c_str());
  }
  const Vertices& U = chosen == "input" ? as_input : deformed.V;
  const EnergyEvaluation e = evaluate_energy(V, rest.F, U, Eigen::VectorXd::Constant(V.rows(), args.lambda),
                                             evaluation_admm(), style, {}, weights_option(args.weights));
  const nlohmann::json out = {{"rest", args.rest},      {"deformed", args.deformed},
                              {"frame", chosen},        {"vertices", rest.V.rows()},
                              {"faces", rest.F.rows()}, {"lambda", args.lambda},
                              {"style", args.style},    {"weights", args.weights},
                              {"energy", e.energy()},   {"arap", e.arap},
                              {"l1", e.style_term},     {"cubeness", e.cubeness}};
  std::puts(out.dump(1).c_str());
  return 0;
}

int run_generate(const GenerateArgs& args) {
  check_output_format(args.output);
  const TriangleMesh m = sample_mesh(args.shape, args.detail, args.vertices);
  write_mesh(args.output, make_mesh_file(m.V, m.F), m.V);
  if (!args.quiet)
    std::printf("wrote %s (%s, %lld vertices, %lld faces)\n", args.output.c_str(), args.shape.c_str(),
                static_cast<long long>(m.V.rows()), static_cast<long long>(m.F.rows()));
  return 0;
}

int run_subdivide(const SubdivideArgs& args) {
  check_output_format(args.output);
  check_outputs({args.input}, {{"-o", args.output}});
  const MeshFile mesh = read_mesh(args.input);
  check_outputs(files_read(mesh), {{"-o", args.output}});
  TriangleMesh m{mesh.V, mesh.F};
  Eigen::MatrixXd colours = mesh.colours, texcoords = mesh.texcoords;
  for (int level = 0; level < args.levels; ++level) {
    if (colours.rows() > 0) colours = subdivide_values(m.F, colours);
    if (texcoords.rows() > 0) texcoords = subdivide_values(m.F, texcoords);
    m = subdivide_midpoint(m.V, m.F);
  }
  // A new file: the positions, faces and the attributes every format reads alike, interpolated.
  MeshFile finer = make_mesh_file(m.V, m.F);
  finer.colours = colours;
  finer.texcoords = texcoords;
  finer.normals = mesh.normals;
  write_mesh(args.output, finer, m.V);
  if (args.quiet) return 0;
  warn_of_losses(lost_in_conversion(mesh, format_from_extension(args.output), true), args.input, args.output);
  std::printf("wrote %s (%lld vertices, %lld faces)\n", args.output.c_str(),
              static_cast<long long>(m.V.rows()), static_cast<long long>(m.F.rows()));
  return 0;
}

}  // namespace cubist::cli
