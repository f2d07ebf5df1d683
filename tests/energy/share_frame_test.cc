// Energy::ShareFrame: an energy on a shared frame evaluates exactly as one given the frame by
// SetFrame, and keeps it while the source moves on to another frame.
#include <gtest/gtest.h>

#include "gausshand/energy/energy.h"
#include "tracker/testing.h"

namespace gausshand {
namespace {

TEST(EnergyShareFrame, EvaluatesAsSetFrameDoes) {
  for (bool iso : {true, false}) {
    const testing::RenderedScene s = testing::MakeRenderedScene(iso);
    ASSERT_TRUE(s.ok);
    EnergyOptions o;
    Energy source(s.model, o);
    source.SetFrame(s.camera, s.image, s.segmentation);
    // Another model size and another coverage weight, as the online scale's energies have.
    o.coverage_weight *= 0.5;
    const HandModel larger = ScaleModel(s.model, 1.05);
    Energy shared(larger, o), own(larger, o);
    shared.ShareFrame(source);
    own.SetFrame(s.camera, s.image, s.segmentation);
    Dofs pose = s.truth;
    pose[6] += 0.2;
    Dofs g_shared, g_own;
    EnergyTerms t_shared, t_own;
    const double e_shared = shared.Evaluate(pose, &s.truth, &g_shared, &t_shared);
    const double e_own = own.Evaluate(pose, &s.truth, &g_own, &t_own);
    EXPECT_EQ(e_shared, e_own) << (iso ? "SoG" : "SAG");
    EXPECT_EQ(g_shared, g_own);
    EXPECT_EQ(t_shared.pairs, t_own.pairs);
    EXPECT_GT(t_shared.pairs, 0);
    EXPECT_EQ(shared.SilhouetteDistance(3.0, 4.0, nullptr), own.SilhouetteDistance(3.0, 4.0, nullptr));

    // The source moves to another frame (no hand: an empty segmentation); the sharing
    // energy still has the first one.
    const ImageGaussians empty;
    source.SetFrame(s.camera, empty, HandSegmentation());
    EXPECT_EQ(shared.Evaluate(pose, &s.truth, nullptr, nullptr), e_own);
  }
}

}  // namespace
}  // namespace gausshand
