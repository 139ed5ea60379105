// The checkpoint fuzz target's corpus (tests/fuzz/corpus/checkpoint) replayed through the
// target's own entry point: each input is resumed from or refused with CheckpointError.
#include "fuzz/checkpoint_entry.hpp"
#include "fuzz/corpus_replay.hpp"

TEST(FuzzCorpus, GaCheckpoint) { animat::fuzz::replay_corpus("checkpoint", animat::fuzz::checkpoint_entry); }
