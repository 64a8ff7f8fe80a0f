// End-to-end tests of activecal_experiment: CSV columns and numbers of a tiny
// deterministic run, thread-count independence, a missing gnuplot.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

std::string Bin() {
  const char* bin = std::getenv("ACTIVECAL_BIN");
  return bin ? bin : std::string(ACTIVECAL_BINARY_DIR) + "/bin";
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::vector<std::string>> Csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream in(Slurp(path));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> row;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) row.push_back(cell);
    rows.push_back(row);
  }
  return rows;
}

int RunExperimentApp(const std::string& args, const std::string& out, const std::string& env = "") {
  std::filesystem::remove_all(out);
  const std::string cmd = env + " " + Bin() + "/activecal_experiment --scenario=" +
                          std::string(ACTIVECAL_SOURCE_DIR) + "/datasets/scenarios/corridor.yaml --out=" +
                          out + " --quiet " + args + " >" + out + ".stdout 2>" + out + ".stderr";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

const std::string kTiny = "--trials=2 --noise_px=0.3,1 --postures=3 --methods=closed_form,refined,opencv --seed=7";

// --convergence: every refined trial is also refined from the truth; on this
// fixed-seed corridor run at 0.3 px each seeded run reaches that minimum.
TEST(ExperimentApp, ConvergenceIsCheckedAgainstTheTruthSeededMinimum) {
  const std::string out = ::testing::TempDir() + "/experiment_convergence";
  ASSERT_EQ(RunExperimentApp("--trials=3 --postures=3 --methods=refined --seed=11 --convergence --crlb=false", out), 0)
      << Slurp(out + ".stderr");
  const auto trials = Csv(out + "/trials.csv");
  ASSERT_EQ(trials.size(), 4u);
  for (size_t i = 1; i < trials.size(); ++i) {
    EXPECT_EQ(trials[i][21], "1") << "trial " << i << ": cost " << trials[i][18] << " vs truth-seeded " << trials[i][19];
    EXPECT_GT(std::stod(trials[i][19]), 0.0);
  }
  const auto summary = Csv(out + "/summary.csv");
  ASSERT_EQ(summary.size(), 2u);
  EXPECT_EQ(summary[0][23], "convergence_checked");
  EXPECT_EQ(summary[1][23], "3");
  EXPECT_EQ(summary[1][24], "3");
  EXPECT_NE(Slurp(out + ".stdout").find("3 of 3 trials reached the global minimum"), std::string::npos)
      << Slurp(out + ".stdout");
}

// --refine_seeds=closed_form: the refinement starts from the closed form
// alone, and --convergence then measures the convergence from it: on
// the near scene (1-2.5 m) it reaches the truth-seeded minimum. (On the
// corridor, 5-8 m, the single-view closed form mostly cannot place the
// stations: the convergence figures of docs/results.md.)
TEST(ExperimentApp, ConvergenceFromTheClosedFormAlone) {
  const std::string near = ::testing::TempDir() + "/experiment_convergence_closed_form";
  const std::string args = "--trials=2 --postures=3 --methods=refined --seed=11 --convergence --crlb=false "
                           "--refine_seeds=closed_form";
  ASSERT_EQ(RunExperimentApp(args + " --scenario=" + std::string(ACTIVECAL_SOURCE_DIR) +
                                 "/datasets/scenarios/near.yaml",
                             near),
            0)
      << Slurp(near + ".stderr");
  const auto trials = Csv(near + "/trials.csv");
  ASSERT_EQ(trials.size(), 3u);
  for (size_t i = 1; i < trials.size(); ++i) {
    EXPECT_EQ(trials[i][8], "1") << trials[i][17];
    EXPECT_EQ(trials[i][21], "1") << "trial " << i << ": cost " << trials[i][18] << " vs truth-seeded " << trials[i][19];
  }
}

// --odometry_sigma_*: the refinement and the bound both take the stations'
// odometry prior, so on the same seeds every trial's bound shrinks, and it
// cannot exceed the prior's own sigma (sqrt(2) * 0.1 m for x and y).
TEST(ExperimentApp, OdometryPriorEntersTheBound) {
  const std::string plain = ::testing::TempDir() + "/experiment_no_prior";
  const std::string prior = ::testing::TempDir() + "/experiment_prior";
  const std::string args = "--trials=2 --postures=3 --noise_px=1 --methods=refined --seed=5";
  ASSERT_EQ(RunExperimentApp(args, plain), 0) << Slurp(plain + ".stderr");
  ASSERT_EQ(RunExperimentApp(args + " --odometry_sigma_xy_m=0.1 --odometry_sigma_theta_rad=0.03", prior), 0)
      << Slurp(prior + ".stderr");
  const auto a = Csv(plain + "/trials.csv"), b = Csv(prior + "/trials.csv");
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  ASSERT_EQ(a[0][15], "crlb_position_m");
  for (size_t i = 1; i < a.size(); ++i) {
    const double without = std::stod(a[i][15]), with = std::stod(b[i][15]);
    EXPECT_GT(without, 0.0);
    EXPECT_LT(with, without) << "trial " << i;
    EXPECT_LT(with, std::sqrt(2.0) * 0.1) << "trial " << i;
    EXPECT_EQ(b[i][8], "1") << b[i][17];
  }
}

TEST(ExperimentApp, TinyRunWritesTheCsvColumnsAndNumbers) {
  const std::string out = ::testing::TempDir() + "/experiment_tiny";
  ASSERT_EQ(RunExperimentApp(kTiny, out), 0) << Slurp(out + ".stderr");
  const auto trials = Csv(out + "/trials.csv");
  ASSERT_EQ(trials.size(), 1u + 2 * 2 * 3);  // header + sweep points x trials x methods
  const std::vector<std::string> header = {
      "sweep", "noise_px", "postures", "outlier_rate", "distance_m", "trial", "seed", "method", "ok",
      "position_error_m", "heading_error_rad", "focal_rel_error", "scale_error", "seconds",
      "iterations", "crlb_position_m", "crlb_heading_rad", "message", "final_cost", "truth_seeded_cost",
      "truth_seeded_position_error_m", "reached_global_minimum",
      // The coverage columns (--coverage), appended: -1 and 0 when not checked.
      "hand_eye_axes", "hand_eye_within", "station_axes", "station_within", "robot_sigma_m", "robot_sigma_rad",
      "noise_sigma_px",
      // The search's columns (estimation/refine/global_search.h) and the
      // random scenes' (--random_scenes), appended.
      "ambiguities", "search_improved", "worst_station_sigmas", "range_m", "scene"};
  EXPECT_EQ(trials[0], header);
  for (size_t i = 1; i < trials.size(); ++i) {
    if (trials[i][7] != "refined") continue;
    EXPECT_EQ(trials[i][8], "1") << "refined failed: " << trials[i][17];
    EXPECT_EQ(trials[i][21], "-1");  // convergence not checked
    const double err = std::stod(trials[i][9]);
    const double crlb = std::stod(trials[i][15]);
    EXPECT_GT(crlb, 0.0);
    EXPECT_LT(err, 10.0 * crlb + 1e-3) << "refined error far off its bound";
  }
  const auto summary = Csv(out + "/summary.csv");
  ASSERT_EQ(summary.size(), 1u + 2 * 3);
  EXPECT_EQ(summary[0][0], "noise_px");
  EXPECT_EQ(summary[0][21], "efficiency");
  const std::string run = Slurp(out + "/run.yaml");
  EXPECT_NE(run.find("git_revision"), std::string::npos);
  EXPECT_NE(run.find("seed: 7"), std::string::npos);
  EXPECT_NE(run.find("corridor.yaml"), std::string::npos);
}

// OpenCV's calibrateCamera is reproducible only to ~1e-14 relative from one
// call to the next in the same process (its SIMD reductions follow the
// buffers' alignment, i.e. the heap's history), which the ill-conditioned
// corridor problem amplifies to ~1e-6 in the station error; our own methods
// must match exactly.
constexpr double kOpenCvRelative = 1e-5;

// Every column but the wall-clock time must match between thread counts.
TEST(ExperimentApp, ThreadCountDoesNotChangeResults) {
  const std::string a = ::testing::TempDir() + "/experiment_threads1";
  const std::string b = ::testing::TempDir() + "/experiment_threads2";
  ASSERT_EQ(RunExperimentApp(kTiny + " --threads=1", a), 0) << Slurp(a + ".stderr");
  ASSERT_EQ(RunExperimentApp(kTiny + " --threads=2", b), 0) << Slurp(b + ".stderr");
  auto ta = Csv(a + "/trials.csv"), tb = Csv(b + "/trials.csv");
  ASSERT_EQ(ta.size(), tb.size());
  for (size_t i = 0; i < ta.size(); ++i) {
    ASSERT_EQ(ta[i].size(), tb[i].size());
    for (size_t j = 0; j < ta[i].size(); ++j) {
      if (j == 13) continue;  // seconds
      if (i > 0 && ta[i][7] == "opencv" && j >= 9 && j <= 12) {
        EXPECT_NEAR(std::stod(ta[i][j]), std::stod(tb[i][j]), kOpenCvRelative * std::abs(std::stod(ta[i][j])) + 1e-12)
            << "row " << i << " column " << ta[0][j];
        continue;
      }
      EXPECT_EQ(ta[i][j], tb[i][j]) << "row " << i << " column " << ta[0][j];
    }
  }
}

TEST(ExperimentApp, MissingGnuplotIsAWarningNotAFailure) {
  const std::string out = ::testing::TempDir() + "/experiment_no_gnuplot";
  ASSERT_EQ(RunExperimentApp("--trials=1 --noise_px=0.3,1 --postures=2 --methods=refined", out,
                "ACTIVECAL_GNUPLOT=/nonexistent/gnuplot"), 0);
  EXPECT_TRUE(std::filesystem::exists(out + "/trials.csv"));
  EXPECT_TRUE(std::filesystem::exists(out + "/summary.csv"));
  EXPECT_NE(Slurp(out + ".stderr").find("gnuplot not found"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(out + "/error_vs_noise.png"));
}

TEST(ExperimentApp, BadFlagsAreOneClearLine) {
  const std::string out = ::testing::TempDir() + "/experiment_bad";
  struct Case {
    std::string args, expected;
  } cases[] = {
      {"--trials=0", "--trials"},
      {"--noise_px=0.1,abc", "--noise_px: 'abc' is not a number"},
      {"--methods=closed_form,magic", "unknown method 'magic'"},
      {"--outlier_rate=1.5", "--outlier_rate"},
      {"--table=pretty", "--table"},
      {"--postures_policy=greedy", "unknown postures policy 'greedy'"},
      {"--postures_policy=planned,planned", "'planned' given twice"},
      {"--postures_policy=planned --policy_budget=1", "budget must be at least start_postures"},
      {"--postures_policy=random --policy_criterion=best", "unknown criterion 'best'"},
      {"--postures_policy=random --noise_px=0.1,1", "one sweep point"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(RunExperimentApp(c.args, out), 1) << c.args;
    const std::string err = Slurp(out + ".stderr");
    EXPECT_NE(err.find(c.expected), std::string::npos) << c.args << ": " << err;
    EXPECT_EQ(err.find("Check failed"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(out + "/trials.csv"));
    EXPECT_FALSE(std::filesystem::exists(out + "/postures.csv"));
  }
}

// The active-calibration loop (--postures_policy), tiny: 3 trials,
// station 0 from 2 to 4 images, 8 candidates per planned step.
const std::string kTinyPolicies =
    "--postures_policy=planned,random --trials=3 --policy_budget=4 --policy_candidates=8 --seed=7";
constexpr int kTinyTrials = 3, kTinyStart = 2, kTinyBudget = 4;
// Relinearising at a new estimate may move a sigma a little even though the
// added image only adds information: the median sigma may rise this much
// (relative) from one image to the next and still count as non-increasing.
constexpr double kSigmaRiseTolerance = 0.02;

std::map<std::pair<std::string, int>, std::vector<std::string>> ByPolicyAndImages(
    const std::vector<std::vector<std::string>>& summary) {
  std::map<std::pair<std::string, int>, std::vector<std::string>> rows;
  for (size_t i = 1; i < summary.size(); ++i) rows[{summary[i][0], std::stoi(summary[i][1])}] = summary[i];
  return rows;
}

TEST(ExperimentApp, PosturePoliciesTinyRun) {
  const std::string a = ::testing::TempDir() + "/experiment_policies1";
  const std::string b = ::testing::TempDir() + "/experiment_policies2";
  ASSERT_EQ(RunExperimentApp(kTinyPolicies + " --threads=1", a), 0) << Slurp(a + ".stderr");
  ASSERT_EQ(RunExperimentApp(kTinyPolicies + " --threads=2", b), 0) << Slurp(b + ".stderr");

  // Columns and one row per trial, policy and step, every loop succeeded.
  const auto rows = Csv(a + "/postures.csv");
  const int steps = kTinyBudget - kTinyStart + 1;
  ASSERT_EQ(rows.size(), 1u + kTinyTrials * 2 * steps);
  const std::vector<std::string> header = {
      "trial", "seed", "policy", "ok", "step", "images", "sigma_position_m", "sigma_theta_rad",
      "predicted_sigma_position_m", "position_error_m", "heading_error_rad", "joints_rad", "message"};
  EXPECT_EQ(rows[0], header);
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_GE(rows[i].size(), 11u);
    EXPECT_EQ(rows[i][3], "1") << "loop failed: " << rows[i].back();
    EXPECT_TRUE(rows[i][2] == "planned" || rows[i][2] == "random");
    EXPECT_GT(std::stod(rows[i][6]), 0.0);
    if (std::stoi(rows[i][5]) > kTinyStart) {
      EXPECT_GT(std::stod(rows[i][8]), 0.0) << "predicted sigma";
    }
  }

  // Same numbers whatever the thread count (the loop is ours, serial inside).
  for (const char* file : {"/postures.csv", "/postures_summary.csv", "/postures_reach.csv"}) {
    EXPECT_EQ(Slurp(a + file), Slurp(b + file)) << file;
  }

  // The median sigma does not grow with images; both policies share the
  // start; planned is not worse than random at the budget.
  const auto summary = Csv(a + "/postures_summary.csv");
  ASSERT_EQ(summary.size(), 1u + 2 * steps);
  EXPECT_EQ(summary[0][3], "sigma_position_median_m");
  EXPECT_EQ(summary[0][8], "position_error_rmse_m");
  auto by = ByPolicyAndImages(summary);
  auto median_sigma = [&](const std::string& policy, int images) {
    const auto it = by.find({policy, images});
    return it == by.end() ? std::nan("") : std::stod(it->second[3]);
  };
  for (const std::string policy : {"planned", "random"}) {
    for (int n = kTinyStart + 1; n <= kTinyBudget; ++n) {
      EXPECT_LE(median_sigma(policy, n), (1.0 + kSigmaRiseTolerance) * median_sigma(policy, n - 1))
          << policy << " at " << n << " images";
    }
  }
  EXPECT_EQ(median_sigma("planned", kTinyStart), median_sigma("random", kTinyStart)) << "same start";
  EXPECT_LE(median_sigma("planned", kTinyBudget), median_sigma("random", kTinyBudget));

  const auto reach = Csv(a + "/postures_reach.csv");
  ASSERT_EQ(reach.size(), 3u);
  EXPECT_EQ(reach[0][5], "median_images_to_target");
  EXPECT_EQ(reach[1][0], "planned");
  EXPECT_EQ(reach[1][2], "random_median_at_budget");
  EXPECT_GT(std::stod(reach[1][1]), 0.0) << "target sigma";
  EXPECT_LE(std::stod(reach[1][5]), kTinyBudget) << "planned reaches random's median sigma";
  EXPECT_TRUE(std::filesystem::exists(a + "/run.yaml"));
  // Flag values are written as quoted strings (estimation/io/json_emit.h).
  EXPECT_NE(Slurp(a + "/run.yaml").find("postures_policy: \"planned,random\""), std::string::npos);
}

TEST(ExperimentApp, PosturePoliciesWithoutGnuplotWriteTheCsvs) {
  const std::string out = ::testing::TempDir() + "/experiment_policies_no_gnuplot";
  ASSERT_EQ(RunExperimentApp("--postures_policy=random --trials=1 --policy_budget=3", out,
                             "ACTIVECAL_GNUPLOT=/nonexistent/gnuplot"), 0)
      << Slurp(out + ".stderr");
  EXPECT_TRUE(std::filesystem::exists(out + "/postures.csv"));
  EXPECT_TRUE(std::filesystem::exists(out + "/postures_summary.csv"));
  EXPECT_NE(Slurp(out + ".stderr").find("gnuplot not found"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(out + "/sigma_vs_images.png"));
}

}  // namespace
