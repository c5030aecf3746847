// tpde-cl's switches mapped onto the library's settings: each --no-* switch, --one-sided,
// --two-sided-emitters, --radius-rule, --crease-angle, --threads and the tuning counts changes
// exactly the setting it names, to the value it names, and no other (a switch wired to the wrong
// field, or to two, fails here; the oracle is the table below, not the parser).
#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <string>
#include <vector>

#include "apps/cli_options.h"

using namespace tpde;

namespace {

cli::Command parsed(const std::vector<std::string>& flags) {
  cli::Command cmd;
  cli::parse_flags(flags, cmd);
  return cmd;
}

// Every setting a solve flag can reach, by name, with its equality.
struct Field {
  const char* name;
  std::function<bool(const cli::Command&, const cli::Command&)> same;
};

#define TPDE_FIELD(f)                                                                       \
  Field {                                                                                   \
#f, [](const cli::Command& a, const cli::Command& b) { return a.solve.f == b.solve.f; } \
  }

const std::vector<Field>& fields() {
  static const std::vector<Field> all{
      TPDE_FIELD(device),
      TPDE_FIELD(estimator),
      TPDE_FIELD(photons),
      TPDE_FIELD(radius),
      TPDE_FIELD(radius_rule),
      TPDE_FIELD(seed),
      TPDE_FIELD(sampler),
      TPDE_FIELD(passes),
      TPDE_FIELD(replicates),
      TPDE_FIELD(target_error),
      TPDE_FIELD(time_limit),
      TPDE_FIELD(max_edge),
      TPDE_FIELD(refine),
      TPDE_FIELD(max_vertices),
      TPDE_FIELD(crease_degrees),
      TPDE_FIELD(max_bounces),
      TPDE_FIELD(direct),
      TPDE_FIELD(direct_samples),
      TPDE_FIELD(plucker),
      TPDE_FIELD(patches_per_face),
      TPDE_FIELD(slabs),
      TPDE_FIELD(tile_size),
      TPDE_FIELD(memory),
      TPDE_FIELD(concave_fix),
      TPDE_FIELD(boundary_fix),
      TPDE_FIELD(crease_fix),
      TPDE_FIELD(moment_fit),
      TPDE_FIELD(contact_split),
      TPDE_FIELD(one_sided),
      TPDE_FIELD(two_sided_emitters),
      TPDE_FIELD(progress),
      TPDE_FIELD(skip_convex_second_hits),
      TPDE_FIELD(grey_one_channel),
      TPDE_FIELD(sky),
      TPDE_FIELD(up),
      Field{"sun", [](const cli::Command& a,
                      const cli::Command& b) { return a.solve.sun.has_value() == b.solve.sun.has_value(); }},
      Field{"threads", [](const cli::Command& a, const cli::Command& b) { return a.threads == b.threads; }},
  };
  return all;
}
#undef TPDE_FIELD

struct Mapping {
  std::vector<std::string> flags;
  std::set<std::string> changes;                   // the settings that must differ from no flags
  std::function<bool(const cli::Command&)> value;  // and the value they must take
};

}  // namespace

