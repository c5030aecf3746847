// tpde-scene: writes the generated scenes (Cornell box, light over a black floor, furnace box).
#include <CLI/CLI.hpp>
#include <iostream>

#include "testkit/scene_gen.h"

using namespace tpde;

int main(int argc, char** argv) {
  CLI::App app{"tpde-scene: writes scenes with known answers as OBJ + MTL", "tpde-scene"};
  app.require_subcommand(1);
  std::string out;
  double cell = 20;
  auto* cb = app.add_subcommand("cornell-box", "The Cornell box from the published measurements (mm)");
  cb->add_option("output", out, "OBJ to write")->required();
  cb->add_option("--cell", cell, "Grid spacing of the surfaces, mm")->capture_default_str();
  LightOverFloor lf;
  auto* lo = app.add_subcommand("light-over-floor", "Square light of radiance L over a black floor");
  lo->add_option("output", out, "OBJ to write")->required();
  lo->add_option("--floor", lf.floor_size, "Floor side")->capture_default_str();
  lo->add_option("--light", lf.light_size, "Light side")->capture_default_str();
  lo->add_option("--height", lf.height, "Light height")->capture_default_str();
  lo->add_option("--res", lf.res, "Floor quads per side")->capture_default_str();
  FurnaceBox fb;
  auto* fu = app.add_subcommand("furnace", "Closed box with uniform emission and reflectance");
  fu->add_option("output", out, "OBJ to write")->required();
  fu->add_option("--size", fb.size, "Side")->capture_default_str();
  fu->add_option("--rho", fb.reflectance, "Reflectance")->capture_default_str();
  fu->add_option("--res", fb.res, "Quads per wall side")->capture_default_str();
  fu->add_flag("--six", fb.six_meshes, "One mesh per wall");
  BigRoom br;
  auto* big = app.add_subcommand("big-room", "The throughput scene: a 20-unit room with boxes of very different sizes");
  big->add_option("output", out, "OBJ to write")->required();
  big->add_option("--boxes", br.boxes, "Number of boxes")->capture_default_str();
  big->add_option("--seed", br.seed, "Placement seed")->capture_default_str();
  FurnishedRoom fr;
  auto* fur = app.add_subcommand("furnished-room",
                                 "A meeting room with tables and chairs of many small parts, two ceiling lamps");
  fur->add_option("output", out, "OBJ to write")->required();
  fur->add_option("--tables", fr.tables, "Tables in a row")->capture_default_str();
  fur->add_option("--chairs-per-side", fr.chairs_per_side, "Chairs along each long side of a table")
      ->capture_default_str();
  fur->add_option("--segments", fr.segments, "Sides of each leg's cylinder")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (*cb) write_cornell_box(out, cell);
    if (*lo) write_light_over_floor(out, lf);
    if (*fu) write_furnace_box(out, fb);
    if (*big) write_big_room(out, br);
    if (*fur) write_furnished_room(out, fr);
  } catch (const std::exception& e) {
    std::cerr << "tpde-scene: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
