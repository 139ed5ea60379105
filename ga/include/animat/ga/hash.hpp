#pragma once
// The project's one content hash: FNV-1a over 64 bits. It closes the GA checkpoint and the run
// files of `animat evolve` (a checksum against truncation and damage, not a cryptographic seal) and
// names content where a short fingerprint is enough. Below every module that writes files, so
// std only.
#include <cstdint>
#include <string>
#include <string_view>

namespace animat::ga {

// FNV-1a 64 (offset basis 0xcbf29ce484222325, prime 0x100000001b3) of the bytes, as unsigned.
std::uint64_t fnv1a64(std::string_view bytes);

// v as exactly 16 lowercase hexadecimal digits, leading zeros kept: how a hash or a random
// state word is written, so that its text has a fixed length.
std::string hex64(std::uint64_t v);

}  // namespace animat::ga
