// `animat evolve`: the run directory, determinism over thread counts, SIGKILL at random moments
// then --resume ending with the uninterrupted run's best.json, refused checkpoints (truncated,
// corrupted, other settings, counts near 2^64, the size bound), a finished run resumed as a no-op, the lock, no
// earlier result overwritten, stale temporaries removed, the envelope's log length. Signals:
// test_cli_signals.cpp.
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
#include <cstdio>
#include <cstdlib>
#include <map>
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

// Lines of a log.jsonl: generations committed (the log is committed with the checkpoint).
long log_lines(const fs::path& log) {
  if (!fs::exists(log)) return 0;
  const std::string text = test::read_file(log);
  return static_cast<long>(std::count(text.begin(), text.end(), '\n'));
}

// Starts `animat evolve ARGS` without a shell, waits until `log` holds `lines` lines (at once for
// 0), then `delay` more, and SIGKILLs it: a kill at a chosen generation, at a random moment inside
// the next one, however loaded the machine. Returns whether the process was still running.
bool start_and_kill(const std::vector<std::string>& args, const fs::path& log, long lines,
                    std::chrono::microseconds delay) {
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
  int status = 0;
  for (int polls = 0; lines > 0 && log_lines(log) < lines && polls < 60000; ++polls) {
    if (waitpid(pid, &status, WNOHANG) == pid) return false;  // ended before: nothing to kill
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(delay);
  const bool alive = ::kill(pid, SIGKILL) == 0;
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
  ASSERT_EQ(
      evolve("--stage oscillator_bio --population 6 --children 4 --generations 3 --seed 3 --runs 2" + out_arg(dir),
             &out),
      0)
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
  const std::string job =
      "--stage oscillator_bio --population 10 --children 8 --generations 5 --seed 7 --runs 2 --no-render";
  std::string out;
  ASSERT_EQ(evolve(job + " --threads 1" + out_arg(one), &out), 0) << out;
  ASSERT_EQ(evolve(job + " --threads 2" + out_arg(two), &out), 0) << out;
  EXPECT_NE(out.find("evaluated on 2 threads"), std::string::npos) << out;
  for (const char* run : {"run_7", "run_8"}) {
    EXPECT_EQ(test::evolve_fitness_columns(one / run / "log.jsonl"),
              test::evolve_fitness_columns(two / run / "log.jsonl"))
        << run;
    EXPECT_EQ(test::read_file(one / run / "best.json"), test::read_file(two / run / "best.json")) << run;
  }
  // And a run made alongside another is the run made alone.
  const fs::path alone = test::scratch_dir("evolve_alone");
  ASSERT_EQ(evolve("--stage oscillator_bio --population 10 --children 8 --generations 5 --seed 8 --no-render" +
                       out_arg(alone),
                   &out),
            0)
      << out;
  EXPECT_EQ(test::read_file(one / "run_8/best.json"), test::read_file(alone / "run_8/best.json"));
}

// Genomes evaluated in lanes (--lanes; the oscillator stages step them in one network) give the
// run they give one at a time, on every update kernel, and a resume with another --lanes continues
// that same run.
// Every stage with a body on both mechanics and every update kernel: lanes hand each thread
// several genomes, evaluated one after the other, and every result is the one of --lanes 1.
TEST(CliEvolve, EveryStageOnBothBackendsGivesTheSameResultWithLanes) {
  std::string out;
  for (const std::string stage : {"oscillator_bio", "coupling", "coupling_bio", "feedback", "walking"})
    for (const std::string backend : {"ode", "reference"}) {
      if (stage == "oscillator_bio" && backend == "reference") continue;  // no body
      const std::string job = "--stage " + stage + (stage == "oscillator_bio" ? "" : " --backend " + backend) +
                              " --population 4 --children 4 --generations 1 --seed 2 --no-render --set "
                              "simulation.duration_s=1 --set analysis.settle_s=0.5";
      const fs::path one = test::scratch_dir("evolve_all_l1_" + stage + backend),
                     lanes = test::scratch_dir("evolve_all_l3_" + stage + backend);
      ASSERT_EQ(evolve(job + " --lanes 1" + out_arg(one), &out), 0) << stage << ' ' << backend << '\n' << out;
      ASSERT_EQ(evolve(job + " --lanes 3 --threads 2" + out_arg(lanes), &out), 0) << stage << ' ' << backend << '\n'
                                                                                  << out;
      EXPECT_EQ(test::evolve_fitness_columns(one / "run_2/log.jsonl"),
                test::evolve_fitness_columns(lanes / "run_2/log.jsonl"))
          << stage << ' ' << backend;
      EXPECT_EQ(test::read_file(one / "run_2/best.json"), test::read_file(lanes / "run_2/best.json"))
          << stage << ' ' << backend;
      // And on every update kernel the CPU has.
      for (const char* kernel : {"default", "avx2", "avx512f"}) {
        const fs::path dir = test::scratch_dir("evolve_all_k_" + stage + backend + kernel);
        ::setenv("ANIMAT_UPDATE_KERNEL", kernel, 1);
        const int status = evolve(job + " --lanes 3" + out_arg(dir), &out);
        ::unsetenv("ANIMAT_UPDATE_KERNEL");
        if (status == 2 && out.find("not an update kernel this CPU has") != std::string::npos) continue;
        ASSERT_EQ(status, 0) << stage << ' ' << backend << ' ' << kernel << '\n' << out;
        EXPECT_EQ(test::read_file(one / "run_2/best.json"), test::read_file(dir / "run_2/best.json"))
            << stage << ' ' << backend << ' ' << kernel;
      }
    }
}

TEST(CliEvolve, SameSeedSameResultWithAndWithoutLanes) {
  const fs::path one = test::scratch_dir("evolve_l1"), lanes = test::scratch_dir("evolve_l5"),
                 resumed = test::scratch_dir("evolve_l_resumed");
  const std::string job =
      "--stage oscillator --population 12 --children 12 --seed 3 --no-render --set "
      "simulation.duration_s=3 --set analysis.settle_s=0.5";
  std::string out;
  ASSERT_EQ(evolve(job + " --generations 3 --lanes 1" + out_arg(one), &out), 0) << out;
  ASSERT_EQ(evolve(job + " --generations 3 --lanes 5 --threads 2" + out_arg(lanes), &out), 0) << out;
  EXPECT_NE(out.find("evaluated on 2 threads × 5 lanes"), std::string::npos) << out;
  ASSERT_EQ(evolve(job + " --generations 1 --lanes 16" + out_arg(resumed), &out), 0) << out;
  ASSERT_EQ(evolve("--resume --generations 3 --lanes 3 --no-render" + out_arg(resumed), &out), 0) << out;
  for (const fs::path& dir : {lanes, resumed}) {
    EXPECT_EQ(test::evolve_fitness_columns(one / "run_3/log.jsonl"),
              test::evolve_fitness_columns(dir / "run_3/log.jsonl"))
        << dir;
    EXPECT_EQ(test::read_file(one / "run_3/best.json"), test::read_file(dir / "run_3/best.json")) << dir;
  }
  // And on every update kernel the CPU has, forced for the whole process (ANIMAT_UPDATE_KERNEL).
  for (const char* kernel : {"default", "avx2", "avx512f"}) {
    const fs::path dir = test::scratch_dir(std::string("evolve_l_") + kernel);
    ::setenv("ANIMAT_UPDATE_KERNEL", kernel, 1);
    const int status = evolve(job + " --generations 3 --lanes 8" + out_arg(dir), &out);
    ::unsetenv("ANIMAT_UPDATE_KERNEL");
    if (status == 2 && out.find("not an update kernel this CPU has") != std::string::npos) continue;  // not on this CPU
    ASSERT_EQ(status, 0) << kernel << ": " << out;
    EXPECT_EQ(test::evolve_fitness_columns(one / "run_3/log.jsonl"),
              test::evolve_fitness_columns(dir / "run_3/log.jsonl"))
        << kernel;
    EXPECT_EQ(test::read_file(one / "run_3/best.json"), test::read_file(dir / "run_3/best.json")) << kernel;
  }
  ::setenv("ANIMAT_UPDATE_KERNEL", "sse9", 1);
  EXPECT_EQ(evolve(job + " --generations 1" + out_arg(one / "x"), &out), 2);
  ::unsetenv("ANIMAT_UPDATE_KERNEL");
  EXPECT_NE(out.find("ANIMAT_UPDATE_KERNEL: \"sse9\""), std::string::npos) << out;
  for (const char* cmd : {"evolve --lanes 0", "evolve --lanes 65", "table1 --lanes 0", "reproduce --lanes 0"}) {
    EXPECT_NE(test::run_animat(std::string(cmd) + " --out " + test::shell_quote(one / "x"), &out), 0) << cmd;
    EXPECT_NE(out.find("--lanes"), std::string::npos) << cmd << ": " << out;
  }
}

// SIGKILL at random moments (inside the first generation, inside random later ones, inside the
// last), each followed by a --resume that is killed in turn, then a last --resume to the end:
// best.json and the fitness columns are those of the uninterrupted run. The kill moments come
// from a fixed seed printed on failure (ANIMAT_KILL_SEED gives another); they are placed by generation (the log's
// length) plus a random part of a generation's time, so they land mid-run on a loaded machine too.
TEST(CliEvolve, KilledAtRandomMomentsAndResumedEndsAsUninterrupted) {
  std::uint64_t used = 20260117;
  if (const char* s = std::getenv("ANIMAT_KILL_SEED")) used = std::stoull(s);
  SCOPED_TRACE("kill-time seed " + std::to_string(used) + " (set ANIMAT_KILL_SEED to try another)");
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
  const fs::path log = dir / "run_11/log.jsonl";
  const long per_generation_us = std::max<long>(1, static_cast<long>(total.count() / 11));
  int killed = 0, mid_run = 0;
  auto kill_at = [&](const std::vector<std::string>& a, long lines, long us) {
    killed += start_and_kill(a, log, lines, std::chrono::microseconds(us));
    const long g = log_lines(log);
    mid_run += g > 0 && g < 11 ? 1 : 0;
  };
  // First: killed early, most likely inside generation 0 (before any checkpoint exists).
  kill_at(args, 0, std::uniform_int_distribution<long>(0, per_generation_us / 2)(rng));
  // Then resumed and killed at a random moment of a random later generation, five times, the
  // generations drawn in order so the run gets on; the last near the end.
  std::vector<long> at;
  for (int k = 0; k < 4; ++k) at.push_back(std::uniform_int_distribution<long>(1, 9)(rng));
  std::sort(at.begin(), at.end());
  at.push_back(10);
  std::uniform_int_distribution<long> inside(0, per_generation_us);
  for (long lines : at) kill_at(resume, lines, inside(rng));
  EXPECT_GE(mid_run, 1) << "no kill left a run part-way (with checkpoints) to resume from";
  ASSERT_EQ(evolve(kJob + " --generations 10 --seed 11 --resume" + out_arg(dir), &out), 0) << out;
  EXPECT_GE(killed, 1) << "no kill landed while the job ran";
  EXPECT_EQ(test::read_file(dir / "run_11/best.json"), test::read_file(ref / "run_11/best.json"));
  EXPECT_EQ(test::evolve_fitness_columns(dir / "run_11/log.jsonl"),
            test::evolve_fitness_columns(ref / "run_11/log.jsonl"));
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

  EXPECT_EQ(evolve("--stage oscillator_bio --population 9 --generations 3 --seed 5 --no-render --resume" + out_arg(dir),
                   &out),
            1);
  EXPECT_NE(out.find("--population"), std::string::npos) << out;
  EXPECT_EQ(evolve("--stage oscillator_bio --p-mut 0.3 --seed 5 --no-render --resume" + out_arg(dir), &out), 1);
  EXPECT_NE(out.find("--p-mut"), std::string::npos) << out;
  EXPECT_EQ(evolve("--stage oscillator_bio --set drive.global=0.3 --seed 5 --no-render --resume" + out_arg(dir), &out),
            1);
  EXPECT_NE(out.find("--set"), std::string::npos) << out;
  // The spec holds every stage setting, the defaults included; another value is another spec.
  const auto spec = nlohmann::json::parse(best).at("spec").at("settings").at("stage");
  EXPECT_EQ(spec.at("range_full_hz"), 10.0);
  EXPECT_EQ(spec.at("max_frequency_hz"), 0.0);
  EXPECT_EQ(
      evolve("--stage oscillator_bio --setting range_full_hz=20 --seed 5 --no-render --resume" + out_arg(dir), &out),
      1);
  EXPECT_NE(out.find("--setting"), std::string::npos) << out;

  // Extending a run continues it: the result is the run made with 6 generations from the start.
  ASSERT_EQ(evolve(job + " --resume --generations 6", &out), 0) << out;
  const fs::path whole = test::scratch_dir("evolve_whole");
  ASSERT_EQ(
      evolve("--stage oscillator_bio --population 6 --children 4 --generations 6 --seed 5 --no-render" + out_arg(whole),
             &out),
      0);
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
  EXPECT_EQ(
      evolve("--stage oscillator_bio --seed 1 --from " + test::shell_quote(dir / "missing.json") + out_arg(dir), &out),
      1);
  EXPECT_NE(out.find("missing.json"), std::string::npos) << out;
  EXPECT_EQ(evolve("--stage oscillator_bio --seed 1 --scene " +
                       test::shell_quote(test::shipped_scene("lamprey_swim.toml")) + out_arg(dir),
                   &out),
            1);
  EXPECT_NE(out.find("neural.segments"), std::string::npos) << out;
  for (const std::string bad : {"few_at_all=0.5", "range_full_hz=0.5", "range_full_hz=x", "range_full_hz"}) {
    EXPECT_EQ(evolve("--stage oscillator_bio --seed 1 --setting " + bad + out_arg(dir), &out), 1) << bad;
    EXPECT_NE(out.find(bad.substr(0, bad.find('='))), std::string::npos) << bad << ": " << out;
  }
  EXPECT_NE(evolve("--stage nosuch --seed 1" + out_arg(dir), &out), 0);
  EXPECT_NE(out.find("--stage"), std::string::npos) << out;
}

// A stage with a body ends with the best controller's strip; the trace drawn is not left behind.
TEST(CliEvolve, BodyStageEndsWithFitnessPlotAndBestStrip) {
  const fs::path dir = test::scratch_dir("evolve_strip");
  std::string out;
  ASSERT_EQ(evolve("--stage coupling_bio --population 2 --children 1 --generations 1 --seed 1 "
                   "--set simulation.duration_s=2 --set analysis.settle_s=1" +
                       out_arg(dir),
                   &out),
            0)
      << out;
  for (const char* f : {"log.jsonl", "best.json", "checkpoint", "fitness.png", "best_strip.png"})
    EXPECT_TRUE(fs::exists(dir / "run_1" / f)) << f << '\n' << out;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "run_1")) names.push_back(e.path().filename().string());
  EXPECT_EQ(names.size(), 5u) << testing::PrintToString(names);
}

