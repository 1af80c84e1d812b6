#include "uafusion/io/sigma_correction_file.h"

#include <gtest/gtest.h>

#include <fstream>

#include "test_util.h"

namespace uafusion {
namespace {

SigmaCorrection Example() {
  SigmaCorrection c;
  for (int k = 0; k < kNumPoseParams; ++k)
    for (int f = 0; f < kSigmaFeatures; ++f) c.weights(k, f) = 0.1 * k - 0.013 * f + 1e-17;
  c.max_log_scale = 7.5;
  c.source = "test";
  c.fit_samples = 42;
  return c;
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
}

TEST(SigmaCorrectionFile, AnEditedWeightIsRefused) {
  nlohmann::json j = SigmaCorrectionToJson(Example(), {});
  EXPECT_NO_THROW(SigmaCorrectionFromJson(j));
  j["weights"]["pitch"][3] = 0.5;
  try {
    SigmaCorrectionFromJson(j);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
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

}  // namespace
}  // namespace uafusion
