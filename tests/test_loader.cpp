// The OBJ loader on real files (the McGuire Cornell boxes: CRLF, negative indices, quads, groups;
// skipped when ../shared is absent) and on malformed ones (a clear message with file and line);
// --max-edge's splitting, and split_edges (parallel) against a plain serial one, to the bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include <tpde/load.h>
#include <tpde/sample_mesh.h>
#include <tpde/solution.h>
#include "common/vec.h"
#include "scene/edge_split.h"
#include "test_util.h"

using namespace tpde;

namespace {

std::string shared_scene(const std::string& rel) {
  auto p = std::filesystem::path(test::shared_dir()) / "scenes" / rel;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

// Expects load_obj to throw an InputError whose message contains `needle`, naming `line`.
void expect_error(const std::string& path, const std::string& needle, long line = -1) {
  try {
    load_obj(path);
    FAIL() << "no error for " << path;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    if (line >= 0) {
      EXPECT_EQ(e.line(), line) << e.what();
    }
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
  }
}

const char* kMtl = "newmtl lamp\nKd 0 0 0\nKe 1 1 1\nnewmtl w\nKd 0.5 0.5 0.5\n";

}  // namespace

TEST(Loader, McGuireCornellBoxOriginal) {
  std::string p = shared_scene("cornell-box-original/CornellBox-Original.obj");
  TPDE_SKIP_WITHOUT_SHARED(p);
  LoadResult lr = load_obj(p);
  const Scene& s = lr.scene;
  EXPECT_EQ(s.meshes.size(), 8u);
  EXPECT_EQ(s.triangles.size(), 36u);  // 18 quads
  EXPECT_GT(s.emitter_count(), 0u);
  std::vector<std::string> names;
  for (const Mesh& m : s.meshes) names.push_back(m.name);
  // The file puts `g shortBox` after the short box's faces (which follow `usemtl shortBox`), so by
  // OBJ rules they belong to group leftWall: meshes split by group and material recover the objects.
  for (const char* n : {"floor", "ceiling", "backWall", "rightWall", "leftWall:leftWall", "leftWall:shortBox",
                        "shortBox" /* holds the tall box */, "light"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  for (const Mesh& m : s.meshes)
    for (uint32_t i = 1; i < m.tri_count; ++i)
      EXPECT_EQ(s.triangles[m.first_tri + i].material, s.triangles[m.first_tri].material) << m.name;
  // The light faces down, into the box.
  for (uint32_t i = 0; i < s.triangles.size(); ++i)
    if (s.materials[s.triangles[i].material].emits()) {
      EXPECT_LT(s.face_normal(i).y, -0.99f);
    }
  // Ks 0, but Ka/Ni/Ns/illum are present: nothing with an effect is ignored, so no warning.
  for (const auto& w : lr.warnings) EXPECT_EQ(w.find("ignoring MTL"), std::string::npos) << w;
  // Flat faces, no vn: normals from the crease rule; 4 vertices per quad wall. Two quads repeat
  // another's corners: the sample mesh keeps one of each.
  size_t repeats = 0;
  SampleMesh m = build_sample_mesh(s, 30.f, &repeats);
  EXPECT_EQ(repeats, 4u);
  EXPECT_EQ(m.tris.size(), 32u);
}

TEST(Loader, McGuireCornellBoxSphereWithNormals) {
  std::string p = shared_scene("cornell-box-sphere/CornellBox-Sphere.obj");
  TPDE_SKIP_WITHOUT_SHARED(p);
  LoadResult lr = load_obj(p);
  EXPECT_EQ(lr.scene.meshes.size(), 8u);
  EXPECT_EQ(lr.scene.triangles.size(), 2188u);  // all faces are triangles already
  SampleMesh m = build_sample_mesh(lr.scene);
  for (size_t v = 0; v < m.size(); ++v)
    ASSERT_NEAR(m.nrm[v].x * m.nrm[v].x + m.nrm[v].y * m.nrm[v].y + m.nrm[v].z * m.nrm[v].z, 1.0, 1e-5);
}

TEST(Loader, CreaseAngleSplitsACubeButSmoothsAFlatGrid) {
  auto dir = test::scratch_dir("crease");
  test::write_file(dir / "m.mtl", kMtl);
  // A cube (8 positions): every corner has three faces at 90 degrees -> 3 normals each = 24 vertices.
  std::string cube =
      "mtllib m.mtl\nv -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
      "usemtl lamp\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n";
  SampleMesh m = build_sample_mesh(load_obj(test::write_file(dir / "cube.obj", cube)).scene, 30.f);
  EXPECT_EQ(m.size(), 24u);
  // With a crease angle above 90 degrees, one smoothed normal per corner.
  SampleMesh smooth = build_sample_mesh(load_obj(dir / "cube.obj").scene, 100.f);
  EXPECT_EQ(smooth.size(), 8u);
}

TEST(Loader, MaxEdgeRefinesUntilEveryEdgeFits) {
  auto dir = test::scratch_dir("refine");
  test::write_file(dir / "m.mtl", kMtl);
  std::string quad = "mtllib m.mtl\nv 0 0 0\nv 3 0 0\nv 3 0 1\nv 0 0 1\nusemtl lamp\nf 1 4 3 2\n";
  SampleMesh m = build_sample_mesh(load_obj(test::write_file(dir / "q.obj", quad)).scene);
  refine_max_edge(m, 0.25f);
  double area = 0;
  for (const auto& t : m.tris) {
    for (int k = 0; k < 3; ++k) {
      float3 a = m.pos[t[k]], b = m.pos[t[(k + 1) % 3]];
      float dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
      ASSERT_LE(std::sqrt(dx * dx + dy * dy + dz * dz), 0.25f * 1.0001f);
    }
    float3 a = m.pos[t[0]], b = m.pos[t[1]], c = m.pos[t[2]];
    float3 e1{b.x - a.x, b.y - a.y, b.z - a.z}, e2{c.x - a.x, c.y - a.y, c.z - a.z};
    double ny = e1.z * e2.x - e1.x * e2.z;
    EXPECT_GT(ny, 0) << "winding kept (f 1 4 3 2 faces +y)";
    area += 0.5 * std::fabs(ny);
  }
  EXPECT_NEAR(area, 3.0, 1e-4);
  // Conforming: no two distinct vertices at the same position (the mesh is flat, one normal).
  std::set<std::tuple<float, float, float>> seen;
  for (const float3& p : m.pos) EXPECT_TRUE(seen.insert({p.x, p.y, p.z}).second);
}

namespace {

// The oracle for split_edges: the same splitting written plainly and serially, in face order, with
// one std::map of midpoints.
size_t serial_split_edges(SampleMesh& m, const std::function<bool(uint32_t, uint32_t)>& pick,
                          std::vector<std::array<uint32_t, 2>>& parents) {
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
  auto split = [&](uint32_t a, uint32_t b) -> int64_t {
    const auto key = std::minmax(a, b);
    if (!pick(key.first, key.second)) return -1;
    if (const auto it = mid.find(key); it != mid.end()) return it->second;
    const uint32_t v = uint32_t(m.pos.size());
    m.pos.push_back((m.pos[key.first] + m.pos[key.second]) * 0.5f);
    m.nrm.push_back(normalize(m.nrm[a] + m.nrm[b]));
    m.mesh.push_back(m.mesh[a]);
    m.material.push_back(m.material[a]);
    parents.push_back({key.first, key.second});
    mid.emplace(key, v);
    return v;
  };
  std::vector<std::array<uint32_t, 3>> tris;
  std::vector<std::array<float2, 3>> uvs;
  for (size_t f = 0; f < m.tris.size(); ++f) {
    const auto t = m.tris[f];
    const auto puv = m.uv[f];
    const int64_t s[3] = {split(t[0], t[1]), split(t[1], t[2]), split(t[2], t[0])};
    auto child = [&](int c0, int c1, int c2) {
      std::array<uint32_t, 3> tri;
      std::array<float2, 3> uv;
      const int codes[3] = {c0, c1, c2};
      for (int k = 0; k < 3; ++k) {
        const int c = codes[k], e = c - 3;
        tri[k] = c < 3 ? t[c] : uint32_t(s[e]);
        uv[k] = c < 3 ? puv[c] : float2{0.5f * (puv[e].x + puv[(e + 1) % 3].x), 0.5f * (puv[e].y + puv[(e + 1) % 3].y)};
      }
      tris.push_back(tri);
      uvs.push_back(uv);
    };
    const int n = (s[0] >= 0) + (s[1] >= 0) + (s[2] >= 0);
    if (n == 0) {
      child(0, 1, 2);
    } else if (n == 3) {
      child(0, 3, 5), child(3, 1, 4), child(5, 4, 2), child(3, 4, 5);
    } else if (n == 1) {
      const int i = s[0] >= 0 ? 0 : s[1] >= 0 ? 1 : 2;
      child(i, 3 + i, (i + 2) % 3), child(3 + i, (i + 1) % 3, (i + 2) % 3);
    } else {
      const int i = s[0] < 0 ? 1 : s[1] < 0 ? 2 : 0;
      const int a = i, b = (i + 1) % 3, c = (i + 2) % 3, m0 = 3 + i, m1 = 3 + (i + 1) % 3;
      child(m0, b, m1);
      const float3 d0 = m.pos[t[a]] - m.pos[uint32_t(s[(i + 1) % 3])], d1 = m.pos[uint32_t(s[i])] - m.pos[t[c]];
      if (dot(d0, d0) <= dot(d1, d1)) {
        child(a, m0, m1), child(a, m1, c);
      } else {
        child(a, m0, c), child(m0, m1, c);
      }
    }
  }
  m.tris.swap(tris);
  m.uv.swap(uvs);
  return mid.size();
}

}  // namespace

// split_edges on a jittered grid with degenerate and repeated faces, over rounds in which a hash
// of each edge picks it (so faces see 0, 1, 2 or 3 split edges, shared edges are split once):
// the same vertices, attributes, faces, texture coordinates and parents as the serial oracle, bit
// for bit.
TEST(Loader, EdgeSplitsAreTheSerialSplitsToTheBit) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
  SampleMesh m;
  const int n = 40;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.pos.push_back(float3{i + jitter(rng), j + jitter(rng), jitter(rng)});
      m.nrm.push_back(normalize(float3{jitter(rng), jitter(rng), 1.f}));
      m.mesh.push_back(uint32_t(i / 10)), m.material.push_back(uint32_t(j / 13));
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const uint32_t a = uint32_t(j * n + i), b = a + 1, c = a + uint32_t(n), d = c + 1;
      m.tris.push_back({a, b, d}), m.tris.push_back({a, d, c});
      if ((i * 7 + j) % 37 == 0) m.tris.push_back({a, a, b});  // degenerate
      if ((i * 5 + j) % 41 == 0) m.tris.push_back({a, b, d});  // repeated
    }
  for (size_t f = 0; f < m.tris.size(); ++f)
    m.uv.push_back(
        {float2{jitter(rng), jitter(rng)}, float2{jitter(rng), jitter(rng)}, float2{jitter(rng), jitter(rng)}});
  SampleMesh ref = m;
  std::vector<std::array<uint32_t, 2>> parents, ref_parents = {{7, 7}};
  parents = ref_parents;  // appended to
  for (int round = 0; round < 3; ++round) {
    auto pick = [round](uint32_t a, uint32_t b) { return (a * 2654435761u ^ b * 40503u ^ uint32_t(round)) % 3 != 0; };
    const size_t added = split_edges(m, pick, &parents);
    ASSERT_EQ(added, serial_split_edges(ref, pick, ref_parents)) << "round " << round;
    ASSERT_GT(added, 0u);
    ASSERT_EQ(m.tris, ref.tris) << "round " << round;
    ASSERT_EQ(m.mesh, ref.mesh);
    ASSERT_EQ(m.material, ref.material);
    ASSERT_EQ(parents, ref_parents);
    ASSERT_EQ(m.size(), ref.size());
    for (size_t v = 0; v < m.size(); ++v)
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ((&m.pos[v].x)[k], (&ref.pos[v].x)[k]) << "vertex " << v;
        ASSERT_EQ((&m.nrm[v].x)[k], (&ref.nrm[v].x)[k]) << "vertex " << v;
      }
    for (size_t f = 0; f < m.tris.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(m.uv[f][k].x, ref.uv[f][k].x) << "face " << f;
        ASSERT_EQ(m.uv[f][k].y, ref.uv[f][k].y) << "face " << f;
      }
  }
  EXPECT_EQ(split_edges(m, [](uint32_t, uint32_t) { return false; }), 0u);
  EXPECT_EQ(m.tris, ref.tris) << "nothing picked: the faces as they were";
}

