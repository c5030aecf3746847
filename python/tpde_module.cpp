// tpde._native: the library behind tpde-cl for Python (pybind11). Scenes load from files or
// arrays, solves take the CLI's flags (parsed by the CLI's own definitions, so ranges, defaults
// and messages are the same), and results hand out their per-vertex arrays without copies.
// python/tpde/__init__.py is the interface users see; this file is what it calls.
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <tpde/tpde.h>

#include "apps/cli_options.h"
#include "output/atomic_file.h"

namespace py = pybind11;
using namespace tpde;

namespace {

struct PyScene {
  std::shared_ptr<const Scene> scene;
  std::vector<std::string> warnings;
};

struct PyResult {
  std::shared_ptr<const Scene> scene;
  std::shared_ptr<const Solution> solution;
  double exposure = 0;  // of the vertex colours a save writes (0: automatic)
  // Of a render: the solve's --exposure, or for a read-back result the exposure of the image its
  // solve made (0: automatic).
  double view_exposure = 0;
  bool read_back = false;  // from read_result: another camera gets its own automatic exposure
};

// A read-only view of one per-vertex array of a result, exported through the buffer protocol:
// numpy.asarray and memoryview read it in place, and hold the result alive while they do.
struct ArrayView {
  std::shared_ptr<const void> owner;
  const void* data = nullptr;
  std::string format;  // a struct-module code: "d", "f", "I", "Q", "B"
  size_t item = 0;
  std::vector<py::ssize_t> shape;
};

template <class T>
ArrayView view_of(const std::shared_ptr<const Solution>& s, const std::vector<T>& v, const char* format, size_t width) {
  ArrayView a;
  a.owner = s;
  a.data = v.empty() ? nullptr : static_cast<const void*>(v.data());
  a.format = format;
  a.item = sizeof(T) / width;
  a.shape = {py::ssize_t(v.size())};
  if (width > 1) a.shape.push_back(py::ssize_t(width));
  return a;
}

py::buffer_info buffer_of(const ArrayView& a) {
  std::vector<py::ssize_t> strides(a.shape.size());
  py::ssize_t stride = py::ssize_t(a.item);
  for (size_t k = a.shape.size(); k-- > 0;) strides[k] = stride, stride *= a.shape[k];
  static const char empty[16] = {};
  return py::buffer_info(const_cast<void*>(a.data ? a.data : empty), py::ssize_t(a.item), a.format,
                         py::ssize_t(a.shape.size()), a.shape, strides, true);
}

// A Python exception of the same kind as a library error, with its message.
[[noreturn]] void raise_translated(std::exception_ptr e) {
  try {
    std::rethrow_exception(e);
  } catch (const Cancelled&) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);  // cancelled from elsewhere than this module's watch
    throw py::error_already_set();
  } catch (const OptionError& x) {
    throw py::value_error(cli::flag_of(x.setting()) + ": " + x.what());
  } catch (const InputError& x) {
    throw py::value_error(x.what());
  }
}

