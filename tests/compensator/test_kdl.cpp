// FK cross-check against KDL on >= 1000 random configurations of both shipped robots.
#include "pa10/compensator/kinematics.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>

using namespace pa10;

namespace {
KDL::Chain to_kdl(const ParamVector& p) {
  KDL::Chain c;
  const double r = p[3], pi = p[4], y = p[5];  // base roll, pitch, yaw
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None),
                            KDL::Frame(KDL::Rotation::RPY(r, pi, y),
                                       KDL::Vector(p[0], p[1], p[2]))));
  for (int j = 0; j < kNumJoints; ++j) {
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                              KDL::Frame::DH(p[test::pa10_chain().joint_param(j, "a")], p[test::pa10_chain().joint_param(j, "alpha")],
                                             p[test::pa10_chain().joint_param(j, "d")], p[test::pa10_chain().joint_param(j, "theta")])));
  }
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None),
                            KDL::Frame(KDL::Vector(p[34], p[35], p[36]))));
  return c;
}
}  // namespace

TEST_CASE("FK agrees with KDL on 1000 random configurations of each shipped robot", "[kdl]") {
  std::mt19937 rng(7);
  for (const auto& r : {test::pa10_robot(), test::motoman_robot()}) {
    for (int variant = 0; variant < 2; ++variant) {
      const ParamVector p = variant == 0 ? r.nominal_parameters()
                                         : test::perturbed(r.nominal_parameters(), rng, false, r.structure());
      const KinematicModel m(r.structure(), p);
      const KDL::Chain chain = to_kdl(p);
      KDL::ChainFkSolverPos_recursive fk(chain);
      double worst = 0.0;
      for (int k = 0; k < 1000; ++k) {
        const Vector7d q = test::random_joints(r, rng);
        KDL::JntArray jq(kNumJoints);
        for (int j = 0; j < kNumJoints; ++j) jq(j) = q[j];
        KDL::Frame f;
        REQUIRE(fk.JntToCart(jq, f) >= 0);
        const Vector3d kdl(f.p.x(), f.p.y(), f.p.z());
        worst = std::max(worst, (kdl - m.position(q)).norm());
      }
      INFO(r.name << (variant ? " perturbed" : " nominal") << ": worst |FK - KDL| = " << worst << " m");
      CHECK(worst < 1e-9);
    }
  }
}