// An evolved controller runs like any scene: simulate (on the scene it was evolved on, where it
// measures what its fitness measured, and on another scene), sweep, compare and render.
TEST(CliEvolve, EvolvedControllerRunsInSimulateSweepCompareAndRender) {
  const fs::path dir = test::scratch_dir("evolve_genome");
  std::string out;
  ASSERT_EQ(evolve("--stage oscillator_bio --population 4 --children 2 --generations 1 --seed 4 --no-render" +
                       out_arg(dir / "job"),
                   &out),
            0)
      << out;
  const fs::path genome = dir / "job/run_4/best.json";
  const auto best = nlohmann::json::parse(test::read_file(genome));
  double f_ref = -1.0;  // the stage's frequency at its reference drive (scenes::scene_for_genome)
  for (const auto& m : best.at("metrics"))
    if (m.at("name") == "f_hz@0.4") f_ref = m.at("value").get<double>();
  ASSERT_GT(f_ref, 0.0) << best.dump(2);
  const std::string g = " --genome " + test::shell_quote(genome);

  ASSERT_EQ(test::run_animat("simulate" + g + " --out " + test::shell_quote(dir / "sim"), &out), 0) << out;
  const auto metrics = nlohmann::json::parse(test::read_file(dir / "sim/metrics.json"));
  EXPECT_EQ(metrics.at("frequency_hz").get<double>(), f_ref) << "the same run as the evaluation's";

  const std::string segment = test::shell_quote(test::shipped_scene("ekeberg_segment.toml"));
  ASSERT_EQ(test::run_animat("sweep --scene " + segment + g + " --vary drive.global=0.4,0.7 --out " +
                                 test::shell_quote(dir / "sweep"),
                             &out),
            0)
      << out;
  ASSERT_EQ(test::run_animat("sweep --scene " + segment + " --vary drive.global=0.4,0.7 --out " +
                                 test::shell_quote(dir / "sweep_ekeberg"),
                             &out),
            0)
      << out;
  EXPECT_NE(test::read_file(dir / "sweep/sweep.csv"), test::read_file(dir / "sweep_ekeberg/sweep.csv"))
      << "the evolved weights are not Ekeberg's";

  const std::string swim = test::shell_quote(test::shipped_scene("lamprey_swim.toml"));
  ASSERT_EQ(
      test::run_animat("compare --scene " + swim + g + " --duration 0.5 --out " + test::shell_quote(dir / "cmp"), &out),
      0)
      << out;
  EXPECT_TRUE(fs::exists(dir / "cmp/compare.json"));

  ASSERT_EQ(test::run_animat(
                "render --scene " + swim + g + " --duration 1 --out " + test::shell_quote(dir / "r/strip.png"), &out),
            1)
      << "the directory does not exist: " << out;
  fs::create_directories(dir / "r");
  ASSERT_EQ(test::run_animat(
                "render --scene " + swim + g + " --duration 1 --out " + test::shell_quote(dir / "r/strip.png"), &out),
            0)
      << out;
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir / "r")) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"strip.png"}) << "no trace left behind";
  EXPECT_EQ(test::run_animat("render" + g + " --out " + test::shell_quote(dir / "r/none.png"), &out), 1);
  EXPECT_NE(out.find("body"), std::string::npos) << "a segment alone has no body to draw: " << out;
}

