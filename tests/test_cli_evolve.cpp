// `animat evolve`: the run directory, determinism over thread counts, SIGKILL at random moments
// then --resume ending with the uninterrupted run's best.json, refused checkpoints (truncated,
// corrupted, other settings), a finished run resumed as a no-op, SIGTERM keeping the checkpoint.
// All on the oscillator_bio stage (one segment, neural only: about 20 ms an evaluation) with small
// populations, so the file takes seconds; best_strip.png on a shortened coupling_bio run.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <random>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli.hpp"

extern char** environ;

using namespace animat;
namespace fs = std::filesystem;

namespace {

// A generation of 8 evaluations of about 20 ms each: slow enough for a kill to land inside one,
// fast enough for the whole file to take seconds.
const std::string kJob = "--stage oscillator_bio --population 8 --children 8 --no-render";

int evolve(const std::string& args, std::string* out = nullptr) { return test::run_animat("evolve " + args, out); }

std::string out_arg(const fs::path& dir) { return " --out " + test::shell_quote(dir); }

// The fitness columns of a log.jsonl (everything but wall time and who evaluated).
std::string fitness_columns(const fs::path& log) {
  std::istringstream in(test::read_file(log));
  std::string text;
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    j.erase("wall_time_s");
    j.erase("evaluator");
    text += j.dump() + "\n";
  }
  return text;
}

// Starts `animat evolve ARGS` without a shell and SIGKILLs it after `delay`; returns whether the
// process was still running when killed.
bool start_and_kill(const std::vector<std::string>& args, std::chrono::microseconds delay) {
  std::vector<std::string> argv{test::animat_binary().string(), "evolve"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, cargv[0], &fa, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  EXPECT_EQ(rc, 0);
  std::this_thread::sleep_for(delay);
  const bool alive = ::kill(pid, SIGKILL) == 0;
  int status = 0;
  waitpid(pid, &status, 0);
  return alive && WIFSIGNALED(status);
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  for (std::string w; in >> w;) v.push_back(w);
  return v;
}

}  // namespace

TEST(CliEvolve, WritesTheRunDirectory) {
  const fs::path dir = test::scratch_dir("evolve_layout");
  std::string out;
  ASSERT_EQ(evolve("--stage oscillator_bio --population 6 --children 4 --generations 3 --seed 3 --runs 2" + out_arg(dir), &out), 0)
      << out;
  for (const char* run : {"run_3", "run_4"}) {
    for (const char* f : {"log.jsonl", "best.json", "checkpoint", "fitness.png"})
      EXPECT_TRUE(fs::exists(dir / run / f)) << run << '/' << f << '\n' << out;
    EXPECT_TRUE(test::temporaries_in(dir / run).empty());
    std::istringstream log(test::read_file(dir / run / "log.jsonl"));
    std::size_t lines = 0;
    for (std::string l; std::getline(log, l); ++lines) {
      const auto j = nlohmann::json::parse(l);
      EXPECT_EQ(j.at("generation").get<std::size_t>(), lines);
      for (const char* k : {"best_fitness", "mean_fitness", "worst_fitness", "evaluations", "failures", "wall_time_s"})
        EXPECT_TRUE(j.contains(k)) << k;
      EXPECT_EQ(j.at("evaluator").get<std::string>(), "1 thread");
    }
    EXPECT_EQ(lines, 4u);  // generation 0 and 3 more
    const auto best = nlohmann::json::parse(test::read_file(dir / run / "best.json"));
    EXPECT_EQ(best.at("stage"), "oscillator_bio");
    EXPECT_EQ(best.at("genome").size(), 13u);  // Ekeberg's 9 connection weights and 4 drive weights
    EXPECT_FALSE(fs::exists(dir / run / "best_strip.png")) << "a segment without a body has no strip";
  }
  EXPECT_NE(out.find("evaluated on 1 thread"), std::string::npos) << out;
  EXPECT_NE(test::read_file(dir / "run_3/best.json"), test::read_file(dir / "run_4/best.json"));
}

