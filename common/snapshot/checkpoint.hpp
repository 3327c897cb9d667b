#pragma once
// A restart file (docs/lab-admin.md, "Restart files"): the complete state of a run as named flat
// arrays, so that a run killed at any moment continues from it exactly. This module knows only the
// container (HDF5 stays behind it); what each array means, and its checks, are the scene's
// (scene/checkpoint.hpp).
//
// Layout written:
//   /checkpoint              attrs format = "adhpack-checkpoint", format_version (int),
//                            code_version, spec_hash, checksum (FNV-1a 64 of every array, hex)
//   /checkpoint/job_spec     scalar string (the canonical spec)
//   /real/<name>             [n] double
//   /integer/<name>          [n] int64 (uint64 values stored bit for bit)
//   /text/<name>             scalar string
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace adh::snapshot {

inline constexpr int kCheckpointFormatVersion = 1;

struct Checkpoint {
  int format_version = kCheckpointFormatVersion;
  std::string code_version;
  std::string spec_hash;
  std::string job_spec;  // canonical JSON, so a refusal can name the fields that differ
  std::map<std::string, std::vector<double>> reals;
  std::map<std::string, std::vector<std::uint64_t>> integers;
  std::map<std::string, std::string> texts;
};

// The checksum the header carries: FNV-1a 64 over every name and value, in name order.
std::string checkpoint_checksum(const Checkpoint& c);

// Writes path + ".tmp", syncs it and renames it over path (as write_h5md). Throws
// std::invalid_argument for an array name HDF5 cannot take, std::runtime_error on I/O failure.
void write_checkpoint(const Checkpoint& checkpoint, const std::string& path);

// Reads a file written by write_checkpoint, treating it as hostile: every array must be 1-d,
// within the size limit of a snapshot and stored whole, there are at most kMaxCheckpointArrays,
// the checksum must match. Throws std::runtime_error naming the path and what is wrong (the
// header's values are checked against the job by the scene, which names what differs).
Checkpoint read_checkpoint(const std::string& path);

inline constexpr std::size_t kMaxCheckpointArrays = 256;

}  // namespace adh::snapshot