// On a terminal one progress line is rewritten in place (carriage return, erase line); into a
// pipe every generation is a plain line of its own.
TEST(CliEvolve, ProgressLineOnATerminalPlainLinesOtherwise) {
  const fs::path dir = test::scratch_dir("evolve_tty");
  const std::string job =
      "evolve --stage oscillator_bio --population 4 --children 2 --generations 2 --seed 1 --no-render";
  std::string out;
  ASSERT_EQ(test::run_animat(job + out_arg(dir / "pipe"), &out), 0) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos) << out;
  EXPECT_NE(out.find("run_1 generation 2/2 best"), std::string::npos) << out;
  if (test::run_command("command -v script", nullptr) != 0) GTEST_SKIP() << "no script(1) to give the job a terminal";
  // script(1) runs the command on a pseudo-terminal.
  const std::string inner = test::shell_quote(test::animat_binary()) + " " + job + out_arg(dir / "tty");
  ASSERT_EQ(test::run_command("script -qec \"" + inner + "\" /dev/null", &out), 0) << out;
  EXPECT_NE(out.find("\r\033[Krun 1/1 (seed 1)  generation 2/2  best"), std::string::npos) << out;
  EXPECT_EQ(out.find("run_1 generation 2/2 best"), std::string::npos) << out;
}

