// tpde-cl: the command-line front end. Parses the command line, loads the scene, solves it and
// writes the PLY (and the PNG render and JSON statistics when asked), then prints a summary.
// Exit status: 0 success, 1 bad input or run-time failure, 2 usage error, 130 interrupted (Ctrl-C:
// during the rounds of --target-error or --time-limit, after writing the result of those completed).
// Under mpirun the ranks share the solve (apps/mpi_ranks.h) and rank 0 alone writes and prints.
#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <tuple>
#include <utility>

#include <tpde/tpde.h>

#include "apps/cli_options.h"
#include "apps/mpi_ranks.h"
#include "apps/output_paths.h"
#include "output/atomic_file.h"
#include "output/result_reader.h"

using namespace tpde;

namespace {

void list_devices() {
  const auto devs = list_cl_devices();
  if (devs.empty()) std::cout << "no OpenCL platforms found\n";
  for (const auto& d : devs)
    std::cout << "opencl:" << d.platform << ":" << d.device << "  " << d.platform_name << ": " << d.device_name << "  ("
              << d.compute_units << " compute units, " << (d.global_mem >> 20) << " MiB, max allocation "
              << (d.max_alloc >> 20) << " MiB)\n";
}

// The outputs the command asked for, committed together once all are complete (the render comes
// before any of them replaces an earlier result). The mesh's colours take --exposure, else the
// automatic one; the statistics record both exposures and the camera. The result keeps the view
// (the camera the image used or would use, and the image's exposure) for `tpde-cl render`.
Stats write_outputs(const cli::Command& cmd, const Scene& scene, const Solution& sol) {
  Stats st = sol.stats;
  st.exposure = cmd.render.exposure > 0 ? cmd.render.exposure : auto_exposure(scene, sol);
  Image image;
  ResultView view;
  if (!cmd.image.empty()) {
    image = render_image(scene, sol, cmd.render);
    st.image_exposure = image.exposure;
    st.camera = format_camera(image.camera);
    view.camera = image.camera;
    view.image_exposure = image.exposure;
  } else {
    view.camera = cmd.render.camera ? *cmd.render.camera : default_camera(scene);
  }
  OutputBatch batch;
  if (!cmd.image.empty()) {
    if (cmd.image_format == cli::ImageFormat::Exr)
      batch.add(cmd.image, [&](std::ostream& f) { write_exr(f, image, cmd.exr_float); });
    else
      batch.add(cmd.image, [&](std::ostream& f) { write_png(f, image); });
  }
  batch.add(cmd.output, [&](std::ostream& f) {
    if (cmd.mesh_format == cli::MeshFormat::Ply)
      write_ply(f, scene, sol, cmd.ascii, st.exposure, view);
    else
      write_gltf(f, scene, sol, cmd.mesh_format == cli::MeshFormat::Glb, st.exposure, view);
  });
  if (!cmd.stats.empty()) batch.add(cmd.stats, [&](std::ostream& f) { f << st.to_json(); });
  batch.commit();
  return st;
}

void print_summary(const cli::Command& cmd, const Stats& s, const Logger& log) {
  char line[768];
  // Every stage that took 5% of the run or more, the longest first (the refinement's figure
  // holds its own estimates and shadow rays; the shadow rays' holds the refinement's too).
  std::vector<std::pair<double, const char*>> stages = {
      {s.trace_seconds, "trace"},        {s.pilot_seconds, "pilot"},
      {s.clip_seconds, "crease probes"}, {s.contact_seconds, "contact splits"},
      {s.estimate_seconds, "estimate"},  {s.direct_seconds, "shadow rays"},
      {s.refine_seconds, "refinement"}};
  std::stable_sort(stages.begin(), stages.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::string took;
  for (const auto& [t, name] : stages) {
    if (!(t >= 0.05 * s.total_seconds)) continue;
    char b[64];
    std::snprintf(b, sizeof b, "%s%s %.3f s", took.empty() ? "" : ", ", name, t);
    took += b;
  }
  std::snprintf(line, sizeof line,
                "%llu photons, %llu segments (%llu B each), %llu vertices, r = %g; total %.3f s%s%s; %llu candidates, "
                "%llu hits",
                (unsigned long long)s.photons, (unsigned long long)s.segments, (unsigned long long)s.bytes_per_segment,
                (unsigned long long)s.vertices, s.radius, s.total_seconds, took.empty() ? "" : ": ", took.c_str(),
                (unsigned long long)s.candidates, (unsigned long long)s.hits);
  log(line);
  if (!s.light_groups.empty()) {
    std::string names;
    for (const std::string& g : s.light_groups) names += (names.empty() ? "" : ", ") + g;
    log("light groups: " + names + " (tpde-cl relight re-mixes them)");
  }
  // As the rounds judge their target (solution.h): no error is claimed over no lit side, nor from
  // too few crossings to have a spread (one photon's is 0).
  const bool measured = s.error_measured;
  char error[160];
  if (measured && !s.stopped_by.empty() &&
      s.round_error > 0)  // what the rounds judged: the last round's, before any refinement
    std::snprintf(error, sizeof error, "relative error %.3g%%%s", 100 * s.round_error,
                  s.refine_rounds ? " (before the refinement)" : "");
  else if (measured)
    std::snprintf(error, sizeof error, "relative error %.3g%%", 100 * s.error_rms);
  else if (s.error_sides == 0)
    std::snprintf(error, sizeof error, "no vertex side is lit, so there is no error to report");
  else
    std::snprintf(error, sizeof error, "too few disc crossings to measure the error (%llu over %llu vertex sides)",
                  (unsigned long long)s.hits, (unsigned long long)s.error_sides);
  if (!s.stopped_by.empty()) {
    const char* why = s.stopped_by == "target"      ? "target error reached"
                      : s.stopped_by == "time"      ? "time limit reached"
                      : s.stopped_by == "floor"     ? "target error out of reach"
                      : s.stopped_by == "interrupt" ? "interrupted"
                                                    : "photon index space used up";
    std::snprintf(line, sizeof line, "%s after %llu round%s, %llu photons in all: %s", why,
                  (unsigned long long)s.rounds, s.rounds == 1 ? "" : "s", (unsigned long long)s.photons, error);
    log(line);
    if (s.stopped_by == "floor") {
      std::snprintf(line, sizeof line,
                    "the error more photons cannot lower (the discs' smoothing bias and the shadow rays' noise) is "
                    "%.3g%%, at or above --target-error %.3g%%: a smaller --radius lowers the bias (as r^2), "
                    "more --direct-samples the shadow rays' noise",
                    100 * s.error_floor, 100 * cmd.solve.target_error);
      log(line);
    }
  }
  if (s.error_sides) {
    std::snprintf(line, sizeof line,
                  "relative error over %llu vertex sides, by area: rms %.3g%% (noise %.3g%%, disc bias %.3g%%), median "
                  "%.3g%%, 90%% %.3g%%, 99%% %.3g%%, max %.3g%%%s",
                  (unsigned long long)s.error_sides, 100 * s.error_rms, 100 * s.error_noise, 100 * s.error_bias,
                  100 * s.error_p50, 100 * s.error_p90, 100 * s.error_p99, 100 * s.error_max,
                  measured ? "" : " (too few disc crossings to be trusted)");
    log(line);
  }
  if (s.error_outliers) {
    // Named, not averaged in: a few clipped corners that no photon crossed would otherwise be the RMS.
    std::string names;
    for (size_t i = 0; i < s.error_outlier_meshes.size() && i < 3; ++i) {
      const Stats::OutlierMesh& m = s.error_outlier_meshes[i];
      char b[192];
      std::snprintf(b, sizeof b, "%s%s (%llu, %.2g%%)", i ? ", " : "", m.mesh.empty() ? "unnamed" : m.mesh.c_str(),
                    (unsigned long long)m.sides, 100 * m.area);
      names += b;
    }
    if (s.error_outlier_meshes.size() > 3)
      names += ", " + std::to_string(s.error_outlier_meshes.size() - 3) + " more meshes";
    std::snprintf(line, sizeof line,
                  "%llu vertex side%s with an error above %.0f%% (left out of those figures): %.2g%% of the area; %s",
                  (unsigned long long)s.error_outliers, s.error_outliers == 1 ? "" : "s", 100 * kOutlierError,
                  100 * s.error_outlier_area, names.c_str());
    log(line);
  }
  if (s.capped_photons) log("warning: " + std::to_string(s.capped_photons) + " photons stopped by --max-bounces");
  char exposure[64];
  std::snprintf(exposure, sizeof exposure, "%.6g", s.exposure);
  log("wrote " + cmd.output + " (exposure " + exposure + ")" + (cmd.stats.empty() ? "" : ", " + cmd.stats));
  if (!cmd.image.empty()) {
    std::snprintf(exposure, sizeof exposure, "%.6g", s.image_exposure);
    log("wrote " + cmd.image + " (" + std::to_string(cmd.render.width) + "x" + std::to_string(cmd.render.height) +
        ", exposure " + exposure + ", --camera \"" + s.camera + "\")");
  }
}

// The loaded scene, once the outputs and the camera are checked.
struct Prepared {
  LoadResult lr;
  bool listed = false;  // --list-devices: nothing to solve
};

// Before any work (on every rank alike): the scene loaded, the outputs writable and aliasing
// nothing, the camera chosen and traceable.
void prepare(cli::Command& cmd, Prepared& p) {
  if (cmd.list_devices) return list_devices(), void(p.listed = true);
  if (cmd.output.empty()) cmd.output = std::filesystem::path(cmd.scene).stem().string() + ".ply";
  install_interrupt_cleanup();
  p.lr = load_scene(cmd.scene);
  for (const auto& w : p.lr.warnings) std::cerr << "tpde-cl: warning: " << w << "\n";
  for (const auto& [name, ke] : cmd.emit) p.lr.scene.set_emission(name, ke);
  cli::check_output_paths({{"--output", cmd.output}, {"--image", cmd.image}, {"--stats", cmd.stats}}, p.lr.inputs);
  if (!cmd.image.empty()) {
    if (!cmd.render.camera) cmd.render.camera = default_camera(p.lr.scene);
    check_camera(p.lr.scene, *cmd.render.camera);
  }
}

// The solve (shared by the ranks under mpirun), then, on rank 0, the outputs and the summary.
int run(cli::Command& cmd, Prepared& p, cli::RankSession& session) {
  if (p.listed) return 0;
  if (session.rank() != 0) cmd.quiet = true, cmd.solve.progress = false;
  auto log = [&](const std::string& s) {
    if (!cmd.quiet) std::cerr << "tpde-cl: " << s << "\n";
  };
  // In rounds, a first Ctrl-C ends them and the result so far is written (atomic_file.h); static,
  // so that the signal handler never reads a monitor that is gone.
  static Monitor monitor;
  if (cmd.solve.target_error > 0 || cmd.solve.time_limit > 0) {
    cmd.solve.monitor = &monitor;
    interrupt_stops_rounds(&monitor);
  }
  const Solution sol = solve(p.lr.scene, cmd.solve, log, session.ranks());
  if (session.rank() != 0) return 0;
  for (const auto& w : sol.warnings) std::cerr << "tpde-cl: warning: " << w << "\n";
  const bool interrupted = monitor.stop_rounds.load();
  if (interrupted)
    std::cerr << "tpde-cl: interrupted: writing the result of the " << sol.stats.rounds << " round"
              << (sol.stats.rounds == 1 ? "" : "s") << " completed\n";
  print_summary(cmd, write_outputs(cmd, p.lr.scene, sol), log);
  return interrupted ? 130 : 0;  // 128 + SIGINT, as an interrupted run's status is
}

// `tpde-cl render`: a saved result rendered again. From the camera it kept, it takes the exposure
// of the solve's image (so the picture is the solve's); from another camera, or where no image was
// made, the automatic one of the new view, unless --exposure is given.
int run_render(cli::RenderCommand& cmd) {
  install_interrupt_cleanup();
  std::vector<std::string> inputs;  // the result and the buffers and images it names
  const SavedResult saved = read_result(cmd.result, inputs);
  cli::check_output_paths({{"--image", cmd.image}}, inputs);
  const bool kept_view = !cmd.render.camera;
  if (kept_view) cmd.render.camera = default_camera(saved.scene);
  check_camera(saved.scene, *cmd.render.camera);
  cmd.render.exposure =
      read_back_exposure(cmd.render.exposure, saved.image_exposure, kept_view, cmd.render.shows_irradiance());
  const Image image = render_image(saved.scene, saved.solution, cmd.render);
  OutputBatch batch;
  if (cmd.image_format == cli::ImageFormat::Exr)
    batch.add(cmd.image, [&](std::ostream& f) { write_exr(f, image, cmd.exr_float); });
  else
    batch.add(cmd.image, [&](std::ostream& f) { write_png(f, image); });
  batch.commit();
  if (!cmd.quiet) {
    char exposure[64];
    std::snprintf(exposure, sizeof exposure, "%.6g", image.exposure);
    std::cerr << "tpde-cl: wrote " << cmd.image << " (" << image.width << "x" << image.height << ", exposure "
              << exposure << ", --camera \"" << format_camera(image.camera) << "\")\n";
  }
  return 0;
}

// `tpde-cl relight`: a saved result's light groups re-mixed into a new result (and image), its
// colours made with the saved exposure so that a brighter mix shows brighter.
int run_relight(cli::RelightCommand& cmd) {
  install_interrupt_cleanup();
  std::vector<std::string> inputs;
  SavedResult saved = read_result(cmd.result, inputs);
  std::vector<std::pair<std::string, std::string>> outs = {{"--output", cmd.output}};
  if (!cmd.image.empty()) outs.push_back({"--image", cmd.image});
  cli::check_output_paths(outs, inputs);
  try {
    relight(saved.solution, cmd.factors);
  } catch (const std::invalid_argument& e) {
    throw InputError(cmd.result, 0, e.what());
  }
  OutputBatch batch;
  ResultView view;
  view.camera = saved.scene.camera;
  view.image_exposure = saved.image_exposure;
  batch.add(cmd.output,
            [&](std::ostream& f) { write_ply(f, saved.scene, saved.solution, false, saved.exposure, view); });
  Image image;
  if (!cmd.image.empty()) {
    const bool kept_view = !cmd.render.camera;
    if (kept_view) cmd.render.camera = default_camera(saved.scene);
    check_camera(saved.scene, *cmd.render.camera);
    cmd.render.exposure =
        read_back_exposure(cmd.render.exposure, saved.image_exposure, kept_view, cmd.render.shows_irradiance());
    image = render_image(saved.scene, saved.solution, cmd.render);
    if (cmd.image_format == cli::ImageFormat::Exr)
      batch.add(cmd.image, [&](std::ostream& f) { write_exr(f, image, cmd.exr_float); });
    else
      batch.add(cmd.image, [&](std::ostream& f) { write_png(f, image); });
  }
  batch.commit();
  if (!cmd.quiet) {
    std::cerr << "tpde-cl: wrote " << cmd.output << " (" << saved.solution.groups.size() << " light groups)\n";
    if (!cmd.image.empty()) std::cerr << "tpde-cl: wrote " << cmd.image << "\n";
  }
  return 0;
}

// The exit status and message of the exception being handled.
std::pair<int, std::string> failure() {
  try {
    throw;
  } catch (const OptionError& e) {
    return {2, "tpde-cl: " + cli::flag_of(e.setting()) + ": " + e.what() + "\nRun with --help for usage.\n"};
  } catch (const cli::OutputPathError& e) {
    return {2, std::string("tpde-cl: ") + e.what() + "\nRun with --help for usage.\n"};
  } catch (const InputError& e) {
    return {1, std::string("tpde-cl: ") + e.what() + "\n"};
  } catch (const std::exception& e) {
    return {1, std::string("tpde-cl: error: ") + e.what() + "\n"};
  }
}

// A subcommand (argv[1]): its arguments parsed, then run; its failure reported as the solve's.
template <class Command>
int subcommand(int argc, char** argv, int (*parse)(int, char**, Command&), int (*run)(Command&)) {
  Command cmd;
  if (const int status = parse(argc - 1, argv + 1, cmd); status >= 0) return status;
  try {
    return run(cmd);
  } catch (...) {
    const auto [status, message] = failure();
    std::cerr << message;
    return status;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "render") return subcommand(argc, argv, cli::parse_render, run_render);
  if (argc > 1 && std::string(argv[1]) == "relight") return subcommand(argc, argv, cli::parse_relight, run_relight);
  cli::RankSession session(argc, argv);
  if (session.refused()) return 2;
  cli::Command cmd;
  if (const int status = cli::parse(argc, argv, cmd); status >= 0) return status;
  std::unique_ptr<tbb::global_control> limit;
  if (cmd.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, cmd.threads);
  Prepared p;
  int status = 0;
  std::string message;
  try {
    prepare(cmd, p);
  } catch (...) {
    std::tie(status, message) = failure();
  }
  if (const int agreed = session.agree_on_start(status, message)) return agreed;
  try {
    return run(cmd, p, session);
  } catch (...) {
    const auto [st, m] = failure();
    return session.fail(st, m);
  }
}
