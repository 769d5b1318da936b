// `kinect3d bench alignment` on one small scan (the textured box, 15 views, no model): one row per
// method in the JSON, each with a status and an error per view, view 0 as the alignment anchor, the
// pooled summary, and figures a correct run gives (every view of the box registers, no silent wrong pose,
// global alignment no worse than the pairwise poses at the end of the turn); and the views denoised as
// `kinect3d reconstruct` denoises them (--denoise-method).
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "kinect3d_test/run_cli.h"
#include "kinect3d_test/shared_data.h"

namespace {

const std::vector<std::string> kMethods = {"none",           "elch",     "posegraph", "posegraph+turntable",
                                           "posegraph+step", "pcl-elch", "pcl-lum"};

TEST(CliBenchAlignment, OneScanGivesARowPerMethodWithPlausibleErrors) {
  const std::string dir = kinect3d_test::scratchDir("cli_bench_alignment");
  std::string methods;
  for (const auto& m : kMethods) methods += (methods.empty() ? "" : ",") + m;
  const auto run = kinect3d_test::runCli(
      "bench alignment --objects box --views 15 --sensor kinect1 --textures textured "
      "--no-model --methods " +
      methods + " --json " + dir + "/a.json");
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_NE(run.output.find("pooled"), std::string::npos) << run.output;

  nlohmann::json doc;
  std::ifstream(dir + "/a.json") >> doc;
  ASSERT_TRUE(doc["scans"].is_array());
  ASSERT_EQ(doc["scans"].size(), kMethods.size()) << doc.dump(1);
  std::map<std::string, nlohmann::json> by_method;
  for (const auto& row : doc["scans"]) {
    const std::string method = row["method"];
    by_method[method] = row;
    SCOPED_TRACE(method);
    EXPECT_EQ(row["object"], "box");
    EXPECT_EQ(row["texture"], "textured");
    EXPECT_EQ(row["views"], 15);
    ASSERT_EQ(row["view_status"].size(), 15u);
    ASSERT_EQ(row["rotation_error_deg"].size(), 15u);
    EXPECT_EQ(row["registered"].get<int>() + row["flagged"].get<int>(), 15);
    EXPECT_TRUE(row["rmse_mm"].is_null()) << "--no-model builds no model";
    EXPECT_GE(row["cpu_ms"].get<double>(), 0.0);
    // View 0 is the anchor of the one rigid alignment.
    EXPECT_NEAR(row["rotation_error_deg"][0].get<double>(), 0.0, 1e-6);
    // Every posed view has an error; a flagged one none.
    for (size_t k = 0; k < 15; ++k) {
      const std::string s = row["view_status"][k];
      const bool posed = s == "registered" || s == "recovered" || s == "from step";
      EXPECT_EQ(row["rotation_error_deg"][k].is_number(), posed) << "view " << k << " " << s;
    }
  }
  for (const auto& m : kMethods) ASSERT_TRUE(by_method.count(m)) << m;

  // The printed box registers pairwise in every view, within a degree, nothing silently wrong.
  const auto& none = by_method["none"];
  EXPECT_EQ(none["registered"], 15);
  EXPECT_EQ(none["silent"], 0);
  EXPECT_LT(none["rotation_max_deg"].get<double>(), 2.0);
  EXPECT_GT(none["last_view_deg"].get<double>(), 0.0) << "pairwise registration has some drift";
  // Our global alignment keeps every view and ends the turn no worse than it started.
  for (const std::string m : {"elch", "posegraph", "posegraph+turntable"}) {
    SCOPED_TRACE(m);
    EXPECT_EQ(by_method[m]["registered"], 15);
    EXPECT_EQ(by_method[m]["silent"], 0);
    EXPECT_LE(by_method[m]["last_view_deg"].get<double>(), none["last_view_deg"].get<double>() + 0.05);
  }
  // The baselines ran on the same input and report finite errors.
  for (const std::string m : {"pcl-elch", "pcl-lum"}) {
    SCOPED_TRACE(m);
    EXPECT_TRUE(by_method[m]["rotation_max_deg"].is_number());
    EXPECT_LT(by_method[m]["rotation_max_deg"].get<double>(), 10.0);
  }

  // One pooled row per method for the textured objects.
  std::set<std::string> pooled;
  for (const auto& s : doc["summary"])
    if (s["objects"] == "textured" && s["views"] == 15) pooled.insert(s["method"].get<std::string>());
  EXPECT_EQ(pooled.size(), kMethods.size());
}

// The views are denoised before registration as `kinect3d reconstruct` denoises them: by default with
// the stage's method (trilateral), which gives the same poses as asking for it, and other poses than
// the simulated views (--denoise-method none), in bench alignment and bench registration alike.
TEST(CliBenchAlignment, DenoiseMethodDefaultsToReconstructsAndChangesTheViews) {
  const std::string dir = kinect3d_test::scratchDir("cli_bench_alignment_denoise");
  auto errors = [&](const std::string& bench, const std::string& extra, const std::string& name) {
    const std::string methods =
        bench == "alignment" ? " --textures textured --no-model --methods none" : " --distance 0.7 --methods ours";
    const auto run = kinect3d_test::runCli("bench " + bench + " --objects box --views 10 --sensor kinect1" + methods +
                                           extra + " --json " + dir + "/" + name + ".json");
    EXPECT_EQ(run.status, 0) << run.output;
    nlohmann::json doc;
    std::ifstream(dir + "/" + name + ".json") >> doc;
    EXPECT_EQ(doc["scans"].size(), 1u) << doc.dump(1);
    const std::string method = extra.empty() ? "trilateral" : extra.substr(extra.rfind(' ') + 1);
    EXPECT_EQ(doc["denoise_method"], method) << name;
    EXPECT_NE(run.output.find("views denoised: " + method), std::string::npos) << run.output;
    return doc["scans"][0][bench == "alignment" ? "rotation_error_deg" : "rotation_deg"];
  };
  for (const std::string bench : {"alignment", "registration"}) {
    SCOPED_TRACE(bench);
    const nlohmann::json by_default = errors(bench, "", bench + "_default");
    const nlohmann::json trilateral = errors(bench, " --denoise-method trilateral", bench + "_trilateral");
    const nlohmann::json raw = errors(bench, " --denoise-method none", bench + "_none");
    ASSERT_EQ(by_default.size(), raw.size());
    EXPECT_EQ(by_default, trilateral) << "the default is reconstruct's trilateral denoising";
    EXPECT_NE(by_default, raw) << "denoised views register to other poses than the simulated ones";
  }
  const auto bad = kinect3d_test::runCli("bench alignment --denoise-method fancy --no-model");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("unknown denoise method 'fancy'"), std::string::npos) << bad.output;
}

TEST(CliBenchAlignment, BadOptionsAreNamed) {
  auto r = kinect3d_test::runCli("bench alignment --methods none,icp --no-model");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("unknown method 'icp'"), std::string::npos) << r.output;
  r = kinect3d_test::runCli("bench alignment --objects teapot --no-model");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("unknown object 'teapot'"), std::string::npos) << r.output;
  r = kinect3d_test::runCli("bench alignment --textures shiny --no-model");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("--textures"), std::string::npos) << r.output;
}

}  // namespace
