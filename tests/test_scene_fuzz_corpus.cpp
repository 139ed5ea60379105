// The scene, trace and genome fuzz targets' corpora (tests/fuzz/corpus/scene, .../trace,
// .../genome) replayed through the targets' own entry points: each input is accepted or refused
// with the reader's error.
#include "fuzz/corpus_replay.hpp"
#include "fuzz/genome_entry.hpp"
#include "fuzz/scene_entry.hpp"
#include "fuzz/trace_entry.hpp"

TEST(FuzzCorpus, SceneLoaderWithOverrides) { animat::fuzz::replay_corpus("scene", animat::fuzz::scene_entry); }
TEST(FuzzCorpus, TraceReader) { animat::fuzz::replay_corpus("trace", animat::fuzz::trace_entry); }
TEST(FuzzCorpus, GenomeFile) { animat::fuzz::replay_corpus("genome", animat::fuzz::genome_entry); }