// Runs `work` on a thread of its own while this one, holding the GIL now and then, passes the
// monitor's progress to `progress` and watches for Ctrl-C (or any Python error in the callback):
// then the work is cancelled, waited for, and the Python error raised.
template <class Work>
void run_watched(Work&& work, Monitor& mon, const py::object& progress) {
  std::mutex mutex;
  std::condition_variable cv;
  bool finished = false;
  struct Event {
    std::string phase;
    uint64_t done = 0, total = 0;
  };
  // Not yet passed on: the latest of each phase, in order (a phase over between two looks at
  // the queue still reaches the callback).
  std::vector<Event> queue;
  if (!progress.is_none())
    mon.progress = [&](const std::string& phase, uint64_t done, uint64_t total) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!queue.empty() && queue.back().phase == phase)
        queue.back().done = std::max(queue.back().done, done);
      else
        queue.push_back({phase, done, total});
    };
  std::exception_ptr failure;
  PyObject *type = nullptr, *value = nullptr, *trace = nullptr;  // the Python error that stopped it
  // With the GIL: Ctrl-C, then the queued progress; a Python error cancels the work.
  auto look = [&](std::vector<Event> events) {
    if (PyErr_CheckSignals() == 0)
      for (const Event& e : events) {
        try {
          progress(e.phase, e.done, e.total);
        } catch (py::error_already_set& x) {
          x.restore();
          break;
        }
      }
    if (PyErr_Occurred()) {
      PyErr_Fetch(&type, &value, &trace);
      mon.cancel = true;
    }
  };
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        work();
      } catch (...) {
        failure = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mutex);
      finished = true;
      cv.notify_all();
    });
    std::unique_lock<std::mutex> lock(mutex);
    while (!finished) {
      cv.wait_for(lock, std::chrono::milliseconds(50));
      if (finished || type) continue;
      std::vector<Event> events;
      events.swap(queue);
      lock.unlock();
      {
        py::gil_scoped_acquire acquire;
        look(std::move(events));
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  mon.progress = nullptr;
  if (!type && !failure && !queue.empty()) look(std::move(queue));
  if (type) {
    PyErr_Restore(type, value, trace);
    throw py::error_already_set();
  }
  if (failure) raise_translated(failure);
}

PyResult solve_flags(const PyScene& s, const std::vector<std::string>& flags, const py::object& progress,
                     bool verbose) {
  cli::Command cmd;
  try {
    cli::parse_flags(flags, cmd);
  } catch (const cli::ArgumentError& e) {
    throw py::value_error(e.what());
  }
  std::shared_ptr<const Scene> scene = s.scene;
  if (!cmd.emit.empty()) {  // --emit changes materials: a copy, the caller's scene stays as it was
    auto copy = std::make_shared<Scene>(*scene);
    try {
      for (const auto& [name, ke] : cmd.emit) copy->set_emission(name, ke);
    } catch (const OptionError& e) {
      throw py::value_error("--emit: " + std::string(e.what()));
    }
    scene = copy;
  }
  Monitor mon;
  Options o = cmd.solve;
  o.progress = verbose;
  o.monitor = &mon;
  auto solution = std::make_shared<Solution>();
  const Logger log = [verbose](const std::string& line) {
    if (verbose) std::cerr << "tpde: " << line << "\n";
  };
  run_watched(
      [&] {
        std::unique_ptr<tbb::global_control> limit;
        if (cmd.threads > 0)
          limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, cmd.threads);
        *solution = solve(*scene, o, log);
      },
      mon, progress);
  PyResult r;
  r.scene = scene;
  r.solution = solution;
  r.exposure = r.view_exposure = cmd.render.exposure;
  return r;
}

void save(const PyResult& r, const std::string& path, bool ascii, double exposure) {
  cli::MeshFormat format;
  try {
    format = cli::mesh_format_of(path);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(path + ": " + e.what());
  }
  if (!(exposure >= 0 && exposure <= 1e30)) throw py::value_error("exposure: must be 0 (automatic) or up to 1e30");
  const double x = exposure > 0 ? exposure : r.exposure;
  py::gil_scoped_release release;
  write_atomically(path, [&](std::ostream& f) {
    if (format == cli::MeshFormat::Ply)
      write_ply(f, *r.scene, *r.solution, ascii, x);
    else
      write_gltf(f, *r.scene, *r.solution, format == cli::MeshFormat::Glb, x);
  });
}

py::object render(const PyResult& r, const std::optional<std::string>& camera, int width, int height, double exposure,
                  const std::string& quantity, bool linear, const py::object& progress) {
  RenderOptions o;
  o.width = width, o.height = height;
  if (quantity != "radiosity" && quantity != "irradiance" && quantity != "direction")
    throw py::value_error("quantity: radiosity (B/pi), irradiance (E/pi) or direction (of a result with sh), got '" +
                          quantity + "'");
  o.quantity = quantity == "irradiance"  ? RenderOptions::Quantity::Irradiance
               : quantity == "direction" ? RenderOptions::Quantity::Direction
                                         : RenderOptions::Quantity::Radiosity;
  // A read-back result keeps its image's exposure for its own view only, as `tpde-cl render`; a
  // solve's exposure holds for every view.
  o.exposure = r.read_back    ? read_back_exposure(exposure, r.view_exposure, !camera, o.shows_irradiance())
               : exposure > 0 ? exposure
                              : r.view_exposure;
  o.linear = linear;
  Monitor mon;
  o.monitor = &mon;
  Image image;
  try {
    if (camera) o.camera = parse_camera(*camera);
  } catch (const OptionError& e) {
    throw py::value_error("camera: " + std::string(e.what()));
  }
  run_watched([&] { image = render_image(*r.scene, *r.solution, o); }, mon, progress);
  auto held = std::make_shared<Image>(std::move(image));
  ArrayView a;
  a.owner = held;
  a.format = linear ? "f" : "B";
  a.item = linear ? sizeof(float) : 1;
  a.data = linear ? static_cast<const void*>(held->linear.data()) : static_cast<const void*>(held->rgb.data());
  a.shape = {held->height, held->width, 3};
  return py::cast(a);
}

