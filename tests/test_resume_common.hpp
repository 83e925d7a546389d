#pragma once
// Shared by tests/test_resume_*.cpp and tests/test_mpi_*.cpp: a tiny study, running `ttb` as a
// child process (fork/exec, so a test can signal it), and comparing two output directories
// (CSV files byte for byte, every HDF5 dataset and attribute by value bytes).
#include <H5Cpp.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "models/tiny_study.hpp"

namespace ttb_test {

namespace fs = std::filesystem;

// 2 speeds x 2 settlements; run with --lanes 1 --realisations 12 it is 48 batches of one
// realisation (~2-3 s on one core), long enough to be stopped partway with a few batches done.
// Under ASan + UBSan (TTB_SANITIZE) 4 realisations, 16 batches: a batch there costs ~4x Release
// (0.46 vs 0.11 CPU s, measured), and every run of these tests is a whole study. What the tests
// prove (a run stopped after k <= 6 batch files resumes to byte-identical outputs, the stop
// message counts the flushed files, refusals leave the checkpoint alone) needs only more batches
// than k with time left after the k-th: 16 leave >= 10 batch times (~4.6 s). Release runs 48.
#ifdef TTB_SANITIZE
inline constexpr int kTinyRealisations = 4;
#else
inline constexpr int kTinyRealisations = 12;
#endif
inline constexpr std::size_t kTinyCases = 4;  // 2 speeds x 2 settlements
inline const std::string kTinyStudy = tiny_study_toml(kTinyRealisations);
inline constexpr std::size_t kTinyBatches = kTinyCases * kTinyRealisations;  // at --lanes 1

// A scratch directory for this test process: ctest runs every TEST as its own process, in
// parallel (-j), so names must not collide. Removed at exit unless a test failed (the logs in
// it are then the evidence).
class ScratchCleanup : public ::testing::Environment {
 public:
  explicit ScratchCleanup(fs::path dir) : dir_(std::move(dir)) {}
  void TearDown() override {
    if (!::testing::UnitTest::GetInstance()->Failed()) {
      std::error_code ec;
      fs::remove_all(dir_, ec);
    }
  }

 private:
  fs::path dir_;
};

inline fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::path(TTB_TEST_TMP) / (name + "-" + std::to_string(::getpid()));
  ::testing::AddGlobalTestEnvironment(new ScratchCleanup(dir));
  return dir;
}

inline fs::path write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p;
}

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Starts `args` (args[0] is the program) with stdout and stderr into `log`.
inline pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Exit code of the child; 128 + signal when it died of a signal (the shell's convention).
inline int wait_exit(pid_t pid) {
  int st = 0;
  if (waitpid(pid, &st, 0) != pid) return -1;
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -1;
}

inline int run_command(const std::vector<std::string>& args, const fs::path& log) {
  return wait_exit(spawn(args, log));
}

// Finished batch files (b*.bin) in a checkpoint directory.
inline std::size_t batch_files(const fs::path& checkpoint) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(checkpoint / "batches", ec)) {
    const auto name = e.path().filename().string();
    if (name.size() == 14 && name[0] == 'b' && name.ends_with(".bin")) ++n;
  }
  return n;
}