TEST(Loader, MalformedFilesNameFileAndLine) {
  auto dir = test::scratch_dir("malformed");
  test::write_file(dir / "m.mtl", kMtl);
  const std::string head = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\n";
  expect_error((dir / "missing.obj").string(), "no such file");
  expect_error(dir.string(), "is a directory");
  expect_error(test::write_file(dir / "nan.obj", "mtllib m.mtl\nv 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), "non-finite",
               3);
  expect_error(test::write_file(dir / "inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1e999 0\nf 1 2 3\n"), "non-finite", 3);
  expect_error(test::write_file(dir / "range.obj", head + "f 1 2 4\n"), "out of range", 6);
  expect_error(test::write_file(dir / "neg.obj", head + "f -1 -2 -4\n"), "out of range", 6);
  expect_error(test::write_file(dir / "zero.obj", head + "f 0 1 2\n"), "out of range", 6);
  expect_error(test::write_file(dir / "short.obj", head + "f 1 2\n"), "at least 3", 6);
  expect_error(test::write_file(dir / "trunc.obj", "mtllib m.mtl\nv 0 0\n"), "needs 3 numbers", 2);
  // An index counts the elements above it; a corner is v, v/t, v//n or v/t/n, each index whole.
  expect_error(test::write_file(dir / "ahead.obj", head + "f 1 2 4\nv 1 1 0\n"), "4 out of range (3 defined so far)",
               6);
  expect_error(test::write_file(dir / "junk.obj", head + "f 1x 2 3\n"), "bad vertex index '1x'", 6);
  for (const char* corner : {"1/", "1//", "1/1/", "1/1/1/1"})
    expect_error(test::write_file(dir / "corner.obj", head + "vt 0 0\nvn 0 0 1\nf 2 3 " + corner + "\n"),
                 "bad corner '" + std::string(corner) + "'", 8);
  expect_error(test::write_file(dir / "vt.obj", head + "vt 0.5 1e39\nf 1/1 2/1 3/1\n"), "does not fit a float", 6);
  expect_error(test::write_file(dir / "vtjunk.obj", head + "vt 0.5 x\nf 1/1 2/1 3/1\n"), "unreadable number 'x'", 6);
  // Lines and points are not surfaces, but their corners must exist too.
  expect_error(test::write_file(dir / "line.obj", head + "l 1 9\nf 1 2 3\n"), "9 out of range", 6);
  expect_error(test::write_file(dir / "empty.obj", ""), "no geometry");
  expect_error(test::write_file(dir / "garbage.obj", std::string("\x7f\x45\x4c\x46\x01\x02\xff\xfe", 8)),
               "no geometry");
  expect_error(test::write_file(dir / "nul.obj", std::string("v 0 0 0\nv 1 0 0\0\nv 0 1 0\nf 1 2 3\n", 31)), "NUL byte",
               2);

  // A scene without emitters loads (a sky, a sun or set_emission may light it), but a solve
  // without any light is refused, naming the file.
  const std::string dark =
      test::write_file(dir / "dark.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl w\nf 1 2 3\n");
  LoadResult unlit = load_obj(dark);
  Options o;
  o.device = DeviceSpec::parse("cpu");
  o.photons = 100;
  try {
    solve(unlit.scene, o);
    FAIL() << "solved a scene without light";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dark.obj: no emitter"), std::string::npos) << e.what();
  }
  o.sky = {1.f, 1.f, 1.f};
  EXPECT_EQ(solve(unlit.scene, o).stats.photons, 100u);
  test::write_file(dir / "neg.mtl", "newmtl cold\nKd 0.5 -0.1 0.2\nKe 1 1 1\n");
  expect_error(test::write_file(dir / "negkd.obj", "mtllib neg.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl cold\nf 1 2 3\n"),
               "Kd must lie in [0, 1]", 2);
  test::write_file(dir / "hotke.mtl", "newmtl sun\nKd 0.5 0.5 0.5\nKe 1 -2 1\n");
  expect_error(
      test::write_file(dir / "negke.obj", "mtllib hotke.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl sun\nf 1 2 3\n"),
      "Ke must be 0 or between", 3);
  test::write_file(dir / "bad.mtl", "newmtl hot\nKd 1.5 0.2 0.2\nKe 1 1 1\n");
  expect_error(test::write_file(dir / "kd.obj", "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl hot\nf 1 2 3\n"),
               "Kd must lie in [0, 1]", 2);
}

// Groups and materials as the OBJ format defines them: a mesh per `g` or `o` group (a bare `g` is
// the default group) and material; each face with the material of the `usemtl` before it, from the
// MTL files read so far; every file an `mtllib` line names is read. What cannot be found is a
// warning naming the line, once.
TEST(Loader, GroupsMaterialsAndLibrariesAsTheFormatSays) {
  auto dir = test::scratch_dir("groups");
  test::write_file(dir / "a.mtl", "newmtl lamp\nKd 0 0 0\nKe 1 1 1\n");
  test::write_file(dir / "b.mtl", "newmtl w\nKd 0.5 0.5 0.5\n");
  LoadResult lr = load_obj(test::write_file(dir / "g.obj",
                                            "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl w\nf 1 2 3\n"  // before any MTL
                                            "mtllib a.mtl b.mtl gone.mtl\ng top  lid\nusemtl lamp\nf 1 3 2\n"
                                            "usemtl nope\nf 1 2 3\nusemtl w\nf 2 1 3\ng\nf 3 2 1\n"
                                            "o the rest\nusemtl nope\nf 3 1 2\n"));
  const Scene& s = lr.scene;
  std::vector<std::string> meshes;
  for (const Mesh& m : s.meshes) meshes.push_back(m.name + "=" + s.materials[s.triangles[m.first_tri].material].name);
  EXPECT_EQ(meshes, (std::vector<std::string>{"mesh0=(default)", "top lid:lamp=lamp", "top lid:(default)=(default)",
                                              "top lid:w=w", "mesh4=w", "the rest=(default)"}));
  EXPECT_EQ(s.emitter_count(), 1u);
  std::vector<std::string> said;
  for (const std::string& w : lr.warnings)
    if (w.find("g.obj:") != std::string::npos) said.push_back(w.substr(w.find("g.obj:")));
  EXPECT_EQ(said, (std::vector<std::string>{"g.obj:4: material 'w' is not defined in any MTL file read so far",
                                            "g.obj:6: material file 'gone.mtl' not found",
                                            "g.obj:10: material 'nope' is not defined in any MTL file read so far",
                                            "g.obj: faces without a material get a grey default (Kd 0.5)"}));
}

TEST(Loader, WarnsOnceAboutIgnoredTermsAndMissingMaterials) {
  auto dir = test::scratch_dir("warn");
  // Tf without a transparent illum model does nothing (MTL specification), so it is not named;
  // a missing map_Kd is its own warning, naming the file.
  test::write_file(dir / "s.mtl",
                   "newmtl lamp\nKd 0 0 0\nKe 1 1 1\nKs 0.5 0.5 0.5\nmap_Kd tex.png\nmap_bump b.png\n"
                   "newmtl shiny\nKd 0.2 0.2 0.2\nKs 1 1 1\nTf 0.5 0.5 0.5\nmap_Kd tex.png\n");
  LoadResult lr = load_obj(test::write_file(dir / "s.obj",
                                            "mtllib s.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl lamp\nf 1 2 3\n"
                                            "usemtl shiny\nf 1 3 2\n"));
  int n = 0, missing = 0;
  for (const auto& w : lr.warnings) {
    if (w.find("ignoring MTL terms") != std::string::npos) {
      ++n;
      EXPECT_NE(w.find("Ks"), std::string::npos);
      EXPECT_NE(w.find("map_bump"), std::string::npos);
      EXPECT_EQ(w.find("Tf"), std::string::npos) << w;
      EXPECT_EQ(w.find("map_Kd"), std::string::npos) << w;
    }
    if (w.find("texture 'tex.png' not found") != std::string::npos) ++missing;
  }
  EXPECT_EQ(n, 1);
  EXPECT_EQ(missing, 1) << "one warning per missing texture";
  EXPECT_EQ(lr.scene.textures.size(), 0u);
  for (const Material& m : lr.scene.materials) {
    EXPECT_EQ(m.kd_map, -1) << m.name << ": Kd is used";
    EXPECT_FALSE(m.transmits()) << m.name;
  }
}

// Fuzzer finds, kept as regressions: each file of fuzz/corpus/regression_* loads (or fails with
// an InputError) and solves without crashing. Files in the harness's split form keep their MTL
// part (after a line "%%MTL"); the others get the harness's MTL.
TEST(Loader, FuzzRegressionsLoadAndSolve) {
  auto dir = test::scratch_dir("fuzzreg");
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::source_dir() + "/fuzz/corpus")) {
    if (e.path().filename().string().rfind("regression_", 0) != 0) continue;
    ++n;
    std::string text = test::slurp(e.path()), mtl = "newmtl lamp\nKd 0.2 0.2 0.2\nKe 3 3 3\nnewmtl w\nKd 0.7 0.6 0.5\n";
    const size_t at_mtl = text.find("\n%%MTL\n"), at_args = text.find("\n%%ARGS\n");
    if (at_mtl != std::string::npos)
      mtl = text.substr(at_mtl + 7, at_args > at_mtl ? at_args - at_mtl - 7 : std::string::npos);
    text = text.substr(0, std::min(at_mtl, at_args));
    const auto sub = dir / e.path().filename();
    std::filesystem::create_directories(sub);
    test::write_file(sub / "f.mtl", mtl);
    const std::string obj = test::write_file(sub / "f.obj", text);
    try {
      LoadResult lr = load_obj(obj);
      Options o;
      o.device = DeviceSpec::parse("cpu");
      o.photons = 200;
      Solution s = solve(lr.scene, o);
      for (const auto& v : s.irradiance) ASSERT_TRUE(std::isfinite(v[0]));
    } catch (const InputError&) {
    }
  }
  EXPECT_GE(n, 1);
}