// Files of a directory tree with their bytes, to show that a refused command changed nothing.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = test::read_file(e.path());
  return files;
}

// Every earlier result is kept unless the job resumes it: a run directory with best.json or
// log.jsonl but no checkpoint is refused with and without --resume, naming the file.
TEST(CliEvolve, NeverOverwritesAnEarlierResult) {
  const fs::path dir = test::scratch_dir("evolve_overwrite");
  const std::string job =
      "--stage oscillator_bio --population 4 --children 2 --generations 1 --seed 5 --no-render" + out_arg(dir);
  std::string out;
  ASSERT_EQ(evolve(job, &out), 0) << out;
  fs::remove(dir / "run_5/checkpoint");
  for (const char* keep : {"log.jsonl", "best.json"}) {
    if (std::string(keep) == "best.json") fs::remove(dir / "run_5/log.jsonl");
    const auto before = tree(dir);
    for (const std::string extra : {"", " --resume"}) {
      const auto t0 = std::chrono::steady_clock::now();
      EXPECT_EQ(evolve(job + extra, &out), 1) << extra << ": " << out;
      EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
      EXPECT_NE(out.find((dir / "run_5" / keep).string() + ": an earlier result without a checkpoint"),
                std::string::npos)
          << out;
      EXPECT_EQ(tree(dir), before) << "a refused job touches nothing";
    }
  }
}