TEST(CliEvolve, SameSeedSameResultOnOneAndTwoThreads) {
  const fs::path one = test::scratch_dir("evolve_t1"), two = test::scratch_dir("evolve_t2");
  const std::string job = "--stage oscillator_bio --population 10 --children 8 --generations 5 --seed 7 --runs 2 --no-render";
  std::string out;
  ASSERT_EQ(evolve(job + " --threads 1" + out_arg(one), &out), 0) << out;
  ASSERT_EQ(evolve(job + " --threads 2" + out_arg(two), &out), 0) << out;
  EXPECT_NE(out.find("evaluated on 2 threads"), std::string::npos) << out;
  for (const char* run : {"run_7", "run_8"}) {
    EXPECT_EQ(fitness_columns(one / run / "log.jsonl"), fitness_columns(two / run / "log.jsonl")) << run;
    EXPECT_EQ(test::read_file(one / run / "best.json"), test::read_file(two / run / "best.json")) << run;
  }
  // And a run made alongside another is the run made alone.
  const fs::path alone = test::scratch_dir("evolve_alone");
  ASSERT_EQ(evolve("--stage oscillator_bio --population 10 --children 8 --generations 5 --seed 8 --no-render" +
                   out_arg(alone), &out), 0) << out;
  EXPECT_EQ(test::read_file(one / "run_8/best.json"), test::read_file(alone / "run_8/best.json"));
}

// SIGKILL at random moments (the first generation, the middle, near the end), each followed by a
// --resume that is killed in turn, then a last --resume to the end: best.json and the fitness
// columns are those of the uninterrupted run. The kill times come from a seed printed on failure.
TEST(CliEvolve, KilledAtRandomMomentsAndResumedEndsAsUninterrupted) {
  const std::uint64_t seed = std::random_device{}();
  SCOPED_TRACE("kill-time seed " + std::to_string(seed) + " (set ANIMAT_KILL_SEED to repeat)");
  std::uint64_t used = seed;
  if (const char* s = std::getenv("ANIMAT_KILL_SEED")) used = std::stoull(s);
  std::mt19937_64 rng(used);

  const fs::path ref = test::scratch_dir("evolve_kill_ref");
  std::string out;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(evolve(kJob + " --generations 10 --seed 11" + out_arg(ref), &out), 0) << out;
  const auto total = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0);

  const fs::path dir = test::scratch_dir("evolve_kill");
  std::vector<std::string> args = split(kJob + " --generations 10 --seed 11 --out " + dir.string());
  std::vector<std::string> resume = args;
  resume.push_back("--resume");
  // First: killed early, most likely inside generation 0 (before any checkpoint exists).
  std::uniform_int_distribution<long> early(0, std::max<long>(1, static_cast<long>(total.count() / 20)));
  int killed = 0;
  killed += start_and_kill(args, std::chrono::microseconds(early(rng)));
  // Then: resumed and killed at random moments, the last one near the end of what is left.
  for (int k = 0; k < 4; ++k) {
    std::uniform_int_distribution<long> anywhere(0, static_cast<long>(total.count()));
    killed += start_and_kill(resume, std::chrono::microseconds(anywhere(rng)));
  }
  std::uniform_int_distribution<long> late(static_cast<long>(total.count() * 8 / 10), static_cast<long>(total.count()));
  killed += start_and_kill(resume, std::chrono::microseconds(late(rng)));
  ASSERT_EQ(evolve(kJob + " --seed 11 --resume" + out_arg(dir), &out), 0) << out;
  EXPECT_GE(killed, 1) << "no kill landed while the job ran";
  EXPECT_EQ(test::read_file(dir / "run_11/best.json"), test::read_file(ref / "run_11/best.json"));
  EXPECT_EQ(fitness_columns(dir / "run_11/log.jsonl"), fitness_columns(ref / "run_11/log.jsonl"));
}