// Issue 37: a material the diffuse solver reinterprets says how it was read, once: a mirror
// (mostly Ks, illum 5) as its near-black Kd, polished glass (illum 7 with Tf and Ni) as thin glass
// passing Tf with its Ks and refraction dropped; a plain diffuse one says nothing.
TEST(Loader, SaysHowEachReinterpretedMaterialIsRead) {
  auto dir = test::scratch_dir("reading");
  test::write_file(dir / "r.mtl",
                   "newmtl mirror\nKd 0.01 0.01 0.01\nKs 0.95 0.95 0.95\nillum 5\n"
                   "newmtl glass\nKd 0.01 0.01 0.01\nKs 0.3 0.3 0.3\nTf 0.1 0.2 0.3\nNi 1.5\nillum 7\n"
                   "newmtl plain\nKd 0.5 0.5 0.5\nillum 2\n");
  LoadResult lr = load_obj(test::write_file(dir / "r.obj",
                                            "mtllib r.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl mirror\nf 1 2 3\n"
                                            "usemtl glass\nf 1 3 2\nusemtl plain\nf 1 2 3\n"));
  int mirror = 0, glass = 0;
  for (const auto& w : lr.warnings) {
    EXPECT_EQ(w.find("'plain'"), std::string::npos) << w;
    if (w.find("material 'mirror' is read as diffuse with Kd 0.01; its specular Ks 0.95 (illum 5) is dropped, so it "
               "reads near black") != std::string::npos)
      ++mirror;
    if (w.find("material 'glass' is read as thin glass: (0.1, 0.2, 0.3) passes straight through (Tf with illum 7)") !=
            std::string::npos &&
        w.find("refraction are dropped") != std::string::npos)
      ++glass;
  }
  EXPECT_EQ(mirror, 1);
  EXPECT_EQ(glass, 1);
}
