// The progress lines' place in the whole run (common/run_eta.h): during the passes, the time left
// in all of them, not the current phase's alone, and whether the refinement follows; during the
// refinement, the vertices added so far; outside a solve, nothing.
#include <gtest/gtest.h>

#include "common/run_eta.h"

using namespace tpde;

TEST(RunEta, PassesCountTheOnesStillToComeAndSayTheRefinementFollows) {
  RunEta eta;
  EXPECT_EQ(eta.after(1.0), "");  // no solve under way
  eta.begin(4, true);
  EXPECT_EQ(eta.after(0.5), "");  // no pass timed yet
  eta.pass_done(1.0);
  // The second pass under way, its phase 1 s from its end: then two more at the mean of 1 s. (The
  // phase's figure is given as large as the mean pass, which the time since the pass began
  // could only lower, so the test does not depend on the clock.)
  EXPECT_EQ(eta.after(1.0), " · 3 s to the refinement");
  eta.pass_done(1.0), eta.pass_done(1.0);
  EXPECT_EQ(eta.after(1.0), " · 1 s to the refinement");
  EXPECT_EQ(eta.after(5.0), " · 5 s to the refinement");  // the phase's own figure, when larger
  eta.pass_done(1.0);
  eta.refinement_begins();
  EXPECT_EQ(eta.after(0.0), "");
  eta.round_done(125);
  eta.round_done(322);
  EXPECT_EQ(eta.after(0.0), " · 447 vertices added so far");
  eta.end();
  EXPECT_EQ(eta.after(0.0), "");
}

TEST(RunEta, WithoutRefinementTheLastPassEndsTheRunAndRoundsOfUnknownCountSayNothing) {
  RunEta eta;
  eta.begin(3, false);
  eta.pass_done(2.0);
  EXPECT_EQ(eta.after(2.0), " · run: about 4 s left");
  eta.begin(0, false);  // --target-error: how many rounds is not known
  eta.pass_done(2.0);
  EXPECT_EQ(eta.after(0.0), "");
}