TEST(CliEvolve, RefusesTruncatedAndCorruptedCheckpoints) {
  const fs::path dir = test::scratch_dir("evolve_bad_ck");
  const std::string job = "--stage oscillator_bio --population 6 --children 4 --seed 5 --no-render" + out_arg(dir);
  std::string out;
  ASSERT_EQ(evolve(job + " --generations 3", &out), 0) << out;
  const fs::path ck = dir / "run_5/checkpoint";
  const std::string good = test::read_file(ck);
  ASSERT_GT(good.size(), 100u);

  test::write_file(ck, good.substr(0, good.size() * 2 / 3));
  EXPECT_EQ(evolve(job + " --resume --generations 5", &out), 1) << out;
  EXPECT_NE(out.find(ck.string()), std::string::npos) << out;
  EXPECT_NE(out.find("truncated"), std::string::npos) << out;

  std::string bad = good;
  bad[bad.size() / 2] = static_cast<char>(bad[bad.size() / 2] ^ 0x01);
  test::write_file(ck, bad);
  EXPECT_EQ(evolve(job + " --resume --generations 5", &out), 1) << out;
  EXPECT_NE(out.find(ck.string()), std::string::npos) << out;
  EXPECT_NE(out.find("corrupted"), std::string::npos) << out;
  EXPECT_EQ(test::read_file(ck), bad) << "a refused checkpoint is left as it is";

  test::write_file(ck, "");
  EXPECT_EQ(evolve(job + " --resume", &out), 1) << out;
  EXPECT_NE(out.find(ck.string()), std::string::npos) << out;
}

TEST(CliEvolve, ResumeRefusesOtherSettingsAndIsANoOpWhenFinished) {
  const fs::path dir = test::scratch_dir("evolve_resume");
  const std::string job = "--stage oscillator_bio --population 6 --children 4 --seed 5 --no-render" + out_arg(dir);
  std::string out;
  ASSERT_EQ(evolve(job + " --generations 3", &out), 0) << out;
  const std::string best = test::read_file(dir / "run_5/best.json");
  EXPECT_EQ(evolve(job, &out), 1) << "a second run without --resume is refused";
  EXPECT_NE(out.find("--resume"), std::string::npos) << out;

  ASSERT_EQ(evolve(job + " --resume", &out), 0) << out;
  EXPECT_NE(out.find("nothing to do"), std::string::npos) << out;
  EXPECT_EQ(test::read_file(dir / "run_5/best.json"), best);

  EXPECT_EQ(evolve("--stage oscillator_bio --population 9 --generations 3 --seed 5 --no-render --resume" + out_arg(dir), &out), 1);
  EXPECT_NE(out.find("--population"), std::string::npos) << out;
  EXPECT_EQ(evolve("--stage oscillator_bio --p-mut 0.3 --seed 5 --no-render --resume" + out_arg(dir), &out), 1);
  EXPECT_NE(out.find("--p-mut"), std::string::npos) << out;
  EXPECT_EQ(evolve("--stage oscillator_bio --set drive.global=0.3 --seed 5 --no-render --resume" + out_arg(dir), &out), 1);
  EXPECT_NE(out.find("--set"), std::string::npos) << out;

  // Extending a run continues it: the result is the run made with 6 generations from the start.
  ASSERT_EQ(evolve(job + " --resume --generations 6", &out), 0) << out;
  const fs::path whole = test::scratch_dir("evolve_whole");
  ASSERT_EQ(evolve("--stage oscillator_bio --population 6 --children 4 --generations 6 --seed 5 --no-render" + out_arg(whole), &out), 0);
  EXPECT_EQ(test::read_file(dir / "run_5/best.json"), test::read_file(whole / "run_5/best.json"));
}