TEST(CliMapping, EachSwitchSetsItsOwnSettingAndNoOther) {
  const cli::Command base = parsed({});
  const std::vector<Mapping> table{
      {{"--no-concave-fix"}, {"concave_fix"}, [](const cli::Command& c) { return !c.solve.concave_fix; }},
      {{"--no-boundary-fix"}, {"boundary_fix"}, [](const cli::Command& c) { return !c.solve.boundary_fix; }},
      {{"--no-crease-fix"}, {"crease_fix"}, [](const cli::Command& c) { return !c.solve.crease_fix; }},
      {{"--moment-fit"}, {"moment_fit"}, [](const cli::Command& c) { return c.solve.moment_fit; }},
      {{"--no-contact-split"}, {"contact_split"}, [](const cli::Command& c) { return !c.solve.contact_split; }},
      {{"--one-sided"}, {"one_sided"}, [](const cli::Command& c) { return c.solve.one_sided; }},
      {{"--two-sided-emitters"},
       {"two_sided_emitters"},
       [](const cli::Command& c) { return c.solve.two_sided_emitters; }},
      {{"--radius-rule", "pilot"},
       {"radius_rule"},
       [](const cli::Command& c) { return c.solve.radius_rule == RadiusRule::Pilot; }},
      {{"--crease-angle", "12.5"},
       {"crease_degrees"},
       [](const cli::Command& c) { return c.solve.crease_degrees == 12.5; }},
      {{"--threads", "3"}, {"threads"}, [](const cli::Command& c) { return c.threads == 3; }},
      {{"--max-bounces", "7"}, {"max_bounces"}, [](const cli::Command& c) { return c.solve.max_bounces == 7u; }},
      {{"--max-vertices", "1234"},
       {"max_vertices"},
       [](const cli::Command& c) { return c.solve.max_vertices == 1234u; }},
      {{"--slabs", "5"}, {"slabs"}, [](const cli::Command& c) { return c.solve.slabs == 5; }},
      {{"--patches", "6"}, {"patches_per_face"}, [](const cli::Command& c) { return c.solve.patches_per_face == 6; }},
      {{"--tile-size", "17"}, {"tile_size"}, [](const cli::Command& c) { return c.solve.tile_size == 17; }},
      {{"--direct", "photons"}, {"direct"}, [](const cli::Command& c) { return c.solve.direct == Direct::Photons; }},
      {{"--pretest", "plucker"}, {"plucker"}, [](const cli::Command& c) { return c.solve.plucker; }},
      {{"--sampler", "random"}, {"sampler"}, [](const cli::Command& c) { return c.solve.sampler == Sampler::Random; }},
      {{"--estimator", "photonmap"},
       {"estimator"},
       [](const cli::Command& c) { return c.solve.estimator == EstimatorKind::PhotonMap; }},
      {{"--sky", "2", "--up", "0,0,3"},
       {"sky", "up"},
       [](const cli::Command& c) {
         // --up is a direction: normalised or kept as given, it must point along +z.
         const auto& u = c.solve.up;
         return c.solve.sky == std::array<float, 3>{2.f, 2.f, 2.f} && u[0] == 0.f && u[1] == 0.f && u[2] > 0.f;
       }},
  };
  for (const Mapping& m : table) {
    std::string said;
    for (const std::string& f : m.flags) said += f + " ";
    const cli::Command c = parsed(m.flags);
    for (const Field& f : fields()) {
      const bool changed = !f.same(c, base);
      EXPECT_EQ(changed, m.changes.count(f.name) == 1) << said << "and " << f.name;
    }
    EXPECT_TRUE(m.value(c)) << said << "sets the wrong value";
  }
  // Every --no-* switch together turns off every correction at once, the mapping not order-bound.
  const cli::Command all = parsed({"--no-contact-split", "--no-crease-fix", "--no-boundary-fix", "--no-concave-fix"});
  EXPECT_FALSE(all.solve.concave_fix || all.solve.boundary_fix || all.solve.crease_fix || all.solve.moment_fit ||
               all.solve.contact_split);
  EXPECT_EQ(parsed({"--radius-rule", "sphere"}).solve.radius_rule, RadiusRule::Sphere);
  EXPECT_EQ(base.threads, 0) << "no --threads: all cores";
}

// The image's switches reach the render: --image-quantity irradiance shows E/pi, and the sky the
// render draws beyond the scene is the solve's --sky about its --up.
TEST(CliMapping, ImageSwitchesReachTheRender) {
  const cli::Command base = parsed({});
  using Q = RenderOptions::Quantity;
  EXPECT_EQ(base.render.quantity, Q::Radiosity);
  EXPECT_EQ(parsed({"--image-quantity", "irradiance"}).render.quantity, Q::Irradiance);
  EXPECT_EQ(parsed({"--image-quantity", "radiosity"}).render.quantity, Q::Radiosity);
  EXPECT_EQ(parsed({"--image-quantity", "direction", "--sh"}).render.quantity, Q::Direction);
  const cli::Command sky = parsed({"--sky", "0.25,0.5,0.75", "--up", "1,0,0"});
  EXPECT_EQ(sky.render.sky, sky.solve.sky);
  EXPECT_EQ(sky.render.up, sky.solve.up);
  EXPECT_GT(sky.render.up[0], 0.f);
  EXPECT_EQ(sky.render.up[1], 0.f);
}
