// The uafusion binary end to end: on pairs it renders itself, on every kind of bad input, and on
// ../shared/data when that folder exists.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/pipeline/geometric_pose.h"

namespace {

using uafusion::GeometricPoseOptions;
using uafusion::MakeSyntheticTwoView;
using uafusion::SyntheticTwoView;
using uafusion::SyntheticTwoViewOptions;

namespace fs = std::filesystem;

struct CliRun {
  int rc = -1;
  std::string out, err;
};

fs::path Tmp(const std::string& name) {
  // ctest runs each test in its own process, in parallel: one folder per process.
  const fs::path d =
      fs::temp_directory_path() / ("uafusion_cli_test_" + std::to_string(getpid())) / name;
  fs::create_directories(d);
  return d;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `env`: assignments the command runs with, "NAME=value ..." (shell words).
CliRun Cli(const std::string& args, const std::string& env = "") {
  static int k = 0;
  const fs::path err = Tmp("io") / ("err" + std::to_string(k++));
  const std::string cmd = (env.empty() ? "" : "env " + env + " ") + "'" + UAFUSION_CLI + "' " +
                          args + " 2>'" + err.string() + "'";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = Slurp(err);
  return r;
}

// Two rendered pairs (and their pairs file), made once for all tests; seed 16 gives two
// well-textured views (the indoor preset also makes textureless and low-parallax ones).
const fs::path& Rendered() {
  static const fs::path dir = [] {
    const fs::path d = Tmp("rendered");
    const CliRun r = Cli("synth --out '" + d.string() +
                         "' --pairs 2 --width 320 --height 240 --seed 16 --quiet");
    EXPECT_EQ(r.rc, 0) << r.err;
    return d;
  }();
  return dir;
}
const std::string kK = "--K0 277.128,277.128,159.5,119.5";  // 60 degree field of view at 320 px

TEST(Cli, SynthIsDeterministic) {
  const fs::path a = Tmp("det_a"), b = Tmp("det_b");
  ASSERT_EQ(
      Cli("synth --out '" + a.string() + "' --pairs 1 --width 96 --height 64 --seed 4 --quiet").rc,
      0);
  ASSERT_EQ(
      Cli("synth --out '" + b.string() + "' --pairs 1 --width 96 --height 64 --seed 4 --quiet").rc,
      0);
  EXPECT_EQ(Slurp(a / "images/pair00000_1.png"), Slurp(b / "images/pair00000_1.png"));
  EXPECT_EQ(Slurp(a / "pairs_with_gt.txt"), Slurp(b / "pairs_with_gt.txt"));
}

TEST(Cli, GeometricJsonOnARenderedPair) {
  const fs::path d = Rendered();
  const CliRun r = Cli("geometric '" + (d / "images/pair00000_0.png").string() + "' '" +
                       (d / "images/pair00000_1.png").string() + "' " + kK + " --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["theta_g"].size(), 5u);
  ASSERT_EQ(j["lambda_g"].size(), 5u);
  for (const auto& l : j["lambda_g"]) EXPECT_GT(l.get<double>(), 0.0);
  EXPECT_GT(j["inliers"].get<int>(), 50);
  EXPECT_GT(j["time_ms"].get<double>(), 0.0);
  EXPECT_EQ(j["method"], "geometric");
  EXPECT_EQ(j["R"].size(), 3u);
  EXPECT_EQ(j["covariance_g"].size(), 5u);
  EXPECT_FALSE(j.contains("err_R"));  // no ground truth here
  // The RANSAC stage's report: its configuration, and our LO-RANSAC's counts where it ran (the
  // default); OpenCV's MAGSAC++ reports none.
  EXPECT_EQ(j["ransac"]["method"], "lo-ransac");
  EXPECT_EQ(j["ransac"]["threshold_px"].get<double>(), 1.0);
  const CliRun magsac =
      Cli("geometric '" + (d / "images/pair00000_0.png").string() + "' '" +
          (d / "images/pair00000_1.png").string() + "' " + kK + " --ransac magsac --json");
  ASSERT_EQ(magsac.rc, 0) << magsac.err;
  EXPECT_EQ(nlohmann::json::parse(magsac.out)["ransac"]["method"], "magsac");
  EXPECT_FALSE(nlohmann::json::parse(magsac.out)["ransac"].contains("iterations"));
  const auto k = j["ransac"];
  EXPECT_GE(k["iterations"].get<int>(), 100);
  EXPECT_GE(k["models"].get<int>(), 1);
  EXPECT_GE(k["inliers"].get<int>(), k["inliers_in_front"].get<int>());
  EXPECT_GT(k["inliers_in_front"].get<int>(), 50);
}

// The first pair's heap mapped before main (cli/main.cc) and from the headers' sizes, or not at
// all, or with glibc's own allocator settings: the same pose, sigma and inliers to the bit.
TEST(Cli, TheHeapMappingChangesNoResult) {
  const fs::path d = Rendered();
  const std::string args = "geometric '" + (d / "images/pair00000_0.png").string() + "' '" +
                           (d / "images/pair00000_1.png").string() + "' " + kK + " --json";
  const CliRun mapped = Cli(args);
  ASSERT_EQ(mapped.rc, 0) << mapped.err;
  const auto a = nlohmann::json::parse(mapped.out);
  for (const char* env : {"UAFUSION_NO_PREFAULT=1", "UAFUSION_DEFAULT_MALLOC=1"}) {
    const CliRun other = Cli(args, env);
    ASSERT_EQ(other.rc, 0) << env << ": " << other.err;
    const auto b = nlohmann::json::parse(other.out);
    for (const char* key : {"matches", "inliers", "theta_g", "lambda_g", "R", "t", "covariance_g"})
      EXPECT_EQ(a[key], b[key]) << key << " with " << env;
  }
}

TEST(Cli, EvalWritesJsonlAndSummary) {
  const fs::path d = Rendered();
  const fs::path out = Tmp("eval") / "r.jsonl", sum = Tmp("eval") / "s.json";
  const CliRun r = Cli("eval --dataset 'pairs:" + (d / "pairs_with_gt.txt").string() +
                       "' --method geometric,opencv --out '" + out.string() + "' --summary '" +
                       sum.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("AUC@5"), std::string::npos);
  std::ifstream in(out);
  int lines = 0;
  for (std::string line; std::getline(in, line); ++lines) {
    const auto j = nlohmann::json::parse(line);
    for (const char* k : {"img0", "img1", "method", "err_R", "err_t", "inliers", "time_ms"})
      EXPECT_TRUE(j.contains(k)) << k;
    if (j["method"] == "geometric") {
      EXPECT_EQ(j["theta_g"].size(), 5u);
      EXPECT_EQ(j["lambda_g"].size(), 5u);
      EXPECT_LT(j["err_R"].get<double>(), 1.0);
      EXPECT_LT(j["err_t"].get<double>(), 5.0);
    }
  }
  EXPECT_EQ(lines, 4);  // 2 pairs x 2 methods
  const auto s = nlohmann::json::parse(Slurp(sum));
  for (const char* k : {"pairs", "failures", "rot_err_mean", "rot_err_median", "trans_err_mean",
                        "trans_err_median", "auc5", "auc10", "auc20"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["pairs"], 2);
  EXPECT_EQ(s["failures"], 0);
  EXPECT_GT(s["auc20"].get<double>(), 50.0);
}

// A bad input: non-zero exit, exactly one line on stderr that contains `what`.
void ExpectOneLineError(const CliRun& r, const std::string& what) {
  EXPECT_NE(r.rc, 0);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// A full disk is one line and a non-zero exit, and /dev/full stays a device (a file renamed over
// it would have replaced it, as root).
TEST(Cli, WritesToAFullDiskFailWithOneLine) {
  if (!fs::is_character_file("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const fs::path d = Rendered();
  const std::string eval = "eval --quiet --dataset 'pairs:" + (d / "pairs_with_gt.txt").string() +
                           "' --method geometric ";
  ExpectOneLineError(Cli(eval + "--out /dev/full"), "cannot write the --out JSONL");
  // These print their tables first, then fail on the file.
  for (const auto& [args, what] :
       {std::pair<std::string, std::string>{eval + "--summary /dev/full",
                                            "/dev/full: cannot write the report"},
        {"fit-sigma --quiet --count 6 --out /dev/full",
         "/dev/full: cannot write the sigma correction"}}) {
    const CliRun r = Cli(args);
    EXPECT_NE(r.rc, 0) << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  }
#ifdef UAFUSION_SHIPPED_MODEL
  // LibTorch's own file writer aborted the process here; the model is written from memory now.
  const CliRun m = Cli("model '" UAFUSION_SHIPPED_MODEL "' --write /dev/full");
  EXPECT_NE(m.rc, 0);
  EXPECT_NE(m.err.find("/dev/full: cannot write the model"), std::string::npos) << m.err;
  EXPECT_EQ(std::count(m.err.begin(), m.err.end(), '\n'), 1) << m.err;
#endif
  // prepare solved every pair into a new /dev/full.parts/ folder before failing on the device.
  ExpectOneLineError(Cli("prepare --quiet --pairs '" + (d / "pairs_with_gt.txt").string() +
                         "' --out /dev/full --width 64 --height 64"),
                     "/dev/full: not a regular file");
  EXPECT_FALSE(fs::exists("/dev/full.parts"));
  std::error_code ignored;
  fs::remove_all("/dev/full.parts", ignored);
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  EXPECT_FALSE(fs::exists("/dev/full.tmp"));
}

// prepare on a disk that fills up (a 200 KiB tmpfs, where this runs as root; skipped elsewhere):
// one line and a non-zero exit. libhdf5 printed its error stack from the worker threads, then
// the process died of SIGSEGV at exit (HDF5 closing the file whose creation had failed).
TEST(Cli, PrepareOnAFullDiskFailsWithOneLine) {
  const fs::path d = Rendered(), tiny = Tmp("full_disk") / "mnt";
  fs::create_directories(tiny);
  const std::string mount = "mount -t tmpfs -o size=200k tmpfs '" + tiny.string() + "' 2>/dev/null";
  if (geteuid() != 0 || std::system(mount.c_str()) != 0) GTEST_SKIP() << "cannot mount a tmpfs";
  const CliRun r = Cli("prepare --quiet --pairs '" + (d / "pairs_with_gt.txt").string() +
                       "' --out '" + (tiny / "c.h5").string() + "' --width 64 --height 64");
  EXPECT_FALSE(fs::exists(tiny / "c.h5"));
  EXPECT_EQ(std::system(("umount '" + tiny.string() + "'").c_str()), 0);
  EXPECT_EQ(r.rc, 1) << r.err;  // an error, not a signal
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("cannot"), std::string::npos) << r.err;
}

TEST(Cli, EvalReportsSeparateAndCrossedGroupings) {
  const fs::path d = Rendered(), md = Tmp("eval_groups") / "g.md";
  std::ifstream meta(d / "metadata.jsonl");
  std::string first;
  std::getline(meta, first);
  const nlohmann::json m = nlohmann::json::parse(first);
  const std::string preset = m["preset"], motion = m["motion"];
  const CliRun r = Cli("eval --pairs '" + (d / "pairs_with_gt.txt").string() +
                       "' --method geometric --quiet --group-by 'preset;preset,motion' "
                       "--report-md '" +
                       md.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string table = Slurp(md);
  EXPECT_NE(table.find("| all | geometric | 2 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| " + preset + " | geometric |"), std::string::npos) << table;
  EXPECT_NE(table.find("| " + preset + "/" + motion + " | geometric |"), std::string::npos)
      << table;
  ExpectOneLineError(
      Cli("eval --pairs '" + (d / "pairs_with_gt.txt").string() + "' --group-by 'preset;;motion'"),
      "empty grouping");
}

TEST(Cli, BadInputGetsOneLineAndNonZeroExit) {
  const fs::path d = Rendered();
  const std::string img0 = "'" + (d / "images/pair00000_0.png").string() + "'";
  const std::string img1 = "'" + (d / "images/pair00000_1.png").string() + "'";
  ExpectOneLineError(Cli("geometric /nonexistent/a.png " + img1 + " " + kK),
                     "image not found: /nonexistent/a.png");
  const fs::path junk = Tmp("bad") / "junk.png";
  std::ofstream(junk) << "not an image";
  ExpectOneLineError(Cli("geometric '" + junk.string() + "' " + img1 + " " + kK),
                     "cannot decode image");
  // A PNG cut short: our line alone (libpng printed "libpng error: Read Error" before it).
  const std::string png = Slurp(d / "images/pair00000_0.png");
  const fs::path cut = Tmp("bad") / "cut.png";
  std::ofstream(cut, std::ios::binary) << png.substr(0, png.size() / 3);
  ExpectOneLineError(Cli("pose '" + cut.string() + "' " + img1 + " " + kK), "truncated PNG");
  // A JPEG whose entropy data lost its middle half: our line alone (libjpeg printed "Corrupt JPEG
  // data: premature end of data segment" and the pose came from a damaged image).
  {
    std::vector<uchar> buf;
    ASSERT_TRUE(cv::imencode(".jpg", cv::imread((d / "images/pair00000_0.png").string()), buf));
    const std::string jpg(buf.begin(), buf.end());
    const size_t scan = jpg.find("\xFF\xDA"), eoi = jpg.rfind("\xFF\xD9");
    const fs::path damaged = Tmp("bad") / "damaged.jpg";
    std::ofstream(damaged, std::ios::binary)
        << jpg.substr(0, scan + (eoi - scan) / 4) << jpg.substr(scan + 3 * (eoi - scan) / 4);
    ExpectOneLineError(Cli("pose '" + damaged.string() + "' " + img1 + " " + kK),
                       "damaged JPEG (Corrupt JPEG data");
  }
  ExpectOneLineError(Cli("geometric " + img0 + " " + img1 + " --K0 0,277,159.5,119.5"),
                     "focal lengths in");
  // Finite but absurd intrinsics or coordinates: an error, never a NaN pose with exit 0.
  ExpectOneLineError(Cli("pose " + img0 + " " + img1 + " --K0 1e-300,1e-300,0,0"),
                     "focal lengths in");
  const fs::path huge = Tmp("bad") / "huge.txt";
  {
    std::ofstream h(huge);
    for (int i = 0; i < 40; ++i) h << 1e300 * (i + 1) << " 2 3 " << i << "\n";
  }
  ExpectOneLineError(
      Cli("pose " + img0 + " " + img1 + " " + kK + " --matches '" + huge.string() + "'"),
      "finite pixels");
  ExpectOneLineError(Cli("geometric " + img0 + " " + img1 + " --K0 277,277,159.5"), "fx,fy,cx,cy");
  const fs::path few = Tmp("bad") / "few.txt";
  std::ofstream(few) << "1 2 3 4\n5 6 7 8\n9 10 11 12\n";
  ExpectOneLineError(
      Cli("geometric " + img0 + " " + img1 + " " + kK + " --matches '" + few.string() + "'"),
      "fewer than 5 matches");
  const fs::path same = Tmp("bad") / "same.txt";
  {
    std::ofstream s(same);
    for (int i = 0; i < 40; ++i) s << "100 100 120 90\n";
  }
  ExpectOneLineError(
      Cli("geometric " + img0 + " " + img1 + " " + kK + " --matches '" + same.string() + "'"),
      "no pose");
  // A BA at its iteration cap gives its pose (its BA record says so); with the flag it fails.
  const std::string capped =
      "geometric " + img0 + " " + img1 + " " + kK + " --ba-max-iterations 1 --no-reselect";
  const CliRun usable = Cli(capped + " --json");
  EXPECT_EQ(usable.rc, 0) << usable.err;
  EXPECT_NE(usable.out.find("\"termination\": \"NO_CONVERGENCE\""), std::string::npos)
      << usable.out;
  ExpectOneLineError(Cli(capped + " --unconverged-ba-fails"), "did not converge");
  const fs::path pairs = Tmp("bad") / "pairs.txt";
  std::ofstream(pairs) << "# ok\na.png b.png 0 0 1 2\n";
  ExpectOneLineError(Cli("eval --pairs '" + pairs.string() + "'"), "pairs.txt:2:");
  ExpectOneLineError(Cli("eval --pairs /nonexistent/pairs.txt"), "cannot open pairs file");
  ExpectOneLineError(Cli("eval --dataset tum:/nonexistent/rgbd_dataset_freiburg1_xyz"),
                     "cannot open");
  ExpectOneLineError(Cli("eval --dataset nothing"), "KIND:PATH");
  ExpectOneLineError(Cli("eval"), "exactly one of --pairs and --dataset");
}

// A pose whose consensus passes the a-contrario test but not its strict threshold (a few true
// inliers among random matches) is given, with a note on stderr; a strong one gets no note, and
// --max-log10-nfa -4 refuses the weak one in one line.
TEST(Cli, AWeakConsensusGivesItsPoseWithANote) {
  const fs::path d = Rendered();
  const std::string images = "'" + (d / "images/pair00000_0.png").string() + "' '" +
                             (d / "images/pair00000_1.png").string() + "' " + kK;
  // `geometric` on a synthetic problem in the rendered pair's camera (320x240, 60 degrees): its
  // command, its JSON run and its plain run.
  struct Run {
    std::string command;
    CliRun json, text;
  };
  auto solve = [&](int points, double outliers, uint64_t seed) {
    SyntheticTwoViewOptions so;
    so.width = 320, so.height = 240, so.focal_px = 277.128;
    so.num_points = points, so.outlier_ratio = outliers, so.seed = seed;
    const SyntheticTwoView p = MakeSyntheticTwoView(so);
    const fs::path file =
        Tmp("weak") / ("m" + std::to_string(points) + "_" + std::to_string(seed) + ".txt");
    {
      std::ofstream m(file);
      m.precision(17);
      for (size_t i = 0; i < p.matches.size(); ++i)
        m << p.matches.x0[i].x() << " " << p.matches.x0[i].y() << " " << p.matches.x1[i].x() << " "
          << p.matches.x1[i].y() << "\n";
    }
    Run r;
    r.command = "geometric " + images + " --matches '" + file.string() + "'";
    r.json = Cli(r.command + " --json");
    if (r.json.rc == 0) r.text = Cli(r.command);
    return r;
  };
  auto nfa = [](const Run& r) {
    return nlohmann::json::parse(r.json.out).at("log10_nfa").get<double>();
  };
  auto noted = [](const Run& r) {
    return r.text.err.find("note: a weak consensus") != std::string::npos;
  };
  constexpr double strict = GeometricPoseOptions::kStrictLog10Nfa;
  const Run strong = solve(60, 0.3, 0);
  ASSERT_EQ(strong.json.rc, 0) << strong.json.err;
  EXPECT_LT(nfa(strong), strict);
  EXPECT_EQ(strong.text.rc, 0) << strong.text.err;
  EXPECT_FALSE(noted(strong)) << strong.text.err;
  bool weak_seen = false;
  for (uint64_t seed = 0; seed < 12 && !weak_seen; ++seed) {  // 16 true inliers among 40
    const Run weak = solve(40, 0.6, seed);
    if (weak.json.rc != 0) continue;  // no pose at all (too few inliers, or chance)
    ASSERT_EQ(weak.text.rc, 0) << weak.text.err;
    EXPECT_EQ(noted(weak), nfa(weak) >= strict) << nfa(weak) << ": " << weak.text.err;
    if (nfa(weak) < strict) continue;
    weak_seen = true;
    EXPECT_NE(weak.text.err.find("--max-log10-nfa -4 refuses them"), std::string::npos)
        << weak.text.err;
    ExpectOneLineError(Cli(weak.command + " --max-log10-nfa -4"), "to tell from chance");
  }
  EXPECT_TRUE(weak_seen) << "no seed gave a weak consensus";
}

TEST(Cli, EvalRecordsAFailedPairAndContinues) {
  const fs::path d = Rendered();
  // The rendered pairs file with a first line whose image is missing.
  std::string good;
  std::ifstream src(d / "pairs_with_gt.txt");
  for (std::string line; std::getline(src, line);) {
    if (!line.empty() && line[0] != '#') {
      good = line;
      break;
    }
  }
  ASSERT_FALSE(good.empty());
  const fs::path pairs = d / "with_missing.txt";
  // ... and a last line whose name the filesystem refuses (too long), which must not stop the run.
  std::ofstream(pairs) << "missing.png" << good.substr(good.find(' ')) << "\n"
                       << good << "\n"
                       << std::string(100000, 'x') << good.substr(good.find(' ')) << "\n";
  const fs::path out = Tmp("fail") / "r.jsonl", sum = Tmp("fail") / "s.json";
  const CliRun r = Cli("eval --pairs '" + pairs.string() + "' --out '" + out.string() +
                       "' --summary '" + sum.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  std::ifstream in(out);
  std::string first, second;
  std::getline(in, first);
  std::getline(in, second);
  std::string third;
  std::getline(in, third);
  const auto a = nlohmann::json::parse(first), b = nlohmann::json::parse(second);
  EXPECT_EQ(a["status"], "image_error");
  EXPECT_EQ(a["err_R"].get<double>(), 180.0);
  EXPECT_EQ(b["status"], "success");
  const auto c = nlohmann::json::parse(third);
  EXPECT_NE(c["status"], "success");
  EXPECT_EQ(c["err_R"].get<double>(), 180.0);
  const auto s = nlohmann::json::parse(Slurp(sum));
  EXPECT_EQ(s["pairs"], 3);
  EXPECT_EQ(s["failures"], 2);
}

TEST(Cli, EvalOnEverySharedDataSet) {
  const fs::path root = UAFUSION_SHARED_DATA;
  if (!fs::exists(root)) GTEST_SKIP() << root << " is absent";
  int sets = 0;
  for (const auto& entry : fs::directory_iterator(root)) {
    const fs::path pairs = entry.path() / "pairs_with_gt.txt";
    if (!fs::exists(pairs)) continue;
    ++sets;
    const fs::path out = Tmp("shared") / (entry.path().filename().string() + ".jsonl");
    const CliRun r =
        Cli("eval --pairs '" + pairs.string() + "' --quiet --out '" + out.string() + "'");
    EXPECT_EQ(r.rc, 0) << pairs << ": " << r.err;
    int n = 0;
    std::ifstream in(out);
    for (std::string line; std::getline(in, line); ++n) {
      const auto j = nlohmann::json::parse(line);
      EXPECT_GE(j["err_R"].get<double>(), 0.0);
    }
    EXPECT_GT(n, 0) << pairs;
  }
  EXPECT_GT(sets, 0);
}

}  // namespace

namespace {

int CountParts(const fs::path& parts) {
  if (!fs::exists(parts)) return 0;
  int n = 0;
  for (const auto& e : fs::directory_iterator(parts)) n += e.path().extension() == ".h5";
  return n;
}

}  // namespace

TEST(Cli, PrepareSurvivesAKillAndShardsMerge) {
  const fs::path d = Tmp("prepare");
  ASSERT_EQ(Cli("synth --out '" + (d / "set").string() +
                "' --pairs 6 --width 256 --height 192 --seed 16 --no-depth --quiet")
                .rc,
            0);
  const std::string pairs = "--pairs '" + (d / "set/pairs_with_gt.txt").string() + "'";
  const fs::path cache = d / "cache.h5";
  // A real SIGKILL once some pairs are finished (or at the end, on a fast machine).
  const pid_t pid = fork();
  if (pid == 0) {
    execl(UAFUSION_CLI, UAFUSION_CLI, "prepare", "--pairs", (d / "set/pairs_with_gt.txt").c_str(),
          "--out", cache.c_str(), "--threads", "1", "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 400 && CountParts(d / "cache.h5.parts") < 2; ++i) usleep(25000);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  const int finished = CountParts(d / "cache.h5.parts");
  const CliRun resumed = Cli("prepare " + pairs + " --out '" + cache.string() + "' --quiet");
  ASSERT_EQ(resumed.rc, 0) << resumed.err;
  if (finished > 0) {  // killed before the end: every finished part counts as done
    EXPECT_NE(resumed.out.find(std::to_string(finished) + " done before"), std::string::npos)
        << resumed.out;
  }
  EXPECT_NE(resumed.out.find("the cache holds 6 pairs"), std::string::npos) << resumed.out;

  for (int k = 0; k < 2; ++k) {
    const CliRun r = Cli("prepare " + pairs + " --shard " + std::to_string(k) + "/2 --out '" +
                         (d / ("s" + std::to_string(k) + ".h5")).string() + "' --quiet");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("the cache holds 3 pairs"), std::string::npos) << r.out;
  }
  const CliRun m = Cli("prepare --merge --out '" + (d / "merged.h5").string() + "' '" +
                       (d / "s0.h5").string() + "' '" + (d / "s1.h5").string() + "'");
  ASSERT_EQ(m.rc, 0) << m.err;
  EXPECT_NE(m.out.find("6 pairs"), std::string::npos);

  // Bad input: one line each.
  ExpectOneLineError(Cli("prepare " + pairs + " --out x.h5 --shard 2/2"), "--shard must be K/N");
  const fs::path junk = d / "junk.h5";
  std::ofstream(junk) << "not hdf5";
  ExpectOneLineError(Cli("prepare " + pairs + " --out '" + junk.string() + "' --quiet"),
                     "not a readable HDF5 file");
  ExpectOneLineError(
      Cli("prepare --merge --out '" + (d / "m2.h5").string() + "' '" + junk.string() + "'"),
      "not a readable HDF5 file");
  ExpectOneLineError(Cli("prepare --merge --out '" + (d / "m3.h5").string() + "' '" +
                         (d / "s0.h5").string() + "' '" + (d / "s0.h5").string() + "'"),
                     "overlapping shards");
  ExpectOneLineError(Cli("prepare " + pairs + " --out '" + cache.string() + "' --width 128"),
                     "give the same --width/--height");
}

TEST(Cli, GencorrWritesAResumableCacheOfGeneratedSamples) {
  const fs::path cache = Tmp("gencorr") / "c.h5";
  const std::string base = "gencorr --out '" + cache.string() + "' --count 5 --seed 2 --quiet";
  const std::string args = base + " --width 32 --height 24";
  const CliRun r = Cli(args);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("0 done before, 5 made now"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the cache holds 5 pairs"), std::string::npos) << r.out;
  const CliRun again = Cli(args);
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_NE(again.out.find("5 done before, 0 made now"), std::string::npos) << again.out;
  ExpectOneLineError(Cli(args + " --shard 1/1"), "--shard must be K/N");
  ExpectOneLineError(Cli(base + " --width 64 --height 24"), "give the same --width/--height");
}

// fit-sigma writes a correction that geometric applies to sigma only; none, a damaged file and a
// mismatched --unscaled behave as documented.
TEST(Cli, FitSigmaWritesACorrectionThatGeometricApplies) {
  const fs::path dir = Tmp("fit_sigma");
  const std::string file = (dir / "c.json").string();
  const CliRun fit = Cli("fit-sigma --out '" + file + "' --count 12 --seed 3 --quiet");
  ASSERT_EQ(fit.rc, 0) << fit.err;
  EXPECT_NE(fit.out.find("NEES mean"), std::string::npos) << fit.out;
  const fs::path d = Rendered();
  const std::string pair = "geometric '" + (d / "images/pair00000_0.png").string() + "' '" +
                           (d / "images/pair00000_1.png").string() + "' " + kK + " --json";
  const CliRun plain = Cli(pair + " --sigma-correction none");
  const CliRun corrected = Cli(pair + " --sigma-correction '" + file + "'");
  ASSERT_EQ(plain.rc, 0) << plain.err;
  ASSERT_EQ(corrected.rc, 0) << corrected.err;
  const auto a = nlohmann::json::parse(plain.out), b = nlohmann::json::parse(corrected.out);
  EXPECT_EQ(a["theta_g"], b["theta_g"]);  // the pose is the same
  EXPECT_TRUE(a["sigma_correction"].is_null());
  EXPECT_EQ(b["sigma_correction"], file);  // the record names the correction it carries
  EXPECT_EQ(plain.err, "");                // "none" was asked for: nothing to say
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(a["sigma_scale"][k].get<double>(), 1.0);
    const double s = b["sigma_scale"][k].get<double>();
    EXPECT_NE(s, 1.0);
    EXPECT_NEAR(b["lambda_g"][k].get<double>(), a["lambda_g"][k].get<double>() / (s * s),
                1e-9 * a["lambda_g"][k].get<double>());
  }
  std::string text;
  {
    std::ifstream in(file);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const size_t at = text.find("\"bias\"");
  ASSERT_NE(at, std::string::npos);
  const std::string damaged = (dir / "damaged.json").string();
  std::ofstream(damaged) << text.substr(0, at) + "\"bias2\"" + text.substr(at + 6);
  ExpectOneLineError(Cli(pair + " --sigma-correction '" + damaged + "'"), "checksum mismatch");
  ExpectOneLineError(Cli(pair + " --unscaled --sigma-correction '" + file + "'"),
                     "drop --unscaled");
  ExpectOneLineError(Cli(pair + " --sigma-correction /nonexistent.json"), "cannot open");
  // A correction fitted on another RANSAC's poses is used, with a note that says so.
  const CliRun other = Cli(pair + " --ransac magsac --sigma-correction '" + file + "'");
  ASSERT_EQ(other.rc, 0) << other.err;
  EXPECT_EQ(nlohmann::json::parse(other.out)["sigma_correction"], file);
  EXPECT_EQ(other.err, "note: " + file +
                           " was fitted on lo-ransac's poses and this run uses magsac, so its "
                           "sigma may be off (fit one with uafusion fit-sigma --ransac magsac, "
                           "or run lo-ransac)\n");
  // The automatic choice with no shipped file: the first-order sigma, and a note that says so
  // (the JSON on stdout stays whole).
  const CliRun missing = Cli(pair, "UAFUSION_SIGMA_CORRECTION=/nonexistent.json");
  ASSERT_EQ(missing.rc, 0) << missing.err;
  EXPECT_TRUE(nlohmann::json::parse(missing.out)["sigma_correction"].is_null());
  EXPECT_NE(
      missing.err.find("note: no geometric sigma correction: /nonexistent.json was not found"),
      std::string::npos)
      << missing.err;
  const CliRun found = Cli(pair, "UAFUSION_SIGMA_CORRECTION='" + file + "'");
  ASSERT_EQ(found.rc, 0) << found.err;
  EXPECT_EQ(nlohmann::json::parse(found.out)["sigma_correction"], file);
  EXPECT_EQ(found.err, "");
  const std::string text_pair = pair.substr(0, pair.size() - std::string(" --json").size());
  const CliRun described = Cli(text_pair, "UAFUSION_SIGMA_CORRECTION='" + file + "'");
  ASSERT_EQ(described.rc, 0) << described.err;
  EXPECT_NE(described.out.find("geometric sigma corrected by " + file), std::string::npos)
      << described.out;
  // A failure with no shipped correction still prints exactly one line: the note waits for a
  // result.
  ExpectOneLineError(Cli("geometric /nonexistent/a.png /nonexistent/b.png " + kK,
                         "UAFUSION_SIGMA_CORRECTION=/nonexistent.json"),
                     "/nonexistent/a.png");
}

// --weights-from keeps another file's weights and fits only the direction's floor (or takes the
// one given); run on its own output, the kept weights' fit report is carried, not nested.
TEST(Cli, FitSigmaKeepsTheWeightsOfAnotherFile) {
  const fs::path dir = Tmp("fit_sigma_keep");
  const std::string a = (dir / "a.json").string(), b = (dir / "b.json").string(),
                    c = (dir / "c.json").string();
  ASSERT_EQ(Cli("fit-sigma --out '" + a + "' --count 10 --seed 3 --quiet").rc, 0);
  const CliRun kept =
      Cli("fit-sigma --out '" + b + "' --count 10 --seed 4 --weights-from '" + a + "' --quiet");
  ASSERT_EQ(kept.rc, 0) << kept.err;
  const CliRun fixed = Cli("fit-sigma --out '" + c + "' --count 10 --seed 4 --weights-from '" + b +
                           "' --translation-floor 0.5 --quiet");
  ASSERT_EQ(fixed.rc, 0) << fixed.err;
  const auto read = [](const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
  };
  const nlohmann::json ja = read(a), jb = read(b), jc = read(c);
  EXPECT_EQ(jb["weights"], ja["weights"]);
  EXPECT_EQ(jc["weights"], ja["weights"]);
  EXPECT_GE(jb["translation_floor"].get<double>(), 0.0);
  EXPECT_EQ(jc["translation_floor"].get<double>(), 0.5);
  EXPECT_EQ(jb["report"]["fit"]["weights_from"]["fit"], ja["report"]["fit"]);
  EXPECT_EQ(jc["report"]["fit"]["weights_from"]["fit"], ja["report"]["fit"]);
  EXPECT_EQ(ja["ransac"], "lo-ransac");  // the default RANSAC, recorded
  EXPECT_EQ(jc["ransac"], "lo-ransac");
  EXPECT_EQ(jc["source"].get<std::string>().find(ja["source"].get<std::string>()), 0u);
  EXPECT_EQ(jc["source"].get<std::string>().find("; translation floor", 1),
            jc["source"].get<std::string>().rfind("; translation floor"));  // once
  ExpectOneLineError(
      Cli("fit-sigma --out '" + c + "' --count 5 --weights-from '" + a + "' --unscaled --quiet"),
      "drop --unscaled");
  ExpectOneLineError(Cli("fit-sigma --out '" + c + "' --count 5 --weights-from '" + a +
                         "' --ransac magsac --quiet"),
                     "give --ransac lo-ransac");
  ExpectOneLineError(Cli("fit-sigma --out '" + c + "' --count 5 --translation-floor inf --quiet"),
                     "translation_floor");
}

TEST(Cli, PoseFallsBackToGeometryAndRejectsBadInput) {
  const fs::path d = Rendered();
  const std::string img0 = "'" + (d / "images/pair00000_0.png").string() + "'";
  const std::string img1 = "'" + (d / "images/pair00000_1.png").string() + "'";
  const CliRun r = Cli("pose " + img0 + " " + img1 + " " + kK + " --geometric-only --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "geometric");
  EXPECT_NE(j["note"].get<std::string>().find("geometric pose only"), std::string::npos);
  EXPECT_EQ(j["theta_g"].size(), 5u);
  ExpectOneLineError(Cli("pose " + img0 + " " + img1), "--K0 is required");
#ifdef UAFUSION_SHIPPED_MODEL  // built with LibTorch: without it, pose reads no model
  ExpectOneLineError(Cli("pose " + img0 + " " + img1 + " " + kK + " --model /nonexistent/m.pt"),
                     "model file not found");
  const fs::path junk = Tmp("pose") / "junk.pt";
  std::ofstream(junk) << "not a model";
  ExpectOneLineError(
      Cli("pose " + img0 + " " + img1 + " " + kK + " --model '" + junk.string() + "'"),
      "not a LibTorch archive");
#endif
  ASSERT_EQ(Cli("synth --out '" + Tmp("pose_small").string() +
                "' --pairs 1 --width 160 --height 120 --seed 16 --quiet")
                .rc,
            0);
  ExpectOneLineError(Cli("pose " + img0 + " '" +
                         (Tmp("pose_small") / "images/pair00000_1.png").string() + "' " + kK),
                     "differ in size");
#ifdef UAFUSION_SHIPPED_MODEL
  // Images too small to match: geometry fails and the pose is the network's alone, which the
  // output says (pose_source, the note) rather than presenting it as a fusion.
  const fs::path tiny = Tmp("pose_tiny");
  cv::imwrite((tiny / "a.png").string(), cv::Mat(1, 1, CV_8UC3, cv::Scalar(10, 20, 30)));
  cv::imwrite((tiny / "b.png").string(), cv::Mat(1, 1, CV_8UC3, cv::Scalar(30, 20, 10)));
  const std::string pair = "pose '" + (tiny / "a.png").string() + "' '" +
                           (tiny / "b.png").string() + "' --K0 1,1,0.5,0.5";
  const CliRun one = Cli(pair + " --json");
  ASSERT_EQ(one.rc, 0) << one.err;
  const nlohmann::json jt = nlohmann::json::parse(one.out);
  EXPECT_EQ(jt["pose_source"], "network_only") << one.out;
  EXPECT_NE(jt["geometric_status"], "success");
  EXPECT_NE(Cli(pair).out.find("geometry failed"), std::string::npos);
  // A pair where geometry succeeds is a fusion.
  const CliRun fused = Cli("pose " + img0 + " " + img1 + " " + kK + " --json");
  ASSERT_EQ(fused.rc, 0) << fused.err;
  EXPECT_NE(nlohmann::json::parse(fused.out)["pose_source"], "network_only");
#endif
}

// Every record's time_ms is the sum of the timings_ms it prints, match included.
void ExpectTimeIsTheSumOfTimings(const nlohmann::json& j, const std::string& what) {
  ASSERT_TRUE(j.contains("time_ms")) << what << ": " << j.dump();
  ASSERT_TRUE(j.contains("timings_ms")) << what << ": " << j.dump();
  EXPECT_TRUE(j["timings_ms"].contains("match")) << what;
  double sum = 0.0;
  for (const auto& [stage, ms] : j["timings_ms"].items()) sum += ms.get<double>();
  EXPECT_NEAR(j["time_ms"].get<double>(), sum, 1e-9 * std::max(1.0, sum)) << what;
}

TEST(Cli, TimeMsIsTheSumOfTimingsInEveryRecord) {
  const fs::path d = Rendered();
  const std::string pair = "'" + (d / "images/pair00000_0.png").string() + "' '" +
                           (d / "images/pair00000_1.png").string() + "' " + kK;
  std::vector<std::pair<std::string, std::string>> runs = {
      {"geometric --json", "geometric " + pair + " --json"},
      {"pose --json --geometric-only", "pose " + pair + " --json --geometric-only"}};
  std::string methods = "geometric,opencv", model;
#ifdef UAFUSION_SHIPPED_MODEL
  model = std::string(" --model '") + UAFUSION_SHIPPED_MODEL + "'";
  runs.push_back({"pose --json", "pose " + pair + " --json" + model});
  methods += ",dnn,fused";
#endif
  for (const auto& [what, args] : runs) {
    const CliRun r = Cli(args);
    ASSERT_EQ(r.rc, 0) << what << ": " << r.err;
    ExpectTimeIsTheSumOfTimings(nlohmann::json::parse(r.out), what);
  }
  const fs::path out = Tmp("timings") / "r.jsonl";
  const CliRun r = Cli("eval --pairs '" + (d / "pairs_with_gt.txt").string() + "' --method " +
                       methods + model + " --quiet --out '" + out.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  std::ifstream in(out);
  int lines = 0;
  for (std::string line; std::getline(in, line); ++lines) {
    const nlohmann::json j = nlohmann::json::parse(line);
    ExpectTimeIsTheSumOfTimings(j, "eval --method " + j["method"].get<std::string>());
  }
  EXPECT_EQ(lines, 2 * static_cast<int>(std::count(methods.begin(), methods.end(), ',') + 1));
}

#ifdef UAFUSION_SHIPPED_MODEL
namespace {

// The rendered pair's ground truth from its pairs file line (T_0to1, row-major).
std::pair<std::array<double, 9>, std::array<double, 3>> RenderedGroundTruth(int pair) {
  std::ifstream in(Rendered() / "pairs_with_gt.txt");
  std::string line;
  int k = -1;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#' && ++k == pair) break;
  std::istringstream ss(line);
  std::string skip;
  for (int i = 0; i < 4 + 18; ++i) ss >> skip;
  double T[16];
  for (double& v : T) ss >> v;
  std::array<double, 9> R{T[0], T[1], T[2], T[4], T[5], T[6], T[8], T[9], T[10]};
  const double n = std::sqrt(T[3] * T[3] + T[7] * T[7] + T[11] * T[11]);
  return {R, {T[3] / n, T[7] / n, T[11] / n}};
}

}  // namespace

// The shipped model carries a checksum that matches; a copy written by `model --write` does too,
// and a damaged one is a one-line error.
TEST(Cli, ModelShowsItsChecksumAndRefusesADamagedFile) {
  const CliRun r = Cli(std::string("model '") + UAFUSION_SHIPPED_MODEL + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("(matches the contents)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("config: {"), std::string::npos) << r.out;
  const fs::path copy = Tmp("model") / "copy.pt";
  const CliRun w =
      Cli(std::string("model '") + UAFUSION_SHIPPED_MODEL + "' --write '" + copy.string() + "'");
  ASSERT_EQ(w.rc, 0) << w.err;
  const CliRun ok = Cli("model '" + copy.string() + "'");
  EXPECT_EQ(ok.rc, 0) << ok.err;
  EXPECT_NE(ok.out.find("(matches the contents)"), std::string::npos) << ok.out;
  // A damaged file (the byte-level case is ModelIo.OneFlippedParameterByteIsRefused).
  const fs::path junk = Tmp("model") / "junk.pt";
  std::ofstream(junk) << "junk";
  ExpectOneLineError(Cli("model '" + junk.string() + "'"), "not a LibTorch archive");
}

TEST(Cli, PoseWithTheShippedModelOnARenderedPair) {
  const fs::path d = Rendered();
  const fs::path drawn = Tmp("pose") / "drawn.png";
  const CliRun r = Cli("pose '" + (d / "images/pair00000_0.png").string() + "' '" +
                       (d / "images/pair00000_1.png").string() + "' " + kK + " --model '" +
                       UAFUSION_SHIPPED_MODEL + "' --json --draw '" + drawn.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* k : {"theta_g", "lambda_g", "theta_d", "lambda_d", "theta_f", "lambda_f"})
    ASSERT_EQ(j.at(k).size(), 5u) << k;
  ASSERT_EQ(j.at("covariance_f").size(), 5u);
  EXPECT_EQ(j["method"], "fused");
  // The fused record names the geometric sigma correction its lambda_g carries (the shipped one).
  ASSERT_TRUE(j.at("sigma_correction").is_string());
  EXPECT_NE(j["sigma_correction"].get<std::string>().find("geometric_sigma.json"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(drawn));
  // The fused pose against the ground truth.
  const auto [R, t] = RenderedGroundTruth(0);
  double trace = 0, dot = 0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) trace += j["R"][a][b].get<double>() * R[3 * a + b];
    dot += j["t"][a].get<double>() * t[a];
  }
  const double rot_deg = std::acos(std::clamp((trace - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
  const double trans_deg = std::acos(std::clamp(std::abs(dot), 0.0, 1.0)) * 180 / M_PI;
  EXPECT_LT(rot_deg, 1.0);
  EXPECT_LT(trans_deg, 5.0);
  // The consistency gate is reported; the shipped model's is the per-pair chi-square(5) at 0.99.
  EXPECT_EQ(j["gate"]["mode"], "pair");
  EXPECT_NEAR(j["gate"]["threshold"].get<double>(), 15.0863, 1e-3);
  ASSERT_EQ(j["gate"]["rejected"].size(), 5u);
  ASSERT_EQ(j["gate"]["chi2"].size(), 5u);
  const std::string pair = "'" + (d / "images/pair00000_0.png").string() + "' '" +
                           (d / "images/pair00000_1.png").string() + "' " + kK + " --model '" +
                           UAFUSION_SHIPPED_MODEL + "' --json";
  const CliRun plain = Cli("pose " + pair + " --gate none");
  ASSERT_EQ(plain.rc, 0) << plain.err;
  const nlohmann::json p = nlohmann::json::parse(plain.out);
  EXPECT_EQ(p["gate"]["mode"], "none");
  for (const auto& r : p["gate"]["rejected"]) EXPECT_FALSE(r.get<bool>());
  // Where the gate rejected nothing, the gated pose is the plain one.
  bool any_rejected = false;
  for (const auto& r : j["gate"]["rejected"]) any_rejected |= r.get<bool>();
  if (!any_rejected) {
    EXPECT_EQ(p["theta_f"], j["theta_f"]);
  }
  const CliRun bad = Cli("pose " + pair + " --gate sometimes");
  EXPECT_NE(bad.rc, 0);
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  // The text form: the three solutions side by side, the fused inverse variances and covariance.
  const CliRun text = Cli("pose '" + (d / "images/pair00000_0.png").string() + "' '" +
                          (d / "images/pair00000_1.png").string() + "' " + kK + " --model '" +
                          UAFUSION_SHIPPED_MODEL + "'");
  ASSERT_EQ(text.rc, 0) << text.err;
  for (const char* k : {"fused cam1_from_cam0", "dominated by", "fused 1/sigma^2 (1/rad^2): alpha",
                        "fused covariance (rad^2) = diag(", "time ms: match"})
    EXPECT_NE(text.out.find(k), std::string::npos) << k << "\n" << text.out;
}
#endif

#ifdef UAFUSION_SHIPPED_MODEL
// calibrate fits sigma scales on labelled rendered pairs, stores them in the model, and pose and
// eval then use them and say so; too few pairs is a one-line error, not a model.
TEST(Cli, CalibrateStoresScalesThatPoseAndEvalUse) {
  const fs::path d = Tmp("calibrate_set"), out = Tmp("calibrate") / "calibrated.pt";
  ASSERT_EQ(Cli("synth --out '" + d.string() +
                "' --pairs 32 --width 320 --height 240 --seed 31 --no-depth --quiet")
                .rc,
            0);
  const std::string pairs = (d / "pairs_with_gt.txt").string();
  const CliRun few = Cli("calibrate --quiet --pairs '" + pairs + "' --max-pairs 4 --model '" +
                         UAFUSION_SHIPPED_MODEL + "' --out '" + out.string() + "'");
  EXPECT_NE(few.rc, 0);
  EXPECT_NE(few.err.find("give more labelled pairs"), std::string::npos) << few.err;
  EXPECT_FALSE(fs::exists(out));
  const CliRun r = Cli("calibrate --quiet --pairs '" + pairs + "' --fit-share 0.6 --model '" +
                       UAFUSION_SHIPPED_MODEL + "' --out '" + out.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("held-out share within 1 / 2 sigma"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(out));
  const std::string img0 = (d / "images/pair00000_0.png").string(),
                    img1 = (d / "images/pair00000_1.png").string();
  const auto pose = [&](const std::string& model) {
    const CliRun p =
        Cli("pose '" + img0 + "' '" + img1 + "' " + kK + " --json --model '" + model + "'");
    EXPECT_EQ(p.rc, 0) << p.err;
    return nlohmann::json::parse(p.out);
  };
  // The shipped model carries the calibration of its recipe (models/train_default.sh): the
  // network's scale alone, fitted on the recipe's validation set. calibrate replaces it.
  const nlohmann::json raw = pose(UAFUSION_SHIPPED_MODEL), cal = pose(out.string());
  ASSERT_TRUE(raw["sigma_calibration"].is_object());
  EXPECT_EQ(raw["sigma_calibration"]["source"], "val/pairs_with_gt.txt");
  ASSERT_TRUE(cal["sigma_calibration"].is_object());
  EXPECT_EQ(cal["sigma_calibration"]["source"], pairs);
  // The inverse variances are divided by other fitted scales^2: some parameter must have moved,
  // none may turn negative.
  bool moved = false;
  for (const char* k : {"lambda_g", "lambda_d", "lambda_f"})
    for (int p = 0; p < 5; ++p) {
      const double a = raw[k][p].get<double>(), b = cal[k][p].get<double>();
      EXPECT_GT(b, 0.0) << k << p;
      moved = moved || std::abs(b - a) > 1e-6 * a;
    }
  EXPECT_TRUE(moved);
  // Without --reweight the pose and the weights are the uncalibrated model's, to the last digit.
  EXPECT_EQ(cal["theta_f"], raw["theta_f"]);
  EXPECT_EQ(cal["weight_g"], raw["weight_g"]);
  const CliRun text =
      Cli("pose '" + img0 + "' '" + img1 + "' " + kK + " --model '" + out.string() + "'");
  EXPECT_NE(text.out.find("sigma calibrated by `uafusion calibrate` on"), std::string::npos)
      << text.out;
  const std::string kOther = "note: the model's sigma calibration was fitted with";
  EXPECT_EQ(text.err.find(kOther), std::string::npos) << text.err;  // calibrate's own geometry
  // Another RANSAC than calibrate's gives another sigma_g than its scales were fitted on.
  const CliRun magsac = Cli("pose '" + img0 + "' '" + img1 + "' " + kK +
                            " --ransac magsac --model '" + out.string() + "'");
  EXPECT_EQ(magsac.rc, 0) << magsac.err;
  EXPECT_NE(magsac.err.find(kOther + " RANSAC lo-ransac (this run: magsac)"), std::string::npos)
      << magsac.err;
  const CliRun ev = Cli("eval --quiet --pairs '" + pairs +
                        "' --max-pairs 1 --method fused --model '" + out.string() + "'");
  EXPECT_EQ(ev.rc, 0) << ev.err;
  EXPECT_NE(ev.err.find("the model's sigma is calibrated"), std::string::npos) << ev.err;
  EXPECT_EQ(ev.err.find(kOther), std::string::npos) << ev.err;
  const CliRun none =
      Cli("eval --quiet --pairs '" + pairs +
          "' --max-pairs 1 --method fused --sigma-correction none --model '" + out.string() + "'");
  EXPECT_EQ(none.rc, 0) << none.err;
  EXPECT_NE(none.err.find(kOther + " another geometric sigma correction (this run: none)"),
            std::string::npos)
      << none.err;
  // --label-spread: the labels' spread is fitted, printed, and kept out of the stored scales; it
  // is fitted beside geometry's scale, so without that branch it is a one-line error.
  const fs::path spread = Tmp("calibrate") / "spread.pt";
  const CliRun ls =
      Cli("calibrate --quiet --label-spread --pairs '" + pairs + "' --fit-share 0.6 --model '" +
          UAFUSION_SHIPPED_MODEL + "' --out '" + spread.string() + "'");
  ASSERT_EQ(ls.rc, 0) << ls.err;
  EXPECT_NE(ls.out.find("labels' own spread (fitted beside the scales, not stored)"),
            std::string::npos)
      << ls.out;
  EXPECT_NE(ls.out.find("the same against the truth"), std::string::npos) << ls.out;
  const CliRun bad =
      Cli("calibrate --quiet --label-spread --branches dnn --pairs '" + pairs + "' --model '" +
          UAFUSION_SHIPPED_MODEL + "' --out '" + spread.string() + "x'");
  EXPECT_NE(bad.rc, 0);
  EXPECT_NE(bad.err.find("--label-spread is fitted beside the geometric scale"), std::string::npos)
      << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
}
#endif

// 30 made-up lines of eval --method fused output, enough for analyze.
fs::path WriteFusedResults(const fs::path& d) {
  std::ofstream out(d / "r.jsonl");
  for (int i = 0; i < 30; ++i) {
    const double a = 0.1 * i;
    // theta_g is the truth, theta_f is off by 0.1 with sigma 0.2, theta_d's alpha and beta are
    // off by 0.5 with sigma 0.32: the calibration table has known answers.
    nlohmann::json j = {{"method", "fused"},
                        {"theta_g", {1.5, 1.5, 0.002 * i, 0, 0}},
                        {"theta_f", {1.6, 1.6, 0.002 * i + 0.1, 0.1, 0.1}},
                        {"lambda_f", {25, 25, 25, 25, 25}},
                        {"theta_d", {1, 1, 0, 0, 0}},
                        {"lambda_g", {a, 2 * a, 1e4, 1e4, 1e4}},
                        {"lambda_d", {10, 10, 100, 100, 100}},
                        {"theta_gt", {1.5, 1.5, 0.002 * i, 0, 0}},
                        {"err_t_g", 30 - i},
                        {"err_t_d", 10},
                        {"err_t_f", 9},
                        {"err_R_g", 1},
                        {"err_R_d", 3},
                        {"err_R_f", 1},
                        {"h_ratio", 0.03 * i},
                        {"inliers", 10 * i}};
    out << j.dump() << "\n";
  }
  return d / "r.jsonl";
}

// The CSV lines of `csv` that start with `prefix`, split at the commas.
std::vector<std::vector<std::string>> CsvRows(const std::string& csv, const std::string& prefix) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) != 0) continue;
    std::vector<std::string> fields;
    std::istringstream l(line);
    for (std::string f; std::getline(l, f, ',');) fields.push_back(f);
    rows.push_back(fields);
  }
  return rows;
}

// Reliability rows of one method and parameter whose |z| is the same on every pair: the observed
// share within k sigma is 1 where a Gaussian's share at k (the level) is at least erf(|z| / sqrt 2)
// and 0 below, on `samples` pairs.
void ExpectReliabilityOfConstantZ(const std::string& csv, const std::string& what, double z,
                                  int samples) {
  const std::vector<std::vector<std::string>> rows = CsvRows(csv, what + ",");
  const double levels[10] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95};
  ASSERT_EQ(rows.size(), 10u) << what << "\n" << csv;
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(rows[i].size(), 6u) << what;
    EXPECT_NEAR(std::stod(rows[i][3]), levels[i], 1e-9) << what;
    EXPECT_NEAR(std::erf(std::stod(rows[i][2]) / std::sqrt(2.0)), levels[i], 1e-5) << what;
    const double observed = std::erf(std::abs(z) / std::sqrt(2.0)) <= levels[i] ? 1.0 : 0.0;
    EXPECT_EQ(std::stod(rows[i][4]), observed) << what << " level " << levels[i];
    EXPECT_EQ(rows[i][5], std::to_string(samples)) << what;
  }
}

// reliability and zscores of WriteFusedResults' input, and figures whose text is plain.
void ExpectHonestSigmaFigures(const fs::path& fig) {
  for (const char* f : {"reliability.png", "zscores.png"})
    EXPECT_GT(fs::file_size(fig / f), 1000u) << f;
  const std::string rel = Slurp(fig / "reliability.csv");
  EXPECT_EQ(std::count(rel.begin(), rel.end(), '\n'), 1 + 15 * 10) << rel;
  for (const char* m : {"geometric", "dnn", "fused"})
    for (const char* p : {"alpha", "beta", "yaw", "pitch", "roll"})
      EXPECT_EQ(CsvRows(rel, std::string(m) + "," + p + ",").size(), 10u) << m << " " << p;
  // theta_d's alpha is off by 0.5 with lambda 10, theta_f's roll by 0.1 with lambda 25, theta_g
  // is the truth (alpha: lambda_g 0 on the first pair, so 29 samples).
  ExpectReliabilityOfConstantZ(rel, "dnn,alpha", 0.5 * std::sqrt(10.0), 30);
  ExpectReliabilityOfConstantZ(rel, "fused,roll", 0.1 * 5, 30);
  ExpectReliabilityOfConstantZ(rel, "geometric,alpha", 0, 29);
  const std::string z = Slurp(fig / "zscores.csv");
  const auto bins = CsvRows(z, "");
  ASSERT_EQ(bins.size(), 23u) << z;  // header, underflow, 20 bins of 0.5, overflow
  EXPECT_EQ(bins[1][0], "-inf");
  EXPECT_EQ(bins[2][0], "-5");
  EXPECT_EQ(bins[21][1], "5");
  const auto col = std::find(bins[0].begin(), bins[0].end(), "fused_roll") - bins[0].begin();
  ASSERT_LT(col, static_cast<long>(bins[0].size()));
  int total = 0;
  for (size_t b = 1; b < bins.size(); ++b) total += std::stoi(bins[b][col]);
  EXPECT_EQ(total, 30);
  for (const fs::directory_entry& e : fs::directory_iterator(fig)) {
    if (e.path().extension() != ".gp") continue;
    const std::string gp = Slurp(e.path());
    EXPECT_NE(gp.find("set termoption noenhanced"), std::string::npos) << e.path();
    // Every title says in words what the figure shows, not the file's name.
    EXPECT_EQ(gp.find("title '" + e.path().stem().string()), std::string::npos) << e.path();
    EXPECT_EQ(gp.find("title 'Fig."), std::string::npos) << e.path();
  }
}

TEST(Cli, AnalyzeWritesTheFiguresAndTheirCsv) {
  const fs::path d = Tmp("analyze");
  WriteFusedResults(d);
  const CliRun r =
      Cli("analyze '" + (d / "r.jsonl").string() + "' --out '" + (d / "fig").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* f : {"fig4_translation.png", "fig4_rotation.png", "fig5_inverse_variances.png",
                        "fig6a_h_ratio.png", "fig6b_forward.png", "fig6c_inliers.png"})
    EXPECT_GT(fs::file_size(d / "fig" / f), 1000u) << f;
  const std::string csv = Slurp(d / "fig" / "fig4.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 31);
  const std::string cal = Slurp(d / "fig" / "calibration.csv");
  EXPECT_NE(cal.find("geometric,alpha,29,100.00,100.00,0\n"), std::string::npos) << cal;  // 1 fail
  EXPECT_NE(cal.find("dnn,alpha,30,0.00,100.00,2.5\n"), std::string::npos) << cal;
  EXPECT_NE(cal.find("fused,roll,30,100.00,100.00,0.25\n"), std::string::npos) << cal;
  ExpectHonestSigmaFigures(d / "fig");
  ExpectOneLineError(Cli("analyze /nonexistent.jsonl --out '" + d.string() + "'"), "cannot read");
}

// A figure's CSV that cannot be written (fig4.csv is a folder here; a full disk reads the same) is
// a one-line error, not a figure drawn from a short file.
TEST(Cli, AnalyzeReportsACsvItCannotWrite) {
  const fs::path d = Tmp("analyze_unwritable");
  WriteFusedResults(d);
  fs::create_directories(d / "fig" / "fig4.csv");
  ExpectOneLineError(
      Cli("analyze '" + (d / "r.jsonl").string() + "' --out '" + (d / "fig").string() + "'"),
      "cannot write a figure's CSV");
}

TEST(Cli, AnalyzeDrawsThePairsWhereGeometryFailedApartInFig6a) {
  const fs::path d = Tmp("analyze_failed");
  WriteFusedResults(d);
  {
    std::ofstream out(d / "r.jsonl", std::ios::app);
    for (int i = 0; i < 3; ++i) {
      nlohmann::json j = {{"method", "fused"},
                          {"geometric_status", "ransac_failed"},
                          {"theta_g", {0, 0, 0, 0, 0}},
                          {"lambda_g", {0, 0, 0, 0, 0}},
                          {"theta_f", {1, 1, 0, 0, 0}},
                          {"lambda_f", {10, 10, 100, 100, 100}},
                          {"theta_d", {1, 1, 0, 0, 0}},
                          {"lambda_d", {10, 10, 100, 100, 100}},
                          {"theta_gt", {1.5, 1.5, 0, 0, 0}},
                          {"err_t_g", 180},
                          {"err_t_d", 20},
                          {"err_t_f", 20},
                          {"err_R_g", 180},
                          {"err_R_d", 4},
                          {"err_R_f", 4},
                          {"h_ratio", 0},
                          {"inliers", 0}};
      out << j.dump() << "\n";
    }
  }
  const CliRun r =
      Cli("analyze '" + (d / "r.jsonl").string() + "' --out '" + (d / "fig").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  // The failures are one point of their own, not binned with the pairs at h_ratio = 0.
  const std::string failed = Slurp(d / "fig" / "fig6a_h_ratio_failed.csv");
  EXPECT_NE(failed.find("\n-0.15,3,180,20,20,180,4,4\n"), std::string::npos) << failed;
  int binned = 0;
  for (const auto& row : CsvRows(Slurp(d / "fig" / "fig6a_h_ratio.csv"), "")) {
    if (row[0] == "x") continue;
    binned += std::stoi(row[1]);
    EXPECT_NE(row[3], "20") << "a failure in a bin";
  }
  EXPECT_EQ(binned, 30);
  const std::string gp = Slurp(d / "fig" / "fig6a_h_ratio.gp");
  EXPECT_NE(gp.find("geometry failed (3 pairs)"), std::string::npos) << gp;
  EXPECT_NE(gp.find("Errors against the homography inlier ratio (33 pairs)"), std::string::npos)
      << gp;
}

#ifdef UAFUSION_SHIPPED_MODEL
TEST(Cli, AnalyzeDrawsTheAttentionFigureWithTheShippedModel) {
  const fs::path d = Tmp("analyze_attention");
  const fs::path results = WriteFusedResults(d), cache = d / "cache.h5";
  ASSERT_EQ(Cli("prepare --pairs '" + (Rendered() / "pairs_with_gt.txt").string() + "' --out '" +
                cache.string() + "' --width 128 --height 96 --quiet")
                .rc,
            0);
  const std::string analyze = "analyze '" + results.string() + "' --out '" + (d / "fig").string() +
                              "' --quiet --model '" + UAFUSION_SHIPPED_MODEL + "' --cache ";
  const CliRun r = Cli(analyze + "'" + cache.string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("Fig. 8: 2 pairs"), std::string::npos) << r.out;
  EXPECT_GT(fs::file_size(d / "fig" / "fig8_attention.png"), 1000u);
  const std::string csv = Slurp(d / "fig" / "fig8.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 22);  // header + 21 percentiles
  ExpectOneLineError(Cli(analyze + "/nonexistent.h5"), "nonexistent.h5");
}
#endif
