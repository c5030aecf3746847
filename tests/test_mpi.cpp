// tpde-cl under mpirun (built only with MPI): `mpirun -np 2` against the single-process run with
// as many passes, on the six-mesh furnace (exact answer 2 pi, checked by the accuracy tests). Rank
// r runs passes r, r + 2, ... and rank 0 adds every pass's sums in pass order, the additions one
// process makes, so the PLYs must be equal byte for byte: the tolerance is zero (a different
// summation order would show as differences near 1e-7 relative, the float sums' rounding). Also
// with an uneven split (3 passes on 2 ranks), the photon map, and --target-error, whose ranks
// agree after each round. A bad scene and a scene without light fail the run with their message,
// a non-zero status and no output. No test depends on how long anything takes.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "test_util.h"
#include "testkit/scene_gen.h"

using namespace tpde;

namespace {

namespace fs = std::filesystem;

// tpde-cl on `ranks` processes under mpirun (root allowed, more ranks than cores allowed; the
// shared-memory transport without the kernel's cross-memory attach, which containers forbid).
test::CliOutcome mpirun(int ranks, const std::string& args) {
  return test::run_shell("OMPI_MCA_btl_vader_single_copy_mechanism=none " + std::string(TPDE_MPIRUN) +
                         " --allow-run-as-root --oversubscribe -np " + std::to_string(ranks) + " " + TPDE_CLI + " " +
                         args);
}

std::string furnace(const fs::path& dir) {
  FurnaceBox fb;
  fb.six_meshes = true;
  const std::string obj = (dir / "box.obj").string();
  write_furnace_box(obj, fb);
  return obj;
}

const std::string kRun = "--device cpu --threads 1 --photons 100000 --radius 0.1 ";

// The shared run against the single-process run of `passes` passes (same other options).
void expect_same(const std::string& name, int ranks, const std::string& shared_opts, const std::string& single_opts) {
  const fs::path dir = test::scratch_dir(name);
  const std::string obj = furnace(dir);
  const auto a = mpirun(ranks, kRun + shared_opts + " -o " + (dir / "mpi.ply").string() + " --stats " +
                                   (dir / "mpi.json").string() + " " + obj);
  ASSERT_EQ(a.status, 0) << a.output;
  const auto b = test::run_cli(kRun + single_opts + " -o " + (dir / "one.ply").string() + " --stats " +
                               (dir / "one.json").string() + " " + obj);
  ASSERT_EQ(b.status, 0) << b.output;
  const std::string pa = test::slurp(dir / "mpi.ply"), pb = test::slurp(dir / "one.ply");
  ASSERT_GT(pa.size(), 1000u);
  EXPECT_TRUE(pa == pb) << "the PLYs differ";
  const auto sa = nlohmann::json::parse(test::slurp(dir / "mpi.json"));
  const auto sb = nlohmann::json::parse(test::slurp(dir / "one.json"));
  EXPECT_EQ(sa["ranks"], ranks);
  EXPECT_EQ(sb["ranks"], 1);
  EXPECT_EQ(sa["rank_trace_seconds"].size(), size_t(ranks));
  for (const char* k : {"photons", "segments", "passes", "rounds", "hits", "candidates", "binned_rays",
                        "local_segments", "escaped_segments"})
    EXPECT_EQ(sa[k], sb[k]) << k;
  // Rank 0 alone prints: one summary line.
  EXPECT_EQ(a.output.find("wrote"), a.output.rfind("wrote")) << a.output;
}

}  // namespace

TEST(Mpi, TwoRanksEqualTwoPassesBitForBit) { expect_same("mpi-two", 2, "", "--passes 2"); }

TEST(Mpi, ThreePassesOnTwoRanksEqualThreePasses) { expect_same("mpi-three", 2, "--passes 3", "--passes 3"); }

// Each light group's sums travel beside the total's: the same groups, bit for bit.
TEST(Mpi, LightGroupsOnTwoRanksEqualTwoPasses) {
  expect_same("mpi-groups", 2, "--groups emitters", "--groups emitters --passes 2");
}

// The direction sums (--sh) travel too, beside the light groups' (which have none).
TEST(Mpi, SphericalHarmonicsOnTwoRanksEqualTwoPasses) {
  expect_same("mpi-sh", 2, "--sh --groups emitters", "--sh --groups emitters --passes 2");
}

TEST(Mpi, PhotonMapOnTwoRanksEqualsTwoPasses) {
  expect_same("mpi-pm", 2, "--estimator photonmap", "--estimator photonmap --passes 2");
}

// The ranks agree after each round: the same rounds, the same bits, as one process.
TEST(Mpi, TargetErrorOnTwoRanksStopsAtTheSameRound) {
  expect_same("mpi-target", 2, "--target-error 0.05", "--target-error 0.05 --passes 2");
}

TEST(Mpi, BadInputFailsTheRunWithItsMessageAndNoOutput) {
  const fs::path dir = test::scratch_dir("mpi-bad");
  // Every rank loads the scene and fails alike: rank 0 prints the message once.
  const std::string bad = test::write_file(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\n\nf 1 2 9\n");
  const auto r = mpirun(2, kRun + "-o " + (dir / "bad.ply").string() + " " + bad);
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("bad.obj:6: vertex index 9 out of range"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("vertex index"), r.output.rfind("vertex index")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad.ply"));
  // A scene without light fails inside the shared solve: each rank prints and the run is aborted.
  const std::string dark = test::write_file(dir / "dark.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const auto d = mpirun(2, kRun + "-o " + (dir / "dark.ply").string() + " " + dark);
  EXPECT_NE(d.status, 0) << d.output;
  EXPECT_NE(d.output.find("no emitter"), std::string::npos) << d.output;
  EXPECT_FALSE(fs::exists(dir / "dark.ply"));
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().extension(), ".obj") << e.path();
}
