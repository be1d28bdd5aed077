// The return to neutral through the shipped linear map: it starts exactly at the reference the
// orthosis followed, ends at Q(neutral) at rest, and its velocity and acceleration are those of
// its positions (the controllers' feedforward stays consistent).
#include "engine/force/return_to_neutral.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/trajectory/linear_kinematic_map.hpp"

namespace dorsa::engine {
namespace {

const LinearKinematicMap& map() {
  static const LinearKinematicMap m =
      *load_linear_kinematic_map(std::string(DORSA_SOURCE_DIR) + "/models/" +
                                 std::string(kKinematicMapFileName))
           .value;
  return m;
}

TEST(ReturnToNeutral, StartsOnTheFollowedReferenceAndEndsAtNeutralAtRest) {
  const TrunkPosture from{30.0, -5.0, 8.0};
  JointVector followed = map().joints_deg(from);
  followed[3] += 0.4;  // a yield's linearized residual
  ReturnToNeutral back;
  const double d = ReturnToNeutral::duration_for(from, 4.0, 2.0);
  EXPECT_NEAR(d, 1.875 * 30.0 / 4.0, 1e-12);
  back.begin(map(), from, followed, d);
  JointVector p, v, a;
  back.sample(0.0, p, v, a);
  EXPECT_LT((p - followed).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(v.cwiseAbs().maxCoeff(), 1e-9);
  back.sample(d, p, v, a);
  EXPECT_LT((p - map().joints_deg(kNeutral)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(v.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_TRUE(back.done(d));
  EXPECT_FALSE(back.done(0.5 * d));

  // Velocity and acceleration against differences of the positions; the peak speed on the
  // farthest axis's joints is the asked one.
  const double h = 1e-4;
  for (double t = 0.1; t < d; t += 0.37) {
    JointVector p0, p1, p2, v1, a1, dummy_v, dummy_a;
    back.sample(t - h, p0, dummy_v, dummy_a);
    back.sample(t, p1, v1, a1);
    back.sample(t + h, p2, dummy_v, dummy_a);
    EXPECT_LT(((p2 - p0) / (2 * h) - v1).cwiseAbs().maxCoeff(), 1e-4) << "t = " << t;
    EXPECT_LT(((p2 - 2 * p1 + p0) / (h * h) - a1).cwiseAbs().maxCoeff(), 1e-2) << "t = " << t;
  }
}

TEST(ReturnToNeutral, ANearbyPostureTakesTheMinimumTime) {
  EXPECT_EQ(ReturnToNeutral::duration_for({1.0, 0.0, 0.0}, 4.0, 2.0), 2.0);
}

}  // namespace
}  // namespace dorsa::engine