std::shared_ptr<const Scene> scene_of(LoadResult&& lr) { return std::make_shared<const Scene>(std::move(lr.scene)); }

}  // namespace

PYBIND11_MODULE(_native, m) {
  m.doc() = "tpde-cl's library: radiosity by density estimation on the tangent plane";
  m.attr("__version__") = TPDE_VERSION;

  py::class_<ArrayView>(m, "ArrayView", py::buffer_protocol())
      .def_buffer(&buffer_of)
      .def_property_readonly("shape", [](const ArrayView& a) { return py::tuple(py::cast(a.shape)); });

  py::class_<PyScene>(m, "Scene")
      .def_property_readonly("warnings", [](const PyScene& s) { return s.warnings; })
      .def_property_readonly("path", [](const PyScene& s) { return s.scene->path; })
      .def_property_readonly("triangle_count", [](const PyScene& s) { return s.scene->triangles.size(); })
      .def_property_readonly("vertex_count", [](const PyScene& s) { return s.scene->positions.size(); })
      .def_property_readonly("emitter_count", [](const PyScene& s) { return s.scene->emitter_count(); })
      .def_property_readonly("radius", [](const PyScene& s) { return s.scene->radius; })
      .def_property_readonly("materials",
                             [](const PyScene& s) {
                               std::vector<std::string> names;
                               for (const Material& mat : s.scene->materials) names.push_back(mat.name);
                               return names;
                             })
      .def_property_readonly("meshes", [](const PyScene& s) {
        std::vector<std::string> names;
        for (const Mesh& mesh : s.scene->meshes) names.push_back(mesh.name);
        return names;
      });

  m.def("load", [](const std::string& path) {
    LoadResult lr;
    {
      py::gil_scoped_release release;
      lr = load_scene(path);
    }
    PyScene s;
    s.warnings = lr.warnings;
    s.scene = scene_of(std::move(lr));
    return s;
  });

  m.def("make_scene", [](const std::string& name, std::vector<double> positions, std::vector<uint32_t> triangles,
                         const std::vector<std::array<float, 9>>& materials, std::vector<std::string> material_names,
                         std::vector<uint32_t> material_of, std::vector<uint32_t> mesh_of,
                         std::vector<std::string> mesh_names, std::vector<double> normals) {
    ArrayScene a;
    a.positions = std::move(positions), a.triangles = std::move(triangles), a.material_of = std::move(material_of);
    a.mesh_of = std::move(mesh_of), a.mesh_names = std::move(mesh_names), a.normals = std::move(normals);
    for (size_t k = 0; k < materials.size(); ++k) {
      Material mat;
      mat.name = k < material_names.size() ? material_names[k] : "material" + std::to_string(k);
      for (int c = 0; c < 3; ++c)
        mat.kd[size_t(c)] = materials[k][size_t(c)], mat.ke[size_t(c)] = materials[k][3 + size_t(c)],
        mat.transmit[size_t(c)] = materials[k][6 + size_t(c)];
      a.materials.push_back(mat);
    }
    PyScene s;
    s.scene = scene_of(make_scene(name, a));
    return s;
  });

  m.def("solve", &solve_flags);
  m.def("read_result", [](const std::string& path) {
    SavedResult saved;
    {
      py::gil_scoped_release release;
      saved = read_result(path);
    }
    PyResult r;
    r.scene = std::make_shared<const Scene>(std::move(saved.scene));
    r.solution = std::make_shared<const Solution>(std::move(saved.solution));
    r.exposure = saved.exposure;
    r.view_exposure = saved.image_exposure;
    r.read_back = true;
    return r;
  });
  m.def("save", &save);
  m.def("render", &render);
  // A copy of r with its light groups re-mixed (tpde/relight.h).
  m.def("relight", [](const PyResult& r, const GroupFactors& factors) {
    Solution s = *r.solution;
    try {
      relight(s, factors);
    } catch (const std::invalid_argument& e) {
      throw py::value_error(e.what());
    }
    PyResult out = r;
    out.solution = std::make_shared<const Solution>(std::move(s));
    return out;
  });

  py::class_<PyResult> result(m, "Result");
  result.def_property_readonly("stats_json", [](const PyResult& r) { return r.solution->stats.to_json(); })
      .def_property_readonly("warnings", [](const PyResult& r) { return r.solution->warnings; })
      .def_property_readonly("offset", [](const PyResult& r) { return r.scene->offset; })
      .def_property_readonly("positions", [](const PyResult& r) {
        // World coordinates: the mesh's floats plus the scene's centre, in double (a copy).
        auto world = std::make_shared<std::vector<std::array<double, 3>>>(r.solution->mesh.size());
        for (size_t v = 0; v < world->size(); ++v) {
          const float3 p = r.solution->mesh.pos[v];
          (*world)[v] = {double(p.x) + r.scene->offset[0], double(p.y) + r.scene->offset[1],
                         double(p.z) + r.scene->offset[2]};
        }
        ArrayView a;
        a.owner = world, a.data = world->data(), a.format = "d", a.item = sizeof(double);
        a.shape = {py::ssize_t(world->size()), 3};
        return a;
      });
  // The arrays that are the solution's own, viewed in place.
  auto expose = [&](const char* name, auto member, const char* format, size_t width) {
    result.def_property_readonly(name, [member, format, width](const PyResult& r) {
      return view_of(r.solution, r.solution.get()->*member, format, width);
    });
  };
  expose("irradiance", &Solution::irradiance, "d", 3);
  expose("irradiance_back", &Solution::irradiance_back, "d", 3);
  expose("radiosity", &Solution::radiosity, "d", 3);
  expose("radiosity_back", &Solution::radiosity_back, "d", 3);
  expose("irradiance_stderr", &Solution::irradiance_stderr, "d", 3);
  expose("irradiance_stderr_back", &Solution::irradiance_stderr_back, "d", 3);
  expose("irradiance_bias", &Solution::irradiance_bias, "d", 3);
  expose("irradiance_bias_back", &Solution::irradiance_bias_back, "d", 3);
  expose("irradiance_direct", &Solution::irradiance_direct, "d", 3);
  expose("irradiance_direct_back", &Solution::irradiance_direct_back, "d", 3);
  // The light groups (groups=...): their names, and group k's arrays by name.
  result
      .def_property_readonly("group_names",
                             [](const PyResult& r) {
                               std::vector<std::string> names;
                               for (const Solution::Group& g : r.solution->groups) names.push_back(g.name);
                               return names;
                             })
      .def("group_array", [](const PyResult& r, size_t k, const std::string& field) {
        if (k >= r.solution->groups.size()) throw py::index_error("no light group " + std::to_string(k));
        const Solution::Group& g = r.solution->groups[k];
        const std::pair<const char*, const std::vector<std::array<double, 3>>*> fields[] = {
            {"irradiance", &g.irradiance},    {"irradiance_back", &g.irradiance_back},
            {"stderr", &g.irradiance_stderr}, {"stderr_back", &g.irradiance_stderr_back},
            {"radiosity", &g.radiosity},      {"radiosity_back", &g.radiosity_back}};
        for (const auto& [name, a] : fields)
          if (field == name) return view_of(r.solution, *a, "d", 3);
        throw py::value_error("no light group array '" + field + "'");
      });
  // The L1 spherical harmonics (sh=True), (V, 4, 3): coefficient, then channel.
  for (const auto& [name, member] : {std::pair{"sh", &Solution::sh}, std::pair{"sh_back", &Solution::sh_back}})
    result.def_property_readonly(name, [member](const PyResult& r) {
      ArrayView a = view_of(r.solution, r.solution.get()->*member, "d", 12);
      a.shape = {a.shape[0], 4, 3};
      return a;
    });
  expose("hits", &Solution::hits, "Q", 1);
  expose("hits_back", &Solution::hits_back, "Q", 1);
  expose("disc_area", &Solution::disc_area, "f", 1);
  expose("disc_area_back", &Solution::disc_area_back, "f", 1);
  expose("disc_radius", &Solution::disc_radius, "f", 1);
  expose("two_sided", &Solution::two_sided, "B", 1);
  result
      .def_property_readonly("normals",
                             [](const PyResult& r) { return view_of(r.solution, r.solution->mesh.nrm, "f", 3); })
      .def_property_readonly("triangles",
                             [](const PyResult& r) { return view_of(r.solution, r.solution->mesh.tris, "I", 3); })
      .def_property_readonly("material",
                             [](const PyResult& r) { return view_of(r.solution, r.solution->mesh.material, "I", 1); })
      .def_property_readonly("mesh",
                             [](const PyResult& r) { return view_of(r.solution, r.solution->mesh.mesh, "I", 1); });

  // Library errors that reach Python untranslated keep their message: bad input and settings
  // are ValueError, the rest RuntimeError (pybind11's default for std::runtime_error).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const OptionError& e) {
      PyErr_SetString(PyExc_ValueError, (cli::flag_of(e.setting()) + ": " + e.what()).c_str());
    }
  });
}
