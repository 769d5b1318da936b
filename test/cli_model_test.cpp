// `kinect3d reconstruct | evaluate | experiment` as a batch user runs them: the model files (OBJ + MTL with
// vertex colours), the report's per-stage timings and peak memory, the evaluation's alignment and the
// experiment's tables and plots.
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <pcl/PolygonMesh.h>
#include <pcl/io/ply_io.h>
#include <nlohmann/json.hpp>

#include "kinect3d_test/run_cli.h"
#include "kinect3d_test/shared_data.h"

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// A 12-view scan of the built-in box, reconstructed once for the tests below.
const std::string& reconstructedBox() {
  static const std::string dir = [] {
    const std::string d = kinect3d_test::scratchDir("cli_model");
    const auto sim = kinect3d_test::runCli("simulate --object box --views 12 --out " + d + "/scan");
    EXPECT_EQ(sim.status, 0) << sim.output;
    return d;
  }();
  return dir;
}

}  // namespace

TEST(CliReconstruct, WritesAColouredObjAndReportsStageTimesAndPeakMemory) {
  const std::string dir = reconstructedBox();
  const auto r = kinect3d_test::runCli("reconstruct " + dir + "/scan --out " + dir + "/model --formats ply,obj");
  ASSERT_EQ(r.status, 0) << r.output;
  // Not a terminal: plain per-view lines, no bar redrawn with carriage returns.
  EXPECT_NE(r.output.find("view   0: registered"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos);
  EXPECT_NE(r.output.find("peak memory"), std::string::npos) << r.output;

  const auto report = nlohmann::json::parse(slurp(dir + "/model/report.json"));
  for (const char* stage :
       {"registration", "alignment", "sampling", "fusion", "mls", "meshing", "color", "write", "total"}) {
    ASSERT_TRUE(report["milliseconds"].contains(stage)) << stage << " missing: " << report["milliseconds"].dump();
    EXPECT_GE(report["milliseconds"][stage].get<double>(), 0.0) << stage;
  }
  EXPECT_GT(report["milliseconds"]["total"].get<double>(), report["milliseconds"]["registration"].get<double>());
  EXPECT_GT(report["peak_rss_mb"].get<double>(), 20.0);
  const auto& color = report["model"]["color"];
  EXPECT_EQ(color["mode"], "blend");
  const size_t mesh_vertices = report["model"]["mesh_quality"]["vertices"].get<size_t>();
  EXPECT_GT(color["coloured_vertices"].get<double>(), 0.95 * mesh_vertices);
  EXPECT_GT(color["mean_views"].get<double>(), 1.5);

  // The OBJ carries the vertex colours (v x y z r g b) and names its material file, which exists.
  const std::string obj = slurp(dir + "/model/model.obj");
  EXPECT_NE(obj.find("mtllib model.mtl"), std::string::npos);
  std::istringstream lines(obj);
  size_t vertices = 0, faces = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("v ", 0) == 0) {
      std::istringstream v(line.substr(2));
      double x[6];
      int n = 0;
      while (n < 6 && v >> x[n]) ++n;
      ASSERT_EQ(n, 6) << line;
      for (int c = 3; c < 6; ++c) ASSERT_TRUE(x[c] >= 0.0 && x[c] <= 1.0) << line;
      ++vertices;
    } else if (line.rfind("f ", 0) == 0) {
      ++faces;
    }
  }
  EXPECT_EQ(vertices, mesh_vertices);
  EXPECT_EQ(faces, report["model"]["triangles"].get<size_t>());
  EXPECT_NE(slurp(dir + "/model/model.mtl").find("newmtl model"), std::string::npos);
  pcl::PolygonMesh ply;
  ASSERT_GE(pcl::io::loadPLYFile(dir + "/model/model.ply", ply), 0);
  EXPECT_EQ(ply.polygons.size(), faces);
}