// Polls until `checkpoint` holds at least `n` batch files or the child has exited (returns
// false then; the child is reaped and its code stored in *exit_code). 60 s guard.
inline bool wait_for_batches(pid_t pid, const fs::path& checkpoint, std::size_t n, int* exit_code) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    if (batch_files(checkpoint) >= n) return true;
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) {
      *exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

// Runs `args` (output to `log`) until `checkpoint` holds at least `n` batch files, then sends
// `sig`: success when the run then ends with 128 + sig (ttb's own status for SIGINT/SIGTERM,
// the shell's for a signal that kills it), otherwise what happened, with the log.
inline ::testing::AssertionResult interrupt_after_batches(const std::vector<std::string>& args,
                                                          const fs::path& checkpoint, std::size_t n,
                                                          const fs::path& log, int sig = SIGINT) {
  const pid_t pid = spawn(args, log);
  int early = -1;
  if (!wait_for_batches(pid, checkpoint, n, &early))
    return ::testing::AssertionFailure()
           << "ended (exit " << early << ") before " << n << " batch files appeared:\n"
           << read_file(log);
  if (kill(pid, sig) != 0) return ::testing::AssertionFailure() << "kill failed";
  const int rc = wait_exit(pid);
  if (rc != 128 + sig)
    return ::testing::AssertionFailure()
           << "exit " << rc << " after signal " << sig << ", expected " << 128 + sig << ":\n"
           << read_file(log);
  return ::testing::AssertionSuccess();
}

// `mpirun -np ranks` in front of `args` (as root and oversubscribed: CI runs as root on 2 cores).
inline std::vector<std::string> mpirun(int ranks, const std::vector<std::string>& args) {
  std::vector<std::string> a = {"mpirun", "--allow-run-as-root", "--oversubscribe", "-np",
                                std::to_string(ranks)};
  a.insert(a.end(), args.begin(), args.end());
  return a;
}

// Why a rank-independence test of the Release build cannot run here ("" when it can): no MPI
// in this build, an ASan + UBSan build (OpenMPI's own allocations need LeakSanitizer
// suppressions, tests/test_mpi_study.cpp sets them up; the rank independence is a property of
// the code, checked in Release), or no mpirun on PATH.
inline std::string release_mpi_skip_reason() {
#if !defined(TTB_HAVE_MPI)
  return "built without MPI (TTB_HAVE_MPI unset)";
#elif defined(TTB_SANITIZE)
  return "MPI case runs in the Release build";
#else
  return std::system("command -v mpirun > /dev/null 2>&1") == 0 ? "" : "no mpirun";
#endif
}

// ---- HDF5: every dataset and attribute as (path -> value bytes) ----

inline std::string h5_bytes_of_strings(std::vector<char*>& ptrs) {
  std::string out;
  for (char* p : ptrs) {
    out += p != nullptr ? p : "<null>";
    out += '\0';
  }
  return out;
}

template <class Obj>
void h5_read(Obj& obj, const H5::DataType& type, void* buf) {
  if constexpr (std::is_same_v<Obj, H5::DataSet>) {
    obj.read(buf, type);
  } else {
    obj.read(type, buf);
  }
}

template <class Obj>
std::string h5_value(Obj& obj, const H5::DataType& type, const H5::DataSpace& space) {
  const auto n = static_cast<std::size_t>(space.getSimpleExtentNpoints());
  if (type.getClass() == H5T_STRING && H5Tis_variable_str(type.getId()) > 0) {
    std::vector<char*> ptrs(n, nullptr);
    const H5::StrType mem(H5::PredType::C_S1, H5T_VARIABLE);
    h5_read(obj, mem, ptrs.data());
    std::string s = h5_bytes_of_strings(ptrs);
    for (char* p : ptrs) H5free_memory(p);
    return s;
  }
  std::string buf(n * type.getSize(), '\0');
  if (n == 0) return buf;
  h5_read(obj, type, buf.data());
  return buf;
}

inline void h5_attributes(H5::H5Object& obj, const std::string& path,
                          std::map<std::string, std::string>& out) {
  const int n = obj.getNumAttrs();
  for (int i = 0; i < n; ++i) {
    H5::Attribute a = obj.openAttribute(static_cast<unsigned>(i));
    H5::DataType t = a.getDataType();
    H5::DataSpace s = a.getSpace();
    out[path + "@" + a.getName()] = h5_value(a, t, s);
  }
}

inline void h5_walk(H5::Group& g, const std::string& path,
                    std::map<std::string, std::string>& out) {
  h5_attributes(g, path, out);
  for (hsize_t i = 0; i < g.getNumObjs(); ++i) {
    const std::string name = g.getObjnameByIdx(i);
    const std::string child = path + "/" + name;
    if (g.childObjType(name) == H5O_TYPE_GROUP) {
      H5::Group sub = g.openGroup(name);
      h5_walk(sub, child, out);
    } else if (g.childObjType(name) == H5O_TYPE_DATASET) {
      H5::DataSet ds = g.openDataSet(name);
      H5::DataType t = ds.getDataType();
      H5::DataSpace s = ds.getSpace();
      out[child] = h5_value(ds, t, s);
      h5_attributes(ds, child, out);
    }
  }
}

inline std::map<std::string, std::string> h5_contents(const fs::path& file) {
  std::map<std::string, std::string> out;
  H5::H5File f(file.string(), H5F_ACC_RDONLY);
  H5::Group root = f.openGroup("/");
  h5_walk(root, "", out);
  return out;
}

// Provenance attributes that describe how and when a run went, not what it computed: the
// time it was written, the wall time, and the thread/rank counts (which the results do not
// depend on, tests/test_ensemble_runner.cpp and test_mpi_study.cpp). Everything else must
// be equal byte for byte.
inline const std::set<std::string> kExemptH5 = {"/provenance@created_utc",
                                                "/provenance@wall_time_s", "/provenance@threads",
                                                "/provenance@ranks"};

// Every CSV byte-equal, results.h5 equal in every dataset and attribute except kExemptH5,
// and no file present in one directory only. `csv_files`: 4 (realisations, percentiles,
// exceedance, allowable), more with subset.csv / sensitivity.csv / precision.csv.
// `also_exempt`: further results.h5 keys a comparison allows to differ (e.g.
// "/provenance@lanes" between runs at different lane widths).
inline void expect_same_outputs(const fs::path& a, const fs::path& b, std::size_t csv_files = 4,
                                const std::set<std::string>& also_exempt = {}) {
  std::set<std::string> names_a, names_b;
  for (const auto& e : fs::directory_iterator(a)) names_a.insert(e.path().filename().string());
  for (const auto& e : fs::directory_iterator(b)) names_b.insert(e.path().filename().string());
  EXPECT_EQ(names_a, names_b) << a << " vs " << b;
  std::size_t csvs = 0;
  for (const auto& name : names_a) {
    if (!name.ends_with(".csv")) continue;
    ++csvs;
    EXPECT_TRUE(read_file(a / name) == read_file(b / name)) << name << " differs";
  }
  EXPECT_EQ(csvs, csv_files);
  const auto ha = h5_contents(a / "results.h5"), hb = h5_contents(b / "results.h5");
  EXPECT_GT(ha.size(), 20u);  // the walk saw the file's datasets, not an empty root
  std::size_t compared = 0;
  for (const auto& [key, value] : ha) {
    const auto it = hb.find(key);
    if (it == hb.end()) {
      ADD_FAILURE() << "results.h5: " << key << " missing in " << b;
      continue;
    }
    if (kExemptH5.count(key) != 0 || also_exempt.count(key) != 0) continue;
    ++compared;
    EXPECT_TRUE(value == it->second) << "results.h5: " << key << " differs";
  }
  EXPECT_EQ(ha.size(), hb.size());
  EXPECT_GT(compared, 20u);
}

}  // namespace ttb_test
