// tpde-cl's flags, one entry each, in --help's order: the solve's (in README's groups) and
// `tpde-cl render`'s, which share the picture's flags.
#include <cfloat>

#include "apps/flag_bindings.h"
#include "scene/mtl_reader.h"

namespace tpde::cli {

namespace {

const char* const kPhotons = "Photons and the estimate";
const char* const kMesh = "Mesh";
const char* const kLight = "Light";
const char* const kOutputs = "Outputs";
const char* const kDevice = "Device and memory";
const char* const kPaper = "The paper's estimator and its corrections";
const char* const kTuning = "Tuning";

template <class T>
auto solve_field(T Options::*m) {
  return [m](SolveTarget& t) -> T& { return t.cmd.solve.*m; };
}

// --size WxH, each side in the flag's range.
template <class Target>
void read_size(Target& t, const std::string& size, const Flag<Target>& f) {
  const size_t x = size.find_first_of("xX");
  const std::string words = f.flag() + ": expected WxH, each " + f.range_or_null()->span(false);
  if (x == std::string::npos) throw UsageError{words + ", got '" + size + "'"};
  int w = 0, h = 0;
  try {
    w = number<int>(f.flag(), size.substr(0, x), "");
    h = number<int>(f.flag(), size.substr(x + 1), "");
  } catch (const UsageError&) {
    throw UsageError{words + ", got '" + size + "'"};
  }
  if (!(f.range_or_null()->holds(w) && f.range_or_null()->holds(h))) throw UsageError{words + ", got '" + size + "'"};
  t.cmd.render.width = w;
  t.cmd.render.height = h;
}

// The picture's flags, which the solve and `render` share: `camera_default` and
// `exposure_default` say what each command does without them.
template <class Target>
std::vector<Flag<Target>> view_flags(const std::string& camera_default, const std::string& exposure_default) {
  return {
      {.names = "--exr-float",
       .group = kOutputs,
       .help = "Write the `.exr` image in 32-bit floats instead of half floats",
       .more = "Half floats overflow beyond 65,504",
       .bind = sets<Target>([](Target& t) -> bool& { return t.cmd.exr_float; }, true)},
      {.names = "--camera",
       .type = "EYE;TARGET;UP;FOV",
       .group = kOutputs,
       .help = "Eye, target and up (each `X,Y,Z`) and the vertical field of view (0 to 180 degrees), in quotes: "
               "`\"0,1,4;0,1,0;0,1,0;40\"`",
       .more = "The camera used is printed in this syntax and kept in `--stats`",
       .default_words = camera_default,
       .joins_brief = true,
       .bind = custom<Target>([](Target& t, const std::string& s, const Flag<Target>& f) {
         try {
           t.cmd.render.camera = parse_camera(s);
         } catch (const OptionError& e) {
           throw UsageError{f.flag() + ": " + e.what()};
         }
       })},
      {.names = "--size",
       .type = "WxH",
       .group = kOutputs,
       .range = image_side(),
       .help = "Image size, each side {range}",
       .bind = custom<Target>(read_size<Target>,
                              [](const Target& t) {
                                return std::to_string(t.cmd.render.width) + "x" + std::to_string(t.cmd.render.height);
                              })},
      {.names = "--image-quantity",
       .group = kOutputs,
       .help = "What the image shows: `radiosity` (B/pi), `irradiance` (E/pi, which shows black surfaces) or "
               "`direction` (where the light comes from, as a colour: x y z of L1/L0 mapped to [0, 1]; needs `--sh`)",
       .bind = choice<Target>([](Target& t) -> RenderOptions::Quantity& { return t.cmd.render.quantity; },
                              {{"radiosity", RenderOptions::Quantity::Radiosity},
                               {"irradiance", RenderOptions::Quantity::Irradiance},
                               {"direction", RenderOptions::Quantity::Direction}})},
      {.names = "--exposure",
       .type = "NUMBER",
       .group = kOutputs,
       .range = Range{.what = "a number", .lo = 1e-30, .hi = 1e30, .whole = false},
       .help = "Multiplier of radiance B/pi, {range}",
       .default_words = exposure_default,
       .joins_brief = true,
       .bind = number<Target>([](Target& t) -> double& { return t.cmd.render.exposure; })},
  };
}

// -q: no progress lines, from the solve or the render.
template <class Target>
Flag<Target> quiet_flag() {
  return {.names = "-q,--quiet",
          .group = kOutputs,
          .help = "No progress or summary on stderr",
          .more =
              "Progress is a live line on a terminal, otherwise a line per quarter of any phase longer than a "
              "second; each gives its phase's time left and, during the passes, the time left in all of them and "
              "whether the refinement follows, during the refinement the vertices added so far",
          .bind = {.set =
                       [](Target& t, const std::string&, const Flag<Target>&) {
                         t.cmd.quiet = true;
                         t.cmd.render.progress = false;
                         if constexpr (requires { t.cmd.solve; }) t.cmd.solve.progress = false;
                       },
                   .show = [](const Target&) { return std::string(); },
                   .is_switch = true}};
}

// --sky, --up and --sun read as the MTL reader reads Ke.
void read_sky(SolveTarget& t, const std::string& s, const Flag<SolveTarget>& f) {
  if (!parse_triple(s, t.cmd.solve.sky)) throw UsageError{f.flag() + ": expected R,G,B or one value, got '" + s + "'"};
  t.cmd.render.sky = t.cmd.solve.sky;
}

void read_up(SolveTarget& t, const std::string& s, const Flag<SolveTarget>& f) {
  if (!parse_direction(s, t.cmd.solve.up)) throw UsageError{f.flag() + ": expected X,Y,Z, got '" + s + "'"};
  t.cmd.render.up = t.cmd.solve.up;
}

void read_sun(SolveTarget& t, const std::string& s, const Flag<SolveTarget>& f) {
  Sun sun;
  const size_t colon = s.find(':');
  if (colon == std::string::npos || !parse_direction(s.substr(0, colon), sun.direction) ||
      !parse_triple(s.substr(colon + 1), sun.irradiance))
    throw UsageError{f.flag() + ": expected X,Y,Z:R,G,B (direction toward the sun, irradiance), got '" + s + "'"};
  t.cmd.solve.sun = sun;
}

void read_emit(SolveTarget& t, const std::string& e, const Flag<SolveTarget>& f) {
  const size_t eq = e.rfind('=');
  std::array<double, 3> ke;  // in doubles, as the MTL reader reads Ke, so that 1e39 is out of range too
  if (eq == std::string::npos || eq == 0 || !parse_triple(e.substr(eq + 1), ke))
    throw UsageError{f.flag() + ": expected NAME=R,G,B or NAME=V, got '" + e + "'"};
  // The MTL reader's rule for Ke: below a float's smallest normal, pi Ke is lost in the outputs.
  for (const double x : ke)
    if (!(x == 0 || (x >= double(FLT_MIN) && x <= kMaxRadiance)))
      throw UsageError{f.flag() + ": the radiance must be 0 or between 1.2e-38 and 1e38 per channel, got '" + e + "'"};
  t.cmd.emit.emplace_back(e.substr(0, eq), std::array<float, 3>{float(ke[0]), float(ke[1]), float(ke[2])});
}

std::vector<Flag<SolveTarget>> make_solve_flags() {
  using F = Flag<SolveTarget>;
  std::vector<F> flags = {
      {.names = "--photons",
       .type = "COUNT",
       .group = kPhotons,
       .setting = "photons",
       .help = "Photons to trace, {range} (`1e6`, `4M` and `2.5k` are read as whole numbers: every count takes the "
               "decimal suffixes k or K, M, G, T)",
       .brief = "photons to trace, `4M` and `2.5k` too",
       .bind = number<SolveTarget>(solve_field(&Options::photons))},
      {.names = "--seed",
       .type = "COUNT",
       .group = kPhotons,
       .setting = "seed",
       .help = "Random seed, {range}; the same seed gives the same output, whatever the thread count",
       .bind = number<SolveTarget>(solve_field(&Options::seed))},
      {.names = "--passes",
       .type = "COUNT",
       .group = kPhotons,
       .setting = "passes",
       .help = "Trace and estimate in this many passes, whose sums add up (bounds memory), {range}",
       .bind = number<SolveTarget>(solve_field(&Options::passes))},
      {.names = "--replicates",
       .type = "COUNT",
       .group = kPhotons,
       .setting = "replicates",
       .help = "Sobol photons: at least this many passes, each scrambled independently, whose spread gives the "
               "error bars, {range} (1: one scramble over all passes, its bars too wide)",
       .more = "At most one pass per photon; see Error bars. 1 is a little more accurate with `--direct photons`",
       .bind = number<SolveTarget>(solve_field(&Options::replicates))},
      {.names = "--target-error",
       .type = "FRACTION",
       .group = kPhotons,
       .setting = "target_error",
       .help = "Trace rounds of `--photons` until the relative error (noise and disc bias, RMS by area) is at most "
               "this, {range} (`0.02`: 2%); stops sooner, saying so, where bias and shadow-ray noise alone exceed it",
       .more = "The error is the area-weighted RMS over the vertex sides of noise and bias combined, outliers above "
               "100% at most 1% of the area (see Error bars); the bias is that of the discs' part alone (with "
               "`--direct rays` the direct light is read at the vertex). It is not taken as met before the photons "
               "crossed the discs 10 times per counted vertex side on average (unless, with `--direct rays`, nothing "
               "in the scene reflects, so the discs carry nothing), nor where no side is lit. The rounds stop early "
               "(`stopped_by` `floor` in `--stats`) where bias and shadow-ray noise reach the target and have held "
               "since the round of half as many photons, within 15% (a bias read through the estimates' noise falls "
               "as that noise does)",
       .default_words = "one round",
       .brief = "trace rounds of the photons until the relative error (noise and disc bias, by area) is at most "
                "the target, or for about the seconds given",
       .bind = number<SolveTarget>(solve_field(&Options::target_error))},
      {.names = "--time-limit",
       .type = "SECONDS",
       .group = kPhotons,
       .setting = "time_limit",
       .help = "Trace rounds of `--photons` while another round (as long as the last) ends within this many seconds "
               "of the start, {range}; with `--target-error`, whichever comes first",
       .default_words = "no limit",
       .joins_brief = true,
       .bind = number<SolveTarget>(solve_field(&Options::time_limit))},
      {.names = "--radius",
       .type = "LENGTH",
       .group = kPhotons,
       .setting = "radius",
       .help = "Disc radius at every vertex, {range}",
       .default_words = "one per vertex, by `--radius-rule`",
       .brief = "one disc radius in scene units (default: 0.038·R·(N/10⁶)^(−1/6), R the bounding-sphere radius)",
       .bind = number<SolveTarget>(solve_field(&Options::radius))},
      {.names = "--radius-rule",
       .group = kPhotons,
       .help = "Without `--radius`: `pilot` (each vertex's radius from the first photons: the least noise plus "
               "smoothing bias, from 1/4 to 5 times the sphere rule's) or `sphere` (0.038 R (N / 1e6)^(-1/6) "
               "everywhere for N photons, R the bounding-sphere radius)",
       .more = "The sphere rule was fitted by `bench/sweep.sh`; it beats `pilot` on every real scene of "
               "`bench/real_accuracy.sh` ([docs/accuracy.md](accuracy.md#real-scenes-against-the-reference-path-"
               "tracer)). `pilot` takes the run's first 65,536 photons and weighs the light's curvature and the "
               "surface's; it keeps the sphere rule's radius where the pilot crosses the vertex's wide disc fewer "
               "than 64 times ([docs/accuracy.md](accuracy.md#a-radius-per-vertex))",
       .bind = choice<SolveTarget>(solve_field(&Options::radius_rule),
                                   {{"pilot", RadiusRule::Pilot}, {"sphere", RadiusRule::Sphere}})},
      {.names = "--direct",
       .group = kPhotons,
       .help = "`rays`: the direct light by shadow rays at every vertex side, the discs counting only light after a "
               "diffuse bounce; `photons`: everything from the discs (the paper)",
       .more = "The direct light is the first flight from an emitter, the sky or the sun, through thin glass. "
               "`trace/direct_light.h` samples area emitters by power with multiple importance sampling against a "
               "cosine ray, which also sees the sky, and the sun in its cone",
       .brief = "direct light by shadow rays, or from the discs like every bounce (the paper)",
       .bind =
           choice<SolveTarget>(solve_field(&Options::direct), {{"rays", Direct::Rays}, {"photons", Direct::Photons}})},
      {.names = "--direct-samples",
       .type = "COUNT",
       .group = kPhotons,
       .setting = "direct_samples",
       .help = "With `--direct rays`: the shadow-ray samples every vertex side takes at least, {range} (up to 8x "
               "where noisy)",
       .more = "A side whose standard error (from the spread of 16 independently scrambled replicates) is above 2% "
               "of the larger of its E and a tenth of the mean doubles its samples, up to 8 times N; with "
               "`--target-error X` below 2.8%, X/√2 of it, up to 8·(2%·√2/X)² times N (the shadow rays' share of the "
               "target, the discs' the rest)",
       .bind = number<SolveTarget>(solve_field(&Options::direct_samples))},
      {.names = "--estimator",
       .group = kPhotons,
       .help = "`tpde` (discs crossed by photon paths) or `photonmap` (impacts in a sphere, for comparison; always on "
               "the CPU)",
       .brief = "a photon map for comparison",
       .bind = choice<SolveTarget>(solve_field(&Options::estimator),
                                   {{"tpde", EstimatorKind::Tpde}, {"photonmap", EstimatorKind::PhotonMap}})},
      {.names = "--sampler",
       .group = kPhotons,
       .help = "`sobol` (each photon's emission and first bounce from a scrambled Sobol sequence indexed by the "
               "photon) or `random` (pseudo-random throughout)",
       .more = "Sobol gives 0.5-0.99x the error of `random` at equal photons (`bench/sampler.sh`)",
       .bind = choice<SolveTarget>(solve_field(&Options::sampler),
                                   {{"sobol", Sampler::Sobol}, {"random", Sampler::Random}})},
      {.names = "--max-bounces",
       .type = "COUNT",
       .group = kPhotons,
       .setting = "max_bounces",
       .help = "Safety cap on a photon's bounces and passes through glass, {range}",
       .more = "How often it was hit is reported",
       .bind = number<SolveTarget>(solve_field(&Options::max_bounces))},
      {.names = "--pretest",
       .group = kPhotons,
       .help = "`exact` (the disc test on every candidate segment) or `plucker` (first the paper's Plücker test "
               "against a triangle around the disc, skipping 8 segments at a time that miss it); the same results",
       .more = "Both give the same output, bit for bit; `bash bench/pretest.sh` times them",
       .brief = "the paper's Plücker pre-test (the same output, slower here)",
       .bind = choice<SolveTarget>(solve_field(&Options::plucker), {{"exact", false}, {"plucker", true}})},
      {.names = "--refine",
       .group = kMesh,
       .help = "`auto`: after a first estimate, split triangles where the light changes and estimate the new "
               "vertices from the same photons; `none`: keep the mesh as loaded (and `--max-edge`)",
       .more = "`auto` splits where vertices disagree by more than 3 standard errors, or edges are longer than 8 "
               "disc radii, never edges shorter than a radius; with `--direct rays` also edges down to a tenth of a "
               "radius where neighbours differ by more than 10% as well as by 3 standard errors, a new vertex on an "
               "edge no longer than its radius taking "
               "its ends' mean disc light and its own shadow rays (an edge's radius is the mean of its ends', and a "
               "new vertex takes it). It runs round after round; the output mesh stays conforming and the same seed "
               "gives the same mesh",
       .brief = "split the mesh where the light changes, from the same photons; or refine to an edge length",
       .bind = choice<SolveTarget>(solve_field(&Options::refine), {{"auto", Refine::Auto}, {"none", Refine::None}})},
      {.names = "--max-edge",
       .type = "LENGTH",
       .group = kMesh,
       .setting = "max_edge",
       .help = "Refine the output mesh until every edge is at most this long, {range}",
       .more = "The tracing geometry stays as loaded; a refinement the memory cannot hold is refused before it starts",
       .joins_brief = true,
       .bind = number<SolveTarget>(solve_field(&Options::max_edge))},
      {.names = "--max-vertices",
       .type = "COUNT",
       .group = kMesh,
       .setting = "max_vertices",
       .help = "Budget of sample vertices for `--refine auto`, {range}",
       .bind = number<SolveTarget>(solve_field(&Options::max_vertices))},
      {.names = "--crease-angle",
       .type = "DEGREES",
       .group = kMesh,
       .setting = "crease_degrees",
       .help = "Without `vn`, split vertex normals where faces differ by more, {range}",
       .bind = number<SolveTarget>(solve_field(&Options::crease_degrees))},
      {.names = "--sky",
       .type = "R,G,B",
       .group = kLight,
       .help = "Uniform sky radiance (or one value for grey) over the hemisphere around `--up`, W/(m^2 sr), each "
               "finite and 0 or more",
       .more = "Its photons start on a disc outside the bounding sphere, facing the sampled direction, so the scene "
               "shadows them: it lights an open roof or the windows of a closed building",
       .default_words = "none",
       .brief = "light a scene that has no emitter of its own (Sponza, Sibenik)",
       .bind = custom<SolveTarget>(read_sky)},
      {.names = "--up",
       .type = "X,Y,Z",
       .group = kLight,
       .help = "The zenith of `--sky`, any non-zero direction",
       .bind = custom<SolveTarget>(read_up,
                                   [](const SolveTarget& t) {
                                     const auto& u = t.cmd.solve.up;
                                     return shown(u[0]) + "," + shown(u[1]) + "," + shown(u[2]);
                                   })},
      {.names = "--sun",
       .type = "X,Y,Z:R,G,B",
       .group = kLight,
       .help = "A sun: the direction toward it (non-zero), and its irradiance on a surface facing it, W/m^2, each "
               "finite and 0 or more, or one value for grey",
       .more = "Like the sky, its photons start outside the scene",
       .default_words = "none",
       .joins_brief = true,
       .bind = custom<SolveTarget>(read_sun)},
      {.names = "--sun-diameter",
       .type = "DEGREES",
       .group = kLight,
       .setting = "sun_diameter",
       .help = "Angular diameter of the sun, for its penumbrae, {range}; checked with or without `--sun`, refused "
               "without one",
       .bind = number<SolveTarget>([](SolveTarget& t) -> float& { return t.sun_diameter; })},
      {.names = "--emit",
       .type = "NAME=R,G,B",
       .group = kLight,
       .help = "Material NAME emits this radiance (or one value for grey), W/(m^2 sr), each 0 or 1.2e-38 to 1e38, "
               "as its `Ke` would; repeatable",
       .more = "An unknown NAME is a usage error that lists the scene's materials",
       .default_words = "the materials' own `Ke`",
       .joins_brief = true,
       .bind = repeated(custom<SolveTarget>(read_emit))},
      {.names = "--two-sided-emitters",
       .group = kLight,
       .help = "Emitters emit from both sides of their faces, each with radiance `Ke` (default: along the "
               "counter-clockwise normal only)",
       .bind = sets<SolveTarget>(solve_field(&Options::two_sided_emitters), true)},
      {.names = "--groups",
       .type = "GROUPS",
       .group = kLight,
       .help = "Keep light groups apart in the result, for `tpde-cl relight`: `emitters` (one per emitting mesh, the "
               "sky and the sun), `materials` (one per emitting material), or a list `A;B=x,y` of meshes, materials, "
               "`sky` and `sun`",
       .more = "Each group's irradiance, its standard error and radiosity go to the result beside the total's, and "
               "add up to it; lights a list leaves out form a group `other`",
       .default_words = "none",
       .bind = text<SolveTarget>([](SolveTarget& t) -> std::string& { return t.cmd.solve.groups; })},
      {.names = "--sh",
       .group = kOutputs,
       .help = "Also write L1 spherical harmonics of the incident light per vertex side (`sh1_*`), for "
               "normal-mapped and directional lightmaps",
       .more = "The total light's, not each light group's; docs/reference.md gives the convention",
       .bind = sets<SolveTarget>(solve_field(&Options::sh), true)},
      {.names = "-o,--output",
       .type = "FILE",
       .group = kOutputs,
       .help = "Output mesh, by extension: `.ply`, `.glb` or `.gltf`",
       .more = "A device or a pipe (`/dev/null`, `/dev/stdout`) is written through",
       .default_words = "SCENE's name with `.ply`, in the current folder",
       .brief = "the result mesh",
       .bind = text<SolveTarget>([](SolveTarget& t) -> std::string& { return t.cmd.output; })},
      {.names = "--stats",
       .type = "FILE",
       .group = kOutputs,
       .help = "Write run statistics as JSON",
       .default_words = "none",
       .brief = "every figure of the run",
       .bind = text<SolveTarget>([](SolveTarget& t) -> std::string& { return t.cmd.stats; })},
      {.names = "--ascii",
       .group = kOutputs,
       .help = "Write ASCII PLY instead of binary little-endian",
       .bind = sets<SolveTarget>([](SolveTarget& t) -> bool& { return t.cmd.ascii; }, true)},
      {.names = "--image",
       .type = "FILE",
       .group = kOutputs,
       .help = "Also render the solution, by extension: `.png` (8-bit sRGB) or `.exr` (linear, half floats)",
       .more = "Embree primary rays, B/pi interpolated with barycentric weights (on textured surfaces pi Le + "
               "rho(uv) E with the texture at the pixel), what lies behind glass times its transmission, the sky "
               "where rays leave the scene",
       .default_words = "no image",
       .brief = "a render of the result; the camera used is printed",
       .bind = text<SolveTarget>([](SolveTarget& t) -> std::string& { return t.cmd.image; })},
  };
  for (F& f : view_flags<SolveTarget>(
           "the scene's `# tpde-camera` comment or a glTF's first perspective camera; else, when the scene "
           "encloses its centre, a 60-degree view from inside along the longest horizontal axis; else a view "
           "framing it from outside",
           "automatic: for the image, the 95th percentile of the radiance seen on non-emitting surfaces maps to 1; "
           "for the vertex colours, that of the lit side of non-emitting surfaces, weighted by area"))
    flags.push_back(std::move(f));
  flags.push_back(quiet_flag<SolveTarget>());
  const std::vector<F> rest = {
      {.names = "--device",
       .type = "DEVICE",
       .group = kDevice,
       .help = "`cpu`, `pocl`, `opencl` (the first OpenCL device), `opencl:P:D` (platform P, device D) or `auto` "
               "(the first GPU or accelerator OpenCL device, else cpu)",
       .more = "On a CPU, PoCL runs the same kernel 1.02-1.15x slower in about 80 MB more (`bash bench/interior.sh`); "
               "with only PoCL installed OpenCL is not even started. The chosen device is printed, with why",
       .brief = "where the discs are counted (default: a GPU OpenCL device when there is one, else `cpu`)",
       .bind = custom<SolveTarget>(
           [](SolveTarget& t, const std::string& s, const F&) { t.cmd.solve.device = DeviceSpec::parse(s); },
           [](const SolveTarget& t) { return t.cmd.solve.device.str(); })},
      {.names = "--list-devices",
       .group = kDevice,
       .help = "List OpenCL platforms and devices with compute units and memory, then exit",
       .bind = sets<SolveTarget>([](SolveTarget& t) -> bool& { return t.cmd.list_devices; }, true)},
      {.names = "--threads",
       .type = "COUNT",
       .group = kDevice,
       .range = Range{.hi = 4096},
       .help = "Worker threads, {range}",
       .default_words = "all cores",
       .bind = number<SolveTarget>([](SolveTarget& t) -> int& { return t.cmd.threads; })},
      {.names = "--memory",
       .type = "BYTES",
       .group = kDevice,
       .setting = "memory",
       .help = "Memory budget for the whole run, in bytes ({range}) or with a unit, case as written (`1.5G`, `800MB`; "
               "K, M, "
               "G, T or KiB ... TiB count in 1024s, kB, MB, GB, TB in 1000s): passes are chosen to fit it (from a "
               "pilot trace), or the run is refused before it starts; OpenCL rays go in chunks within it",
       .more = "`1.5G` is 1,610,612,736 bytes, rounded down to whole bytes; a fraction of a byte, or a count that "
               "rounds to none, is refused. The run is refused too when the outputs, an image or a refinement "
               "cannot fit. Without it the run is planned for 1 GiB (or, for a scene that needs more as loaded, the "
               "machine's memory): the passes, the vertices `--max-edge` makes (one finer than that holds is refused "
               "before work, with the bytes per vertex and the budget) and those `--refine auto` adds (its rounds "
               "stop adding where the memory, measured before each, would not hold more)",
       .default_words = "passes planned for 1 GiB, or the machine's memory for a scene that needs more as loaded; "
                        "`--max-edge` and the refinement are held to it too",
       .brief = "a budget for the peak resident memory, `1.5G` or `800MB` (default: the passes planned for 1 GiB)",
       .bind = number<SolveTarget>(solve_field(&Options::memory), true)},
      {.names = "--one-sided",
       .group = kPaper,
       .help = "Count crossings from the front of each disc only, as the paper (default: both sides of every vertex "
               "near which the run's first photons hit its mesh from behind)",
       .brief = "the paper's estimator without back sides; `--no-concave-fix`, `--no-boundary-fix`, "
                "`--no-crease-fix` turn its corrections off",
       .bind = sets<SolveTarget>(solve_field(&Options::one_sided), true)},
      {.names = "--no-concave-fix",
       .group = kPaper,
       .help = "Turn off the concave-mesh correction (paper 3.6.1): segments then count only up to their first hit, "
               "so the inside of a concave mesh (a sphere seen from inside) reads dark",
       .bind = sets<SolveTarget>(solve_field(&Options::concave_fix), false)},
      {.names = "--no-boundary-fix",
       .group = kPaper,
       .help = "Turn off the unreachable-region correction (paper 3.6.2): every crossing then takes the whole disc's "
               "area, so discs cut by a surface read low",
       .bind = sets<SolveTarget>(solve_field(&Options::boundary_fix), false)},
      {.names = "--no-crease-fix",
       .group = kPaper,
       .help = "Turn off the crease correction: discs are then not clipped to the free space where surfaces meet, so "
               "edges and corners read low (paper fig. 14)",
       .bind = sets<SolveTarget>(solve_field(&Options::crease_fix), false)},
      {.names = "--moment-fit",
       .group = kPaper,
       .help = "Read a clipped disc by a local-linear fit at its vertex instead of the mean over its free region: "
               "on a plane crease this removes the bias toward the region's centroid, at 1.3-2x the noise there",
       .more = "Off by default: where the free region is a small part of a disc much larger than the surface's own "
               "features, the fit extrapolates past them (the Mori knob's shell read 2.4 times its reference); the "
               "real-scene table loses with it on every scene (docs/accuracy.md)",
       .bind = sets<SolveTarget>(solve_field(&Options::moment_fit), true)},
      {.names = "--no-contact-split",
       .group = kPaper,
       .help = "Do not split the mesh along contact lines (where a box stands on a floor, a wall meets it): "
               "triangles spanning a contact then draw a bright or dark band there",
       .more = "By default an edge that crosses such a face (turned more than the crease angle from its surface, met "
               "by a ray along the edge a hair off it) is split where it crosses, before the solve and in every "
               "refinement round, and a new vertex on a contact gets a copy for the triangles behind the contact "
               "face, so that each side's vertex reads its own light (`contact_vertices` in `--stats`)",
       .bind = sets<SolveTarget>(solve_field(&Options::contact_split), false)},
      {.names = "--patches",
       .type = "COUNT",
       .group = kTuning,
       .setting = "patches_per_face",
       .help = "Direction patches per cube-face edge (6 M^2 in all), {range}",
       .bind = number<SolveTarget>(solve_field(&Options::patches_per_face))},
      {.names = "--slabs",
       .type = "COUNT",
       .group = kTuning,
       .setting = "slabs",
       .help = "Depth slabs per direction patch, {range}",
       .default_words = "chosen, 8 today",
       .bind = number<SolveTarget>(solve_field(&Options::slabs))},
      {.names = "--tile-size",
       .type = "COUNT",
       .group = kTuning,
       .setting = "tile_size",
       .help = "Vertices per tile (an OpenCL work-group), {range}; a vertex's sums do not depend on its tile",
       .more = "Only the memory plan's pass count can (tiny tiles hold more entries)",
       .default_words = "256 on the CPU path and on an OpenCL CPU device such as PoCL, down to 64 where a thread "
                        "would get under 8 tiles; 64 on other OpenCL devices",
       .bind = number<SolveTarget>(solve_field(&Options::tile_size))},
  };
  flags.insert(flags.end(), rest.begin(), rest.end());
  return flags;
}

std::vector<Flag<RenderTarget>> make_render_flags() {
  std::vector<Flag<RenderTarget>> flags = {
      {.names = "--image",
       .type = "FILE",
       .group = kOutputs,
       .help = "Image to write, by extension: `.png` (8-bit sRGB) or `.exr` (linear)",
       .bind = text<RenderTarget>([](RenderTarget& t) -> std::string& { return t.cmd.image; })}};
  for (Flag<RenderTarget>& f :
       view_flags<RenderTarget>("the result's camera, else as tpde-cl chooses one",
                                "from the result's camera, the exposure of the solve's image; else automatic, from "
                                "what the view sees"))
    flags.push_back(std::move(f));
  flags.push_back(quiet_flag<RenderTarget>());
  return flags;
}

// --scale GROUP=k and --tint GROUP=R,G,B: a factor per channel for the group's light.
void read_factor(RelightTarget& t, const std::string& e, const Flag<RelightTarget>& f, bool tint) {
  const size_t eq = e.rfind('=');
  std::array<double, 3> k{1, 1, 1};
  bool ok = eq != std::string::npos && eq > 0;
  if (ok && tint) ok = parse_triple(e.substr(eq + 1), k);
  if (ok && !tint) {
    try {
      size_t used = 0;
      k[0] = k[1] = k[2] = std::stod(e.substr(eq + 1), &used);
      ok = used == e.size() - eq - 1;
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (!ok) throw UsageError{f.flag() + ": expected GROUP=" + (tint ? "R,G,B" : "K") + ", got '" + e + "'"};
  for (const double x : k)
    if (!(x >= 0 && x <= 1e30))
      throw UsageError{f.flag() + ": each factor must be finite and from 0 to 1e30, got '" + e + "'"};
  t.cmd.factors.emplace_back(e.substr(0, eq), k);
}

std::vector<Flag<RelightTarget>> make_relight_flags() {
  std::vector<Flag<RelightTarget>> flags = {
      {.names = "--scale",
       .type = "GROUP=K",
       .group = kLight,
       .help = "Multiply a light group's emission by K (0 or more); repeat for more groups",
       .bind = repeated(custom<RelightTarget>(
           [](RelightTarget& t, const std::string& s, const Flag<RelightTarget>& f) { read_factor(t, s, f, false); }))},
      {.names = "--tint",
       .type = "GROUP=R,G,B",
       .group = kLight,
       .help = "Multiply a light group's emission by a colour, per channel (0 or more); repeat for more groups",
       .bind = repeated(custom<RelightTarget>(
           [](RelightTarget& t, const std::string& s, const Flag<RelightTarget>& f) { read_factor(t, s, f, true); }))},
      {.names = "-o,--output",
       .type = "FILE",
       .group = kOutputs,
       .help = "The re-lit result, a `.ply` (which keeps the groups, scaled, so that it can be re-lit again)",
       .bind = text<RelightTarget>([](RelightTarget& t) -> std::string& { return t.cmd.output; })},
      {.names = "--image",
       .type = "FILE",
       .group = kOutputs,
       .help = "Also render the re-lit result, by extension: `.png` (8-bit sRGB) or `.exr` (linear)",
       .bind = text<RelightTarget>([](RelightTarget& t) -> std::string& { return t.cmd.image; })}};
  for (Flag<RelightTarget>& f :
       view_flags<RelightTarget>("the result's camera, else as tpde-cl chooses one",
                                 "from the result's camera, the exposure of the solve's image; else automatic"))
    flags.push_back(std::move(f));
  flags.push_back(quiet_flag<RelightTarget>());
  return flags;
}

}  // namespace

const std::vector<Flag<RelightTarget>>& relight_flags() {
  static const std::vector<Flag<RelightTarget>> flags = make_relight_flags();
  return flags;
}

const std::vector<Flag<SolveTarget>>& solve_flags() {
  static const std::vector<Flag<SolveTarget>> flags = make_solve_flags();
  return flags;
}

const std::vector<Flag<RenderTarget>>& render_flags() {
  static const std::vector<Flag<RenderTarget>> flags = make_render_flags();
  return flags;
}

}  // namespace tpde::cli