TEST(CliEvolve, ValidatesEveryNumber) {
  const fs::path dir = test::scratch_dir("evolve_flags");
  std::string out;
  for (const std::string bad : {"--population 1", "--population x", "--children 0", "--p-xover 1.5", "--p-mut -0.1",
                                "--mutation-range 3", "--generations 0", "--threads 0", "--runs 0", "--seed -1"}) {
    EXPECT_NE(evolve("--stage oscillator_bio --seed 1 " + bad + out_arg(dir), &out), 0) << bad;
    EXPECT_NE(out.find(split(bad)[0]), std::string::npos) << bad << ": " << out;
  }
  EXPECT_EQ(evolve("--stage oscillator_bio --seed 1 --set simulation.duration_s=-1" + out_arg(dir), &out), 1);
  EXPECT_NE(out.find("simulation.duration_s"), std::string::npos) << out;
  EXPECT_EQ(evolve("--stage oscillator_bio --seed 1 --set nokey=1" + out_arg(dir), &out), 1);
  EXPECT_NE(out.find("nokey"), std::string::npos) << out;
  EXPECT_EQ(evolve("--stage oscillator_bio --seed 1 --from " + test::shell_quote(dir / "missing.json") + out_arg(dir), &out), 1);
  EXPECT_NE(out.find("missing.json"), std::string::npos) << out;
  EXPECT_EQ(evolve("--stage oscillator_bio --seed 1 --scene " + test::shell_quote(test::shipped_scene("lamprey_swim.toml")) +
                   out_arg(dir), &out), 1);
  EXPECT_NE(out.find("neural.segments"), std::string::npos) << out;
  EXPECT_NE(evolve("--stage nosuch --seed 1" + out_arg(dir), &out), 0);
  EXPECT_NE(out.find("--stage"), std::string::npos) << out;
}

// `animat evolve ARGS` in the background, sent `sig` once its log.jsonl has `lines` lines (so the
// signal lands inside a generation, after the handlers are in place, however loaded the machine).
std::string signal_after(const std::string& args, const fs::path& log, int lines, const char* sig) {
  return test::shell_quote(test::animat_binary()) + " evolve " + args + " 2>&1 & pid=$!; i=0; while [ \"$(cat " +
         test::shell_quote(log) + " 2>/dev/null | wc -l)\" -lt " + std::to_string(lines) +
         " ] && [ $i -lt 3000 ]; do sleep 0.02; i=$((i+1)); done; kill -" + sig + " $pid; wait $pid";
}

TEST(CliEvolve, SigtermAndSighupKeepTheLastCheckpointAndNoTemporaries) {
  const fs::path dir = test::scratch_dir("evolve_term");
  const fs::path log = dir / "run_2/log.jsonl";
  const std::string job = kJob + " --generations 400 --seed 2" + out_arg(dir);
  std::string out;
  EXPECT_EQ(test::run_command(signal_after(job, log, 3, "TERM"), &out), 143) << out;
  EXPECT_NE(out.find("interrupted by SIGTERM"), std::string::npos) << out;
  EXPECT_TRUE(test::temporaries_in(dir / "run_2").empty());
  ASSERT_TRUE(fs::exists(dir / "run_2/checkpoint")) << out;
  const std::string kept_log = test::read_file(log);
  const auto kept = static_cast<std::size_t>(std::count(kept_log.begin(), kept_log.end(), '\n'));
  // The checkpoint it kept resumes, and the resumed job stops the same way on SIGHUP.
  EXPECT_EQ(test::run_command(signal_after(job + " --resume", log, static_cast<int>(kept) + 2, "HUP"), &out), 129) << out;
  EXPECT_NE(out.find("resumed after generation " + std::to_string(kept - 1)), std::string::npos) << out;
  EXPECT_NE(out.find("interrupted by SIGHUP"), std::string::npos) << out;
  EXPECT_TRUE(test::temporaries_in(dir / "run_2").empty());
}

// A stage with a body ends with the best controller's strip; the trace drawn is not left behind.
TEST(CliEvolve, BodyStageEndsWithFitnessPlotAndBestStrip) {
  const fs::path dir = test::scratch_dir("evolve_strip");
  std::string out;
  ASSERT_EQ(evolve("--stage coupling_bio --population 2 --children 1 --generations 1 --seed 1 "
                   "--set simulation.duration_s=2 --set analysis.settle_s=1" + out_arg(dir), &out), 0) << out;
  for (const char* f : {"log.jsonl", "best.json", "checkpoint", "fitness.png", "best_strip.png"})
    EXPECT_TRUE(fs::exists(dir / "run_1" / f)) << f << '\n' << out;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "run_1")) names.push_back(e.path().filename().string());
  EXPECT_EQ(names.size(), 5u) << testing::PrintToString(names);
}
