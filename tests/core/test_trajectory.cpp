// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "lara/core/atomic_file.hpp"
#include "lara/core/trajectory.hpp"

using namespace lara;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
bool exists(const std::string& path) { return std::ifstream(path).good(); }
}  // namespace

TEST_CASE("trajectory recorder stores a trial and writes it as CSV", "[unit]") {
  const BoxSpace x(Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1), {"p", "v"});
  const BoxSpace u(Eigen::VectorXd::Constant(1, -1), Eigen::VectorXd::Constant(1, 1), {"u"});
  TrajectoryRecorder rec;
  rec.begin(x, x, u);
  rec.record_start(Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(1.0, 0.0));
  rec.record_step(Eigen::VectorXd::Constant(1, -0.5), -0.25, Eigen::Vector2d(0.5, -0.5),
                  Eigen::Vector2d(0.5, -0.5));
  REQUIRE(rec.steps() == 1);
  CHECK(rec.states().rows() == 2);
  CHECK(rec.states()(1, 1) == -0.5);
  CHECK(rec.actions()(0, 0) == -0.5);
  CHECK(rec.reward(0) == -0.25);
  CHECK_THROWS_AS(rec.action(1), std::invalid_argument);

  const std::string path = "lara_test_trajectory.csv";
  rec.write_csv(path);
  CHECK(slurp(path) == "t,p,v,z_p,z_v,u,reward\n0,1,0,1,0,-0.5,-0.25\n1,0.5,-0.5,0.5,-0.5,,\n");
  std::remove(path.c_str());
}

TEST_CASE("atomic write leaves the old file when the writer fails", "[unit]") {
  const std::string path = "lara_test_atomic.txt";
  write_text_atomic(path, "first\n");
  CHECK_THROWS_WITH(write_file_atomic(path,
                                      [](std::ostream& out) {
                                        out << "half";
                                        throw std::runtime_error("writer failed");
                                      }),
                    "writer failed");
  CHECK(slurp(path) == "first\n");
  // No temporary file is left behind.
  for (const auto& entry : std::filesystem::directory_iterator(".")) {
    CHECK(entry.path().filename().string().rfind(path + ".tmp.", 0) == std::string::npos);
  }
  CHECK_THROWS_WITH(write_text_atomic("no-such-dir/x.txt", "y"),
                    Catch::Matchers::Contains("cannot write 'no-such-dir/x.txt': cannot create its temporary file: "
                                              "No such file"));
  std::remove(path.c_str());
}
