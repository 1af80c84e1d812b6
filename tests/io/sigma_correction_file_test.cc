#include "uafusion/io/sigma_correction_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <numeric>
#include <optional>
#include <vector>

#include "test_util.h"
#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/pipeline/geometric_pose.h"

namespace uafusion {
namespace {

SigmaCorrection Example() {
  SigmaCorrection c;
  for (int k = 0; k < kNumPoseParams; ++k)
    for (int f = 0; f < kSigmaFeatures; ++f) c.weights(k, f) = 0.1 * k - 0.013 * f + 1e-17;
  c.max_log_scale = 7.5;
  c.source = "test";
  c.fit_samples = 42;
  c.translation_floor = 0.37;
  c.ransac = "lo-ransac";
  return c;
}

// The shipped correction; nullopt where this build has none (the test skips) or it fails to load
// (the test fails).
std::optional<SigmaCorrection> Shipped() {
#ifdef UAFUSION_SHIPPED_SIGMA
  std::string err;
  std::optional<SigmaCorrection> c = LoadSigmaCorrection(UAFUSION_SHIPPED_SIGMA, &err);
  if (!c) ADD_FAILURE() << err;
  return c;
#else
  return std::nullopt;
#endif
}

// SigmaCorrectionFromJson refuses j with a message that names `what`.
void ExpectRefused(const nlohmann::json& j, const std::string& what) {
  try {
    SigmaCorrectionFromJson(j);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(SigmaCorrectionFile, RoundTripsExactly) {
  const auto dir = testing::FreshTestDir("SigmaCorrectionFile", "RoundTrip");
  const std::string path = (dir / "c.json").string();
  std::string err;
  ASSERT_TRUE(SaveSigmaCorrection(Example(), {{"note", 1.5}}, path, &err)) << err;
  const auto back = LoadSigmaCorrection(path, &err);
  ASSERT_TRUE(back) << err;
  EXPECT_EQ(back->weights, Example().weights);
  EXPECT_EQ(back->max_log_scale, 7.5);
  EXPECT_EQ(back->source, "test");
  EXPECT_EQ(back->fit_samples, 42);
  EXPECT_EQ(back->translation_floor, 0.37);
  EXPECT_EQ(back->ransac, "lo-ransac");
}

// A file written before the floor existed has none.
TEST(SigmaCorrectionFile, AFileWithoutTheFloorHasNone) {
  nlohmann::json j = SigmaCorrectionToJson(Example(), {});
  j.erase("translation_floor");
  j.erase("max_translation_floor");
  j["sha256"] = SigmaCorrectionDigest(j);
  const SigmaCorrection c = SigmaCorrectionFromJson(j);
  EXPECT_EQ(c.translation_floor, 0.0);
  EXPECT_EQ(c.max_translation_floor, SigmaCorrection().max_translation_floor);
}

// ... nor does it say which RANSAC it was fitted with, so nothing is said of a mismatch; a name
// that is no RANSAC is refused (a note prints it).
TEST(SigmaCorrectionFile, AFileWithoutItsRansacSaysNothingOfItAnUnknownOneIsRefused) {
  nlohmann::json j = SigmaCorrectionToJson(Example(), {});
  j.erase("ransac");
  j["sha256"] = SigmaCorrectionDigest(j);
  const SigmaCorrection c = SigmaCorrectionFromJson(j);
  EXPECT_EQ(c.ransac, "");
  EXPECT_EQ(SigmaCorrectionRansacMismatch(c, RansacMethod::kUsacMagsac), "");
  j["ransac"] = "prosac\nsecond line";  // not a method: refused, not printed in a note
  j["sha256"] = SigmaCorrectionDigest(j);
  ExpectRefused(j, "ransac: unknown method");
}

// The shipped file names the RANSAC it was fitted with, and that is the default one.
TEST(SigmaCorrectionFile, TheShippedFileWasFittedOnTheDefaultRansac) {
  const std::optional<SigmaCorrection> shipped = Shipped();
  if (!shipped) GTEST_SKIP() << "no models/geometric_sigma.json";
  EXPECT_EQ(shipped->ransac, ToString(EssentialRansacOptions().method));
}

TEST(SigmaCorrectionFile, AnEditedWeightIsRefused) {
  nlohmann::json j = SigmaCorrectionToJson(Example(), {});
  EXPECT_NO_THROW(SigmaCorrectionFromJson(j));
  j["weights"]["pitch"][3] = 0.5;
  ExpectRefused(j, "checksum");
}

TEST(SigmaCorrectionFile, MalformedFilesGiveOneLine) {
  const auto dir = testing::FreshTestDir("SigmaCorrectionFile", "Malformed");
  std::string err;
  EXPECT_FALSE(LoadSigmaCorrection((dir / "absent.json").string(), &err));
  EXPECT_NE(err.find("cannot open"), std::string::npos);
  for (const std::string& text :
       {std::string("{"), std::string("[]"), std::string("{\"format\": \"other\"}")}) {
    const std::string path = (dir / "bad.json").string();
    std::ofstream(path) << text;
    err.clear();
    EXPECT_FALSE(LoadSigmaCorrection(path, &err)) << text;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
    EXPECT_FALSE(err.empty());
  }
  nlohmann::json j = SigmaCorrectionToJson(Example(), {});
  j["features"][1] = "renamed";
  j["sha256"] = "";  // (a checksum mismatch is found first otherwise)
  EXPECT_THROW(SigmaCorrectionFromJson(j), std::invalid_argument);
}

// The shipped correction on the point-noise benchmark's near-pure rotations (its `--motion
// rotation`: baselines of 1/200 to 1/600 of the depth, 25% outliers): the direction is off by tens
// of degrees and only the floor's sigma says so. NEES mean with and without the floor.
TEST(SigmaCorrectionFile, TheShippedFloorMakesNearPureRotationsHonest) {
  const std::optional<SigmaCorrection> shipped = Shipped();
  if (!shipped) GTEST_SKIP() << "no models/geometric_sigma.json";
  ASSERT_GT(shipped->translation_floor, 0.0);
  SigmaCorrection no_floor = *shipped;
  no_floor.translation_floor = 0.0;
  std::vector<double> nees, nees_no_floor;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    SyntheticTwoViewOptions so;
    so.motion = SyntheticMotion::kRotationOnly;
    so.outlier_ratio = 0.25;
    so.seed = seed;
    const SyntheticTwoView p = MakeSyntheticTwoView(so);
    const GeometricPoseResult r =  // first order: both corrections' factors apply to it
        EstimateGeometricPose(p.matches, p.camera0, p.camera1, GeometricPoseOptions{});
    if (!r.ok()) continue;  // counted below
    const PoseVector e = ThetaDifference(ThetaFromPose(p.cam1_from_cam0), r.theta);
    const auto nees_of = [&](const SigmaCorrection& c) {
      const PoseVector inv_s = c.SigmaScale(r).cwiseInverse();
      return e.dot(inv_s.asDiagonal() * r.uncertainty.information * inv_s.asDiagonal() * e);
    };
    nees.push_back(nees_of(*shipped));
    nees_no_floor.push_back(nees_of(no_floor));
  }
  ASSERT_GE(nees.size(), 16u);
  const auto mean = [](const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  };
  std::printf("near-pure rotation NEES mean over %zu: %.2f with the floor, %.2f without\n",
              nees.size(), mean(nees), mean(nees_no_floor));
  // Issue 12's bound is 50 (5 is honest); the benchmark's 100 problems give 14.0 with lo-ransac
  // (5.2 with MAGSAC++ and its file), and 20 of them a mean near 10. Without the floor, about 100.
  EXPECT_LT(mean(nees), 25.0);
  EXPECT_GT(mean(nees_no_floor), 3.0 * mean(nees));
}

}  // namespace
}  // namespace uafusion
