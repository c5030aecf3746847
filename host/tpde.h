// tpde: the public interface of the library behind tpde-cl.
//
//   tpde::LoadResult scene = tpde::load_obj("room.obj");        // OBJ + MTL, InputError on bad input
//   tpde::Options o;  o.device = "cpu";  o.photons = 1'000'000; // see pipeline.h for every field
//   tpde::Solution s = tpde::solve(scene.scene, o);             // irradiance, radiosity per vertex
//   tpde::write_ply("room.ply", scene.scene, s, false);
//   tpde::render_png("room.png", scene.scene, s, tpde::RenderOptions{});
//
// Installed with `cmake --install`; consumers use find_package(tpde) and link tpde::tpde.
#pragma once

#include "errors.h"
#include "estimator.h"
#include "obj_loader.h"
#include "pipeline.h"
#include "ply_writer.h"
#include "render.h"
#include "scene_gen.h"