TEST(CliReconstruct, AnUnknownColourModeIsAClearError) {
  const auto r = kinect3d_test::runCli("reconstruct " + reconstructedBox() + "/scan --out /tmp/never --color median");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("colour mode 'median'"), std::string::npos) << r.output;
}

TEST(CliEvaluate, TheSelfTestAlignsDisplacedSubsetsBackToNearZero) {
  const std::string dir = kinect3d_test::scratchDir("cli_evaluate");
  // The mug: its handle leaves geometry-only alignment one answer.
  const auto r = kinect3d_test::runCli("evaluate --self-test --objects mug --trials 1 --json " + dir + "/t31.json");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto t = nlohmann::json::parse(slurp(dir + "/t31.json"));
  ASSERT_EQ(t["rows"].size(), 1u);
  for (const auto& row : t["rows"]) {
    EXPECT_LT(row["ratio_to_spacing"].get<double>(), 0.05) << row.dump();
    // The thesis' protocol (two independent subsets) is a fraction of the spacing, not ~0.
    EXPECT_GT(row["rmse_subset_vs_subset_mm"].get<double>(), row["rmse_subset_vs_cloud_mm"].get<double>());
  }
}

TEST(CliEvaluate, AModelAgainstItsReferenceAndBadInput) {
  const std::string dir = reconstructedBox();
  if (!std::ifstream(dir + "/model/model.ply")) {
    ASSERT_EQ(kinect3d_test::runCli("reconstruct " + dir + "/scan --out " + dir + "/model").status, 0);
  }
  const auto same_frame =
      kinect3d_test::runCli("evaluate --model " + dir + "/model/model.ply --reference " + dir +
                            "/scan/reference.ply --align false --trials 2 --json " + dir + "/eval.json");
  ASSERT_EQ(same_frame.status, 0) << same_frame.output;
  const auto e = nlohmann::json::parse(slurp(dir + "/eval.json"));
  EXPECT_LT(e["rmse_mm"].get<double>(), 3.0);
  EXPECT_GT(e["fscores"][1]["fscore"].get<double>(), 0.5);
  EXPECT_NE(same_frame.output.find("F-score @ 2.0 mm"), std::string::npos);

  const auto missing =
      kinect3d_test::runCli("evaluate --model " + dir + "/nothing.ply --reference " + dir + "/scan/reference.ply");
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.output.find("nothing.ply: file not found"), std::string::npos) << missing.output;
}

