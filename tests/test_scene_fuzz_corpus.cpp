// The fuzz targets' corpora (tests/fuzz/corpus/scene, .../trace, .../genome, .../checkpoint)
// replayed through the targets' own entry points: each input is accepted or refused with the
// reader's error.
#include "fuzz/checkpoint_entry.hpp"
#include "fuzz/corpus_replay.hpp"
#include "fuzz/genome_entry.hpp"
#include "fuzz/scene_entry.hpp"
#include "fuzz/trace_entry.hpp"

#include <algorithm>
#include <cmath>

TEST(FuzzCorpus, SceneLoaderWithOverrides) { animat::fuzz::replay_corpus("scene", animat::fuzz::scene_entry); }
TEST(FuzzCorpus, TraceReader) { animat::fuzz::replay_corpus("trace", animat::fuzz::trace_entry); }
TEST(FuzzCorpus, GenomeFile) { animat::fuzz::replay_corpus("genome", animat::fuzz::genome_entry); }
TEST(FuzzCorpus, Checkpoint) { animat::fuzz::replay_corpus("checkpoint", animat::fuzz::checkpoint_entry); }

// The envelope seeds of real runs reach every reader behind the envelope: the spec and the GA's
// text, metrics the run could not measure (NaN) included.
TEST(FuzzCorpus, TheRealEnvelopeSeedsAreAccepted) {
  for (const char* seed : {"envelope_oscillator", "envelope_coupling_nan_metrics"}) {
    SCOPED_TRACE(seed);
    const auto file = std::filesystem::path(ANIMAT_FUZZ_CORPUS) / "checkpoint" / seed;
    const animat::scenes::jobs::RunCheckpoint c = animat::scenes::jobs::read_checkpoint(file);
    EXPECT_EQ(animat::scenes::StageSpec::from_bytes(c.spec).stage, c.stage);
    EXPECT_NO_THROW(animat::ga::GeneticAlgorithm::from_checkpoint(c.ga));
  }
  const auto best = animat::scenes::GenomeFile::read(std::filesystem::path(ANIMAT_FUZZ_CORPUS) / "genome" /
                                                     "coupling_nan_metric_from_oscillator");
  EXPECT_FALSE(best.spec.from_genome_json.empty());
  EXPECT_TRUE(
      std::any_of(best.metrics.begin(), best.metrics.end(), [](const auto& m) { return std::isnan(m.second); }));
}
