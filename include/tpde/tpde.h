// tpde: the public interface of the library behind tpde-cl.
//
//   tpde::LoadResult scene = tpde::load_obj("room.obj");        // OBJ + MTL, InputError on bad input
//   tpde::Options o;  o.photons = 1'000'000;                   // options.h lists every setting
//   o.device = tpde::DeviceSpec::parse("cpu");                  // OptionError on a bad setting
//   tpde::Solution s = tpde::solve(scene.scene, o);             // irradiance, radiosity per vertex
//   tpde::write_ply("room.ply", scene.scene, s, false);
//   tpde::render_png("room.png", scene.scene, s, tpde::RenderOptions{});
//
// Installed with `cmake --install`; consumers use find_package(tpde) and link tpde::tpde.
#pragma once

#include <tpde/version.h>  // generated: build/include/tpde
#include "devices.h"
#include "load.h"
#include "monitor.h"
#include "options.h"
#include "output.h"
#include "ranks.h"
#include "relight.h"
#include "sample_mesh.h"
#include "scene.h"
#include "solution.h"
#include "types.h"