TEST(CliExperiment, WritesTheTablesAPlotAndJson) {
  const std::string dir = kinect3d_test::scratchDir("cli_experiment");
  const auto r = kinect3d_test::runCli(
      "experiment --objects box --views 12 --sensor kinect1 --tables 3-2 --true-poses --converged-deg 0.001 "
      "--diverged-deg 1.5 --json " +
      dir + "/e.json --markdown " + dir + "/e.md --plots " + dir + "/plots");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string md = slurp(dir + "/e.md");
  EXPECT_NE(md.find("**Table 3-2**"), std::string::npos) << md;
  EXPECT_TRUE(std::ifstream(dir + "/plots/rmse_vs_views_kinect1.png").good());
  const auto j = nlohmann::json::parse(slurp(dir + "/e.json"));
  const auto& a = j["cells"]["kinect1"]["box"]["12"]["A"];
  EXPECT_LT(a["rmse_mm"].get<double>(), 3.0) << a.dump();
  EXPECT_EQ(a["registered"].get<int>(), 12);
  // Convergence is judged on the pose errors: with a 0.001 deg bound no real run converges, and the table
  // says so while still giving the RMSE of what was built.
  const double worst = a["rotation_max_deg"].get<double>();
  EXPECT_GT(worst, 0.001) << a.dump();
  EXPECT_LT(worst, 2.0) << a.dump();
  EXPECT_FALSE(a["converged"].get<bool>()) << a.dump();
  EXPECT_NE(a["note"].get<std::string>().find("worst pose"), std::string::npos) << a.dump();
  EXPECT_NE(md.find("| n.c. ("), std::string::npos) << md;
  // --true-poses: each method's frames fused at the ground-truth poses. Ours there is no worse than with its
  // estimated poses; the baseline's TSDF at the true poses is a model of the box (a pose applied the wrong way
  // round would put it centimetres off).
  const auto& at_truth = j["cells"]["kinect1"]["box"]["12"]["A_truth"];
  EXPECT_LE(at_truth["rmse_mm"].get<double>(), a["rmse_mm"].get<double>() + 0.02) << at_truth.dump();
  const auto& kinfu_truth = j["cells"]["kinect1"]["box"]["12"]["KinFu_truth"];
  EXPECT_LT(kinfu_truth["rmse_mm"].get<double>(), 1.5) << kinfu_truth.dump();
  EXPECT_TRUE(kinfu_truth["converged"].get<bool>()) << kinfu_truth.dump();
  EXPECT_NE(md.find("at the true poses"), std::string::npos) << md;
  // The baseline's frame-to-frame tracking at 30 degree steps ends 2.2 degrees off, beyond --diverged-deg 1.5:
  // diverged, reported without an RMSE; ours (worst well under 1.5 degrees) is evaluated.
  const auto& kinfu = j["cells"]["kinect1"]["box"]["12"]["KinFu"];
  EXPECT_GT(kinfu["rotation_max_deg"].get<double>(), 1.5) << kinfu.dump();
  EXPECT_TRUE(kinfu["diverged"].get<bool>()) << kinfu.dump();
  EXPECT_TRUE(kinfu["rmse_mm"].is_null()) << kinfu.dump();
  EXPECT_FALSE(a["diverged"].get<bool>()) << a.dump();
}

TEST(CliBenchFusion, MeasuresEachStageWithASignedErrorAndTheFitsOfAThinWallStayOnIt) {
  // The mug at the true poses, ideal depth, 6 views: each stage's error, and the signed figure. The fused
  // voxels lie on the surface; fitted across its 4 mm wall (every neighbour in the MLS, the old fit), MLS cut
  // through the rim and walls (0.6-0.7 mm, inside on average), with the other side left out it stays on the
  // surface.
  const std::string dir = kinect3d_test::scratchDir("cli_bench_fusion");
  double rmse[2] = {0, 0}, signed_mean[2] = {0, 0};
  for (int mixed = 0; mixed < 2; ++mixed) {
    const std::string json = dir + "/f" + std::to_string(mixed) + ".json";
    const auto r = kinect3d_test::runCli("bench fusion --objects mug --sensor ideal --views 6 --json " + json +
                                         (mixed ? " --mls-normal-agreement -1" : ""));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("model rmse"), std::string::npos) << r.output;
    const auto j = nlohmann::json::parse(slurp(json));
    ASSERT_EQ(j["cells"].size(), 1u) << j.dump();
    const auto& c = j["cells"][0];
    EXPECT_EQ(c["fused_views"].get<int>(), 6) << c.dump();
    for (const char* stage : {"fused", "model", "mesh"}) {
      EXPECT_GT(c[stage]["points"].get<int>(), 1000) << stage << c.dump();
      if (!mixed) EXPECT_LT(std::abs(c[stage]["signed_mean_mm"].get<double>()), 0.05) << stage << c.dump();
    }
    EXPECT_LT(c["fused"]["rmse_mm"].get<double>(), 0.35) << c.dump();
    rmse[mixed] = c["model"]["rmse_mm"].get<double>();
    signed_mean[mixed] = c["model"]["signed_mean_mm"].get<double>();
  }
  EXPECT_LT(rmse[0], 0.35);
  EXPECT_GT(rmse[1], 1.5 * rmse[0]);
  EXPECT_LT(signed_mean[1], signed_mean[0] - 0.05);  // the wall's two sides averaged: inside the outer one
  EXPECT_NE(kinect3d_test::runCli("bench fusion --objects teapot").status, 0);
}
