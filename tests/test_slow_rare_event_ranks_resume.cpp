// A study with subset simulation and Sobol indices (statistics.method = "subset",
// [statistics.sensitivity]) gives the same outputs — every CSV byte, subset.csv and
// sensitivity.csv included, and every results.h5 value — when resumed after an interrupt and
// under `mpirun -np 2` (the subset and Sobol work runs on rank 0 after the rows are gathered,
// and is recomputed after a resume; ensemble/subset_study.hpp, sensitivity_study.hpp). The
// MPI case is skipped without MPI or mpirun. Labelled slow: three runs of ~150 passages each.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "test_resume_common.hpp"

namespace {

using namespace ttb_test;

const fs::path kTmp = scratch_dir("rare_event_ranks_resume");
constexpr int kRealisations = 16;  // at --lanes 1 (random parameters): 16 batches

std::string rare_event_study() {
  const std::string t = ttb_test::tiny_gaussian_case_toml(kRealisations);
  return t + R"(
[statistics]
method = "subset"
[statistics.subset]
metric = "carbody_acc_m_s2"
limit = 1.2
samples_per_level = 20
level_probability = 0.1
max_levels = 2
[statistics.sensitivity]
rows = 8
bootstrap = 50

[[random]]
key = "bridge.spans.second_moment_m4"
distribution = "lognormal"
mean = 15.0
cov = 0.2
)";
}

std::vector<std::string> study(const fs::path& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {TTB_EXE, "study",      (kTmp / "rare.toml").string(),
                                "--out", out.string(), "--threads",
                                "1",     "--no-plots"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

const fs::path& reference() {
  static const fs::path out = [] {
    write_file(kTmp / "rare.toml", rare_event_study());
    const fs::path o = kTmp / "ref";
    fs::remove_all(o);
    const int rc = run_command(study(o), kTmp / "ref.log");
    EXPECT_EQ(rc, 0) << read_file(kTmp / "ref.log");
    return o;
  }();
  return out;
}

TEST(RareEventStudy, ResumeGivesTheSameOutputs) {
  const fs::path& ref = reference();
  ASSERT_TRUE(fs::exists(ref / "subset.csv"));
  ASSERT_TRUE(fs::exists(ref / "sensitivity.csv"));
  const fs::path out = kTmp / "resumed";
  const fs::path ckpt = kTmp / "resumed.partial";
  fs::remove_all(out);
  fs::remove_all(ckpt);
  ASSERT_TRUE(interrupt_after_batches(study(out), ckpt, 4, kTmp / "first.log"));
  const int rc = run_command(study(out, {"--resume"}), kTmp / "resumed.log");
  ASSERT_EQ(rc, 0) << read_file(kTmp / "resumed.log");
  expect_same_outputs(ref, out, 6);
}

TEST(RareEventStudy, TwoRanksEqualOneProcess) {
  if (const std::string why = release_mpi_skip_reason(); !why.empty()) GTEST_SKIP() << why;
  const fs::path& ref = reference();
  const fs::path out = kTmp / "two";
  fs::remove_all(out);
  const int rc = run_command(mpirun(2, study(out)), kTmp / "two.log");
  ASSERT_EQ(rc, 0) << read_file(kTmp / "two.log");
  expect_same_outputs(ref, out, 6);
}

}  // namespace
