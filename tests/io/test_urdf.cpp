// export-urdf: the URDF passes urdfdom's parser (check_urdf) and, parsed independently by ROS's
// kdl_parser into a KDL tree, gives the calibrated geometric FK to 1e-9 m over 1000 postures.
#include "pa10/calib/pipeline.hpp"
#include "pa10/io/robot_io.hpp"
#include "pa10/calib/urdf.hpp"
#include "pa10/compensator/kinematics.hpp"
#include "pa10/vcan/twin.hpp"
#include "test_util.hpp"

#include <catch2/catch.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <random>

using namespace pa10;

TEST_CASE("export-urdf: check_urdf accepts it, KDL from the URDF equals the calibrated geometric FK", "[urdf]") {
  const auto cfg = vcan::load_twin_config(test::source_path("twins/default.yaml"));
  const vcan::DigitalTwin twin(io::load_robot_yaml(cfg.robot_path), cfg);
  const auto m = vcan::measure_teaching_grid(twin, 1);
  for (const char* method : {"geometric", "method1"}) {
    DYNAMIC_SECTION(method) {
      calib::CalibrateOptions o;
      o.method = method;
      const auto cal = calib::calibrate(twin.nominal(), m, o);
      const std::string path = "/tmp/pa10_urdf_" + std::to_string(::getpid()) + ".urdf";
      {
        std::ofstream f(path);
        f << calib::export_urdf(cal);
      }
      // urdfdom's own checker (Debian liburdfdom-tools).
      REQUIRE(std::system(("check_urdf " + path + " > " + path + ".log 2>&1").c_str()) == 0);
      // ROS's kdl_parser (Debian libkdl-parser-dev): an implementation nobody here wrote.
      KDL::Tree tree;
      REQUIRE(kdl_parser::treeFromFile(path, tree));
      KDL::Chain chain;
      REQUIRE(tree.getChain("tracker", "reflector", chain));
      REQUIRE(chain.getNrOfJoints() == kNumJoints);
      KDL::ChainFkSolverPos_recursive fk(chain);
      // The geometric part of the calibration (a URDF cannot hold Method I's terms).
      const KinematicModel model = cal.model().geometric();
      std::mt19937_64 rng(7);
      double worst = 0;
      for (int k = 0; k < 1000; ++k) {
        JointVector q(kNumJoints);
        KDL::JntArray qk(kNumJoints);
        for (int j = 0; j < kNumJoints; ++j) {
          const auto& jd = cal.robot.joints[static_cast<std::size_t>(j)];
          q[j] = std::uniform_real_distribution<double>(jd.lower_rad, jd.upper_rad)(rng);
          qk(static_cast<unsigned>(j)) = q[j];
        }
        KDL::Frame f;
        REQUIRE(fk.JntToCart(qk, f) >= 0);
        const Vector3d p(f.p.x(), f.p.y(), f.p.z());
        worst = std::max(worst, (p - model.position(q)).norm());
      }
      INFO("largest difference " << worst << " m over 1000 postures");
      CHECK(worst < 1e-9);
      std::remove(path.c_str());
      std::remove((path + ".log").c_str());
    }
  }
}
