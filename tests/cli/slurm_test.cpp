// A real Slurm (issue 17): Debian 12's slurmctld and slurmd (22.05) started on
// this one machine without systemd or munge (auth/none, cred/none), state,
// spool and logs in a temporary folder. scripts/farm/slurm-render.sh submits a
// 4-task render array and its merge; the merged image must equal one
// process's render bit for bit; a task stopped by the scheduler (SIGTERM)
// writes its shard, requeues itself and resumes it, and the image is still the
// same. The daemons the test started are stopped by their process ids.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "io/exr.h"
#include "support/cli_runner.h"

using namespace ember;
using namespace ember::test;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = EMBER_TEST_SCENES;
const fs::path kSource = EMBER_SOURCE_DIR;

int sh(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

std::string shOut(const std::string& cmd) {
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[256];
    while (size_t n = std::fread(buf, 1, sizeof(buf), p)) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

// A one-node cluster on localhost, for one test.
class LocalSlurm {
 public:
  explicit LocalSlurm(const fs::path& dir) : dir_(dir) {
    fs::create_directories(dir / "state");
    fs::create_directories(dir / "spool");
    const int port = 17000 + int(::getpid() % 2000) * 2;  // another test run's cluster keeps its own ports
    writeText(dir / "slurm.conf", fmt::format(R"(ClusterName=embertest
SlurmctldHost=localhost
SlurmctldPort={}
SlurmdPort={}
AuthType=auth/none
AuthInfo=cred_expire=10
CredType=cred/none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
SlurmUser=root
SlurmdUser=root
StateSaveLocation={}/state
SlurmdSpoolDir={}/spool
SlurmctldPidFile={}/slurmctld.pid
SlurmdPidFile={}/slurmd.pid
SlurmctldLogFile={}/slurmctld.log
SlurmdLogFile={}/slurmd.log
ReturnToService=2
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=1
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
NodeName=localhost CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
)", port, port + 1, dir.string(), dir.string(), dir.string(), dir.string(), dir.string(), dir.string()));
    env_ = "SLURM_CONF='" + (dir / "slurm.conf").string() + "' ";
    started_ = sh(env_ + "slurmctld -f '" + (dir / "slurm.conf").string() + "'") == 0 &&
               sh(env_ + "slurmd -N localhost -f '" + (dir / "slurm.conf").string() + "'") == 0;
    for (int i = 0; started_ && i < 60 && !idle_; ++i) {
      idle_ = shOut(env_ + "sinfo -h -o %T 2>/dev/null").rfind("idle", 0) == 0;
      if (!idle_) std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
  }
  ~LocalSlurm() {
    for (const char* f : {"slurmd.pid", "slurmctld.pid"}) {
      const std::string pid = slurp(dir_ / f);
      if (!pid.empty()) ::kill(std::stoi(pid), SIGTERM);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  bool ready() const { return idle_; }
  const std::string& env() const { return env_; }
  std::string log() const { return slurp(dir_ / "slurmctld.log") + slurp(dir_ / "slurmd.log"); }
  // Waits until no job is queued or running; false after `seconds`.
  bool waitIdle(int seconds) const {
    for (int i = 0; i < seconds * 2; ++i) {
      if (shOut(env_ + "squeue -h 2>/dev/null").empty()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    return false;
  }

 private:
  fs::path dir_;
  std::string env_;
  bool started_ = false, idle_ = false;
};

void expectSameImage(const fs::path& a, const fs::path& b) {
  Image x = readExr(a), y = readExr(b);
  ASSERT_EQ(x.rgb.size(), y.rgb.size());
  for (size_t i = 0; i < x.rgb.size(); ++i) ASSERT_EQ(x.rgb[i], y.rgb[i]) << "pixel " << i;
}

}  // namespace

TEST(Slurm, ArrayRenderAndMergeEqualOneRenderEvenWithAStoppedTask) {
  if (sh("command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v sbatch >/dev/null") != 0)
    GTEST_SKIP() << "Slurm is not installed (Debian: slurmctld slurmd slurm-client)";
  if (::geteuid() != 0) GTEST_SKIP() << "starting slurmd needs root";
  const fs::path dir = freshWorkDir("ember_slurm_test", "cluster");
  LocalSlurm slurm(dir / "slurm");
  ASSERT_TRUE(slurm.ready()) << "the local cluster did not come up:\n" << slurm.log();
  const std::string scene = (kScenes / "explosion-scatter-thin.json").string();
  // The scene with a small film (the script passes no overrides), its VDB by absolute path.
  ASSERT_EQ(sh(fmt::format("sed -e 's/\"width\": 256/\"width\": 64/' -e 's/\"height\": 256/\"height\": 48/' "
                           "-e 's|\"explosion.vdb\"|\"{}\"|' '{}' > '{}'",
                           (kScenes / "explosion.vdb").string(), scene, (dir / "s.json").string())),
            0);
  CliResult single = runEmber(fmt::format("render '{}' --spp 16 -o single.exr --quiet --no-preview", (dir / "s.json").string()), dir);
  ASSERT_EQ(single.exitCode, 0) << single.err;

  const std::string farm = fmt::format("{}'{}' '{}' --spp 16 --tasks 4 --dir '{}' --out merged.exr --ember '{}'", slurm.env(),
                                       (kSource / "scripts/farm/slurm-render.sh").string(), (dir / "s.json").string(),
                                       (dir / "farm").string(), EMBER_BINARY);
  ASSERT_EQ(sh(farm + " > '" + (dir / "submit.txt").string() + "' 2>&1"), 0) << slurp(dir / "submit.txt");
  ASSERT_TRUE(slurm.waitIdle(240)) << "the jobs did not finish:\n" << slurm.log();
  ASSERT_TRUE(fs::exists(dir / "farm/merged.exr")) << slurp(dir / "farm/merge.log") << slurp(dir / "farm/task-0.log");
  expectSameImage(dir / "farm/merged.exr", dir / "single.exr");
  EXPECT_NE(shOut("'" + (kSource / "scripts/farm/progress.sh").string() + "' '" + (dir / "farm").string() + "'")
                .find("shards done 4/4, 16/16 spp"),
            std::string::npos);

  // A task stopped mid-way: two tasks of many samples, task 0 signalled once its shard has a checkpoint.
  CliResult longer = runEmber(fmt::format("render '{}' --spp 400 -o single400.exr --quiet --no-preview", (dir / "s.json").string()), dir);
  ASSERT_EQ(longer.exitCode, 0) << longer.err;
  const std::string farm2 = fmt::format("{}'{}' '{}' --spp 400 --tasks 2 --dir '{}' --out merged.exr --ember '{}'", slurm.env(),
                                        (kSource / "scripts/farm/slurm-render.sh").string(), (dir / "s.json").string(),
                                        (dir / "farm2").string(), EMBER_BINARY);
  const std::string submitted = shOut(farm2 + " 2>&1");
  const size_t at = submitted.find("render array ");
  ASSERT_NE(at, std::string::npos) << submitted;
  const std::string array = submitted.substr(at + 13, submitted.find(' ', at + 13) - at - 13);
  // Running, then SIGTERM to the task's processes as a preemption or time limit sends it.
  bool running = false;
  for (int i = 0; i < 120 && !running; ++i) {
    running = shOut(slurm.env() + "squeue -h -j " + array + "_0 -o %T 2>/dev/null").rfind("RUNNING", 0) == 0;
    if (!running) std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  ASSERT_TRUE(running) << slurm.log();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(sh(slurm.env() + "scancel --full --signal=TERM " + array + "_0"), 0);
  ASSERT_TRUE(slurm.waitIdle(300)) << "the jobs did not finish:\n" << slurm.log();
  EXPECT_NE(slurp(dir / "farm2/task-0.log").find("requeued"), std::string::npos) << slurp(dir / "farm2/task-0.log");
  ASSERT_TRUE(fs::exists(dir / "farm2/merged.exr")) << slurp(dir / "farm2/merge.log");
  expectSameImage(dir / "farm2/merged.exr", dir / "single400.exr");
}