// A refused job leaves no directory behind: neither --out nor its parents that it made.
TEST(CliEvolve, ARefusedJobLeavesNoEmptyDirectory) {
  const fs::path dir = test::scratch_dir("evolve_refused");
  std::string out;
  for (const std::string& bad : std::vector<std::string>{"--set nokey=1", "--set simulation.duration_s=100000",
                                                         "--from " + test::shell_quote(dir)}) {
    EXPECT_EQ(evolve("--stage oscillator_bio --seed 1 " + bad + out_arg(dir / "new/job"), &out), 1) << bad << out;
    EXPECT_FALSE(fs::exists(dir / "new")) << bad;
  }
  // The steps bound of animat simulate: 10^5 s at the stage's time step is far beyond it.
  EXPECT_EQ(evolve("--stage oscillator_bio --seed 1 --set simulation.duration_s=100000" + out_arg(dir / "j"), &out), 1);
  EXPECT_NE(out.find("--max-steps"), std::string::npos) << out;
  EXPECT_NE(out.find("simulation.duration_s"), std::string::npos) << out;
  // A directory as --from or --scene is not a file.
  EXPECT_EQ(evolve("--stage oscillator_bio --seed 1 --scene " + test::shell_quote(dir) + out_arg(dir / "j"), &out), 1);
  EXPECT_NE(out.find("--scene: " + dir.string() + ": not a regular file (a directory)"), std::string::npos) << out;
}

// Seeds are decimal (a leading 0 is not octal), and the last run's seed must not wrap past 2^64 - 1.
TEST(CliEvolve, SeedsAreDecimalAndNeverWrap) {
  const fs::path dir = test::scratch_dir("evolve_seeds");
  std::string out;
  EXPECT_EQ(evolve("--stage oscillator_bio --seed 18446744073709551615 --runs 2" + out_arg(dir / "j"), &out), 1) << out;
  EXPECT_NE(out.find("--seed 18446744073709551615"), std::string::npos) << out;
  EXPECT_NE(out.find("at most 2^64 - 2 (18446744073709551614)"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "j"));
  // 010 is ten, never octal eight.
  ASSERT_EQ(evolve("--stage oscillator_bio --seed 010 --population 2 --children 1 --generations 1 --no-render" +
                       out_arg(dir / "d"),
                   &out),
            0)
      << out;
  EXPECT_TRUE(fs::exists(dir / "d/run_10/best.json")) << out;
  EXPECT_FALSE(fs::exists(dir / "j"));
}

// A second job on a directory in use fails at once, naming the directory and the holder's pid;
// the holder goes on.
TEST(CliEvolve, ASecondJobOnTheSameDirectoryIsRefused) {
  const fs::path dir = test::scratch_dir("evolve_lock");
  const fs::path log = dir / "job/run_2/log.jsonl";
  std::vector<std::string> args{"evolve"};
  for (const auto& a : split(kJob + " --generations 400 --seed 2 --out " + (dir / "job").string())) args.push_back(a);
  const pid_t pid = test::spawn_animat(args, dir / "job.txt");
  ASSERT_TRUE(test::wait_until(pid, [&] { return test::line_count(log) >= 1; })) << test::read_file(dir / "job.txt");
  std::string out;
  const auto t0 = std::chrono::steady_clock::now();
  for (const std::string other : {"--stage oscillator_bio --seed 2", "--stage oscillator --seed 9", "--resume"}) {
    EXPECT_EQ(evolve(other + " --no-render --out " + test::shell_quote(dir / "job"), &out), 1) << other << out;
    EXPECT_NE(out.find("output directory '" + (dir / "job").string() + "' is in use by another animat run (process " +
                       std::to_string(pid) + ","),
              std::string::npos)
        << out;
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60)) << "refused at once";
  EXPECT_FALSE(fs::exists(dir / "job/run_9"));
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  EXPECT_EQ(test::wait_exit(pid), 143) << test::read_file(dir / "job.txt");
}

