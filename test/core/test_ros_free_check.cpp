// The build guard that keeps the core ROS-free: it passes on the real core and fails on a file that includes ROS.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {
int runCheck(const std::string& dirs) {
  const std::string cmd = std::string(CA_CMAKE_COMMAND) + " \"-DDIRS=" + dirs + "\" -P " + CA_PACKAGE_DIR +
                          "/cmake/check_ros_free.cmake > /dev/null 2>&1";
  return std::system(cmd.c_str());
}
}  // namespace

TEST(RosFreeCheck, RealCorePasses) {
  EXPECT_EQ(runCheck(std::string(CA_PACKAGE_DIR) + "/include/continuum_avoidance/core|" + CA_PACKAGE_DIR + "/src/core"), 0);
}

TEST(RosFreeCheck, RosIncludeFailsTheBuild) {
  namespace fs = std::filesystem;
  for (const std::string line : {"#include <ros/ros.h>", "#include \"geometry_msgs/Point.h\"", "#  include <tf2_ros/buffer.h>",
                                 "void f() { ros::Time::now(); }", "#include <continuum_avoidance/ros/conversions.h>"}) {
    const fs::path dir = fs::path(::testing::TempDir()) / "ros_free_check";
    fs::create_directories(dir);
    std::ofstream(dir / "bad.cpp") << "#include <cmath>\n" << line << "\n";
    EXPECT_NE(runCheck(dir.string()), 0) << line;
    fs::remove_all(dir);
  }
}
