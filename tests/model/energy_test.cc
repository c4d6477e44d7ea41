#include "uavsec/model/energy.h"

#include <gtest/gtest.h>

namespace uavsec {
namespace {

// Reference values: Zeng, Xu and Zhang, "Energy minimization for wireless communication with
// rotary-wing UAV", IEEE TWC 2019, Section II and Fig. 3, for the parameters of the paper.
class EnergyTest : public ::testing::Test {
 protected:
  Rotorcraft uav = MakeScenario({}).uav;
};

TEST_F(EnergyTest, HoverPower) {
  EXPECT_NEAR(HoverPowerW(uav), 168.484, 1e-9);
  EXPECT_NEAR(PropulsionPowerW(uav, 0.0), 168.484, 1e-9);
}

TEST_F(EnergyTest, MinimumPowerSpeed) {
  EXPECT_NEAR(MinPowerSpeedMps(uav), 10.21, 0.01);
  EXPECT_NEAR(PropulsionPowerW(uav, MinPowerSpeedMps(uav)), 126.0, 0.05);
}

TEST_F(EnergyTest, MaximumRangeSpeed) {
  const double v = MaxRangeSpeedMps(uav);
  EXPECT_NEAR(v, 18.30, 0.01);
  EXPECT_NEAR(PropulsionPowerW(uav, v) / v, 8.83, 0.005);
}

// The stable form of the induced factor keeps its high-speed asymptote v0/v (no cancellation).
TEST_F(EnergyTest, InducedFactorHighSpeedAsymptote) {
  for (double v : {1e3, 1e5, 1e7}) {
    EXPECT_NEAR(InducedFactor(uav, v) * v / uav.hover_induced_velocity_mps, 1.0, 1e-6) << v;
  }
  EXPECT_DOUBLE_EQ(InducedFactor(uav, 0.0), 1.0);
}

}  // namespace
}  // namespace uavsec