// Temporaries of a SIGKILLed job (a dead process's pid in their name) go at the next run or
// resume; those of live processes stay.
TEST(CliEvolve, StaleTemporariesOfDeadProcessesAreRemoved) {
  const fs::path dir = test::scratch_dir("evolve_stale");
  std::string out;
  const std::string job = "--stage oscillator_bio --population 4 --children 2 --seed 5 --no-render" + out_arg(dir);
  ASSERT_EQ(evolve(job + " --generations 1", &out), 0) << out;
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ASSERT_EQ(test::wait_exit(dead), 0);
  const std::string d = std::to_string(dead), live = std::to_string(::getpid());
  for (const fs::path& p : {dir / ("checkpoint.tmp." + d + ".0"), dir / "run_5" / ("best.json.tmp." + d + ".3"),
                            dir / "run_5" / ("log.jsonl.tmp." + live + ".1")})
    test::write_file(p, "left by a killed run");
  ASSERT_EQ(evolve(job + " --generations 2 --resume", &out), 0) << out;
  EXPECT_EQ(test::temporaries_in(dir), std::vector<std::string>{}) << out;
  EXPECT_EQ(test::temporaries_in(dir / "run_5"), std::vector<std::string>{"log.jsonl.tmp." + live + ".1"});
}

// The checkpoint holds the GA state and the spec, not the log: its size does not grow with the
// generations; a log cut short or changed is refused, one ahead of its checkpoint (a kill between
// the renames of a commit) is cut back.
TEST(CliEvolve, TheCheckpointHoldsTheLogsLengthNotTheLog) {
  const fs::path dir = test::scratch_dir("evolve_envelope");
  const std::string job = "--stage oscillator_bio --population 4 --children 2 --seed 5 --no-render" + out_arg(dir);
  std::string out;
  ASSERT_EQ(evolve(job + " --generations 2", &out), 0) << out;
  const auto small = fs::file_size(dir / "run_5/checkpoint");
  const std::string log2 = test::read_file(dir / "run_5/log.jsonl");
  ASSERT_EQ(evolve(job + " --generations 40 --resume", &out), 0) << out;
  // The population's numbers differ in their digits from one generation to the next, so the size
  // varies by some bytes; a checkpoint that held the log would grow by the whole log's growth.
  const auto log_growth = fs::file_size(dir / "run_5/log.jsonl") - log2.size();
  ASSERT_GT(log_growth, 4000u);
  EXPECT_LT(fs::file_size(dir / "run_5/checkpoint"), small + log_growth / 8) << "40 generations, about the size of 2";
  const std::string ck = test::read_file(dir / "run_5/checkpoint");
  EXPECT_EQ(ck.rfind("animat-run-checkpoint 2\nstage oscillator_bio\nspec ", 0), 0u) << ck.substr(0, 200);
  EXPECT_NE(ck.find("\nlog " + std::to_string(fs::file_size(dir / "run_5/log.jsonl")) + " "), std::string::npos);

  const std::string log = test::read_file(dir / "run_5/log.jsonl");
  const std::string best = test::read_file(dir / "run_5/best.json");
  test::write_file(dir / "run_5/log.jsonl", log + "{\"generation\":41}\n");
  ASSERT_EQ(evolve(job + " --generations 40 --resume", &out), 0) << out;
  EXPECT_NE(out.find("run_5: log.jsonl cut back to the checkpoint's generation 40"), std::string::npos) << out;
  EXPECT_EQ(test::read_file(dir / "run_5/log.jsonl"), log);
  EXPECT_EQ(test::read_file(dir / "run_5/best.json"), best);

  test::write_file(dir / "run_5/log.jsonl", log.substr(0, log.size() - 10));
  EXPECT_EQ(evolve(job + " --resume", &out), 1) << out;
  EXPECT_NE(out.find((dir / "run_5/log.jsonl").string() + ": " + std::to_string(log.size() - 10) + " bytes"),
            std::string::npos)
      << out;
  std::string changed = log;
  changed[5] = 'X';
  test::write_file(dir / "run_5/log.jsonl", changed);
  EXPECT_EQ(evolve(job + " --resume", &out), 1) << out;
  EXPECT_NE(out.find("are not the log the checkpoint was committed with"), std::string::npos) << out;
  EXPECT_EQ(test::read_file(dir / "run_5/log.jsonl"), changed) << "a refused log is left as it is";
  (void)log2;
}

// A byte count near 2^64 in the envelope is refused, never used.
TEST(CliEvolve, EnvelopeCountsAreCheckedWithoutOverflow) {
  const fs::path dir = test::scratch_dir("evolve_counts");
  const std::string job = "--stage oscillator_bio --population 4 --children 2 --seed 5 --no-render" + out_arg(dir);
  std::string out;
  ASSERT_EQ(evolve(job + " --generations 1", &out), 0) << out;
  const fs::path ck = dir / "run_5/checkpoint";
  const std::string good = test::read_file(ck);
  // Rewrite the spec count and the end line so the checksum holds: only the count is wrong.
  for (const std::string count : {"18446744073709551615", "18446744073709551614", "99999999999999999999"}) {
    const auto at = good.find("\nspec ") + 6;
    std::string body =
        good.substr(0, at) + count + good.substr(good.find('\n', at), good.rfind("end ") - good.find('\n', at));
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (unsigned char c : body) h = (h ^ c) * 0x100000001b3ULL;
    char sum[17];
    std::snprintf(sum, sizeof sum, "%016llx", static_cast<unsigned long long>(h));
    test::write_file(ck, body + "end " + std::to_string(body.size()) + " " + sum + "\n");
    EXPECT_EQ(evolve(job + " --resume", &out), 1) << count << out;
    EXPECT_NE(out.find(ck.string() + ": not a checkpoint that can be resumed"), std::string::npos) << out;
  }
  // The counts the size bound is read from, near 2^64, before the end line is even looked at.
  const std::string huge = "18446744073709551615";
  for (const auto& [line, says] : std::vector<std::pair<std::string, std::string>>{
           {"spec", "its spec section is " + huge + " bytes; a stage spec has at most 46137344 bytes (44 MiB)"},
           {"ga", "its ga section is " + huge + " bytes; its own population and genes allow at most "},
           {"population", "population = " + huge + ": must be in [2, 1000000]"},
           {"dimension", "dimension " + huge + ": must be in [1, 1000000]"}}) {
    const auto at = good.find("\n" + line + " ") + line.size() + 2;
    test::write_file(ck, good.substr(0, at) + huge + good.substr(good.find('\n', at)));
    EXPECT_EQ(evolve(job + " --resume", &out), 1) << line << out;
    EXPECT_NE(out.find(ck.string() + ": not a checkpoint that can be resumed (" +
                       (line == "spec" || line == "ga" ? says : "its ga section: ")),
              std::string::npos)
        << out;
    EXPECT_NE(out.find(says), std::string::npos) << out;
  }
}

// The documented pipeline: an oscillator winner into the coupling stage, whose runs cannot
// measure every metric (NaN, kept as such in the checkpoint), Ctrl-C, then --resume: the run
// resumes to the uninterrupted result.
TEST(CliEvolve, ANaNMetricResumes) {
  const fs::path dir = test::scratch_dir("evolve_nan");
  std::string out;
  ASSERT_EQ(evolve("--stage oscillator_bio --population 2 --children 1 --generations 1 --seed 1 --no-render" +
                       out_arg(dir / "osc"),
                   &out),
            0)
      << out;
  const std::string coupling = "--stage coupling --from " + (dir / "osc/run_1/best.json").string() +
                               " --population 4 --children 2 --generations 60 --seed 1 --no-render "
                               "--set simulation.duration_s=2 --set analysis.settle_s=1";
  ASSERT_EQ(evolve(coupling + out_arg(dir / "ref"), &out), 0) << out;
  std::vector<std::string> args{"evolve"};
  for (const auto& a : split(coupling + " --out " + (dir / "job").string())) args.push_back(a);
  const pid_t pid = test::spawn_animat(args, dir / "job.txt");
  ASSERT_TRUE(test::wait_until(pid, [&] { return test::line_count(dir / "job/run_1/log.jsonl") >= 1; }));
  ::kill(pid, SIGINT);
  ASSERT_EQ(test::wait_exit(pid), 130) << test::read_file(dir / "job.txt");
  EXPECT_NE(test::read_file(dir / "job/run_1/checkpoint").find(" nan "), std::string::npos)
      << "the case needs a metric the run could not measure";
  args.push_back("--resume");
  ASSERT_EQ(test::wait_exit(test::spawn_animat(args, dir / "resume.txt")), 0) << test::read_file(dir / "resume.txt");
  EXPECT_EQ(test::read_file(dir / "job/run_1/best.json"), test::read_file(dir / "ref/run_1/best.json"));
  EXPECT_EQ(test::evolve_fitness_columns(dir / "job/run_1/log.jsonl"),
            test::evolve_fitness_columns(dir / "ref/run_1/log.jsonl"));
}

// --from takes only an input the stage can rest on: a walking genome is no swimming controller,
// and a segment stage evolves its oscillator from nothing. Refused before any directory is made.
TEST(CliEvolve, FromIsRefusedWhereTheStageCannotUseIt) {
  const fs::path dir = test::scratch_dir("evolve_from_kinds");
  const fs::path genomes = test::source_dir() / "scenes" / "genomes";
  const std::string small = " --seed 1 --population 4 --children 4 --generations 1 --no-render";
  std::string out;
  EXPECT_EQ(evolve("--stage coupling --from " + test::shell_quote(genomes / "walking_table1_run08.best.json") + small +
                       out_arg(dir / "a"),
                   &out),
            1);
  EXPECT_NE(out.find("stage coupling does not take a genome of stage walking"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "a"));
  EXPECT_EQ(evolve("--stage oscillator --from " + test::shell_quote(genomes / "swimming_coupling.best.json") + small +
                       out_arg(dir / "b"),
                   &out),
            1);
  EXPECT_NE(out.find("stage oscillator takes no input controller"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "b"));
}

// A run directory moved to another path, resumed from another working directory with the shipped
// scene files replaced by unreadable ones, ends as the uninterrupted run: the checkpoint holds
// everything its problem is rebuilt from.
TEST(CliEvolve, AMovedRunResumesAnywhereWhateverTheSceneFilesHoldNow) {
  const fs::path dir = test::scratch_dir("evolve_moved");
  const fs::path from = test::source_dir() / "scenes" / "genomes" / "swimming_oscillator_bio.best.json";
  const std::string job = "--stage coupling --backend reference --from " + test::shell_quote(from) +
                          " --seed 3 --population 4 --children 4 --no-render --set simulation.duration_s=2.5" +
                          " --set analysis.settle_s=0.5";
  std::string out;
  ASSERT_EQ(evolve(job + " --generations 3" + out_arg(dir / "whole"), &out), 0) << out;
  ASSERT_EQ(evolve(job + " --generations 1" + out_arg(dir / "first"), &out), 0) << out;
  fs::create_directories(dir / "elsewhere" / "deeper");
  fs::copy(dir / "first", dir / "elsewhere" / "moved", fs::copy_options::recursive);
  fs::remove_all(dir / "first");
  // Every shipped scene replaced by text that is no scene: reading one would fail the resume.
  fs::copy(test::source_dir() / "scenes", dir / "edited_scenes", fs::copy_options::recursive);
  for (const auto& e : fs::recursive_directory_iterator(dir / "edited_scenes"))
    if (e.path().extension() == ".toml") test::write_file(e.path(), "not = [a scene\n");
  const std::string resume = "cd " + test::shell_quote(dir / "elsewhere" / "deeper") +
                             " && ANIMAT_SCENES_DIR=" + test::shell_quote(dir / "edited_scenes") + " " +
                             test::shell_quote(test::animat_binary()) +
                             " evolve --resume --generations 3 --no-render --out ../moved";
  ASSERT_EQ(test::run_command(resume, &out), 0) << out;
  EXPECT_EQ(test::read_file(dir / "elsewhere" / "moved" / "run_3" / "best.json"),
            test::read_file(dir / "whole" / "run_3" / "best.json"));
  EXPECT_EQ(test::evolve_fitness_columns(dir / "elsewhere" / "moved" / "run_3" / "log.jsonl"),
            test::evolve_fitness_columns(dir / "whole" / "run_3" / "log.jsonl"));
}

namespace {
// The bound a refused checkpoint's message names: "... may be at most N bytes, ...".
std::uint64_t named_bound(const std::string& message) {
  const std::string key = "a checkpoint may be at most ";
  const auto at = message.find(key);
  if (at == std::string::npos) return 0;
  return std::stoull(message.substr(at + key.size()));
}
}  // namespace

// A checkpoint's size bound follows from its own job: a larger population has a proportionally
// larger bound and resumes; a file one byte above the bound is refused naming the file and the
// bound, one of exactly the bound is read (and refused for what it holds); a sparse file of
// 16 GiB is refused without being read.
TEST(CliEvolve, TheCheckpointBoundFollowsTheJobsOwnSize) {
  const fs::path dir = test::scratch_dir("evolve_bound");
  std::string out;
  std::map<int, std::uint64_t> bound;
  for (const int population : {4, 100}) {
    const fs::path job = dir / ("p" + std::to_string(population));
    const std::string args =
        "--stage oscillator_bio --population " + std::to_string(population) + " --children 2 --seed 5 --no-render";
    ASSERT_EQ(evolve(args + " --generations 1" + out_arg(job), &out), 0) << out;
    ASSERT_EQ(evolve(args + " --generations 2 --resume" + out_arg(job), &out), 0) << out;
    EXPECT_EQ(log_lines(job / "run_5/log.jsonl"), 3) << "resumed to generation 2";
    // A copy of the run grown (sparse) to 16 GiB: refused before a byte of it is read.
    const fs::path copy = dir / ("copy" + std::to_string(population));
    fs::copy(job, copy, fs::copy_options::recursive);
    const fs::path ck = copy / "run_5/checkpoint";
    const std::string good = test::read_file(ck);
    fs::resize_file(ck, std::uintmax_t{16} << 30);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(evolve(args + " --generations 3 --resume" + out_arg(copy), &out), 1) << out;
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(60));
    EXPECT_NE(out.find(ck.string() + ": is 17179869184 bytes; a checkpoint may be at most "), std::string::npos) << out;
    bound[population] = named_bound(out);
    ASSERT_GT(bound[population], good.size()) << out;
    // One byte above: refused for its size, naming the bound; exactly the bound: read, and
    // refused for its contents.
    fs::resize_file(ck, bound[population] + 1);
    EXPECT_EQ(evolve(args + " --generations 3 --resume" + out_arg(copy), &out), 1) << out;
    EXPECT_NE(out.find(ck.string() + ": is " + std::to_string(bound[population] + 1) +
                       " bytes; a checkpoint may be at most " + std::to_string(bound[population]) + " bytes"),
              std::string::npos)
        << out;
    fs::resize_file(ck, bound[population]);
    EXPECT_EQ(evolve(args + " --generations 3 --resume" + out_arg(copy), &out), 1) << out;
    EXPECT_EQ(out.find("a checkpoint may be at most"), std::string::npos) << out;
    EXPECT_NE(out.find(ck.string() + ": not a checkpoint that can be resumed (truncated"), std::string::npos) << out;
  }
  // Each member adds the same allowance: 96 more members, about 96/4 more bound.
  EXPECT_GT(bound[100], bound[4] * 20) << bound[4] << " " << bound[100];
}
