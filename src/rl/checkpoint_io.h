// Checkpoint records of the rl layer: flat tensors for state vectors and generators, LibTorch archives read and
// written with one-line errors (no C++ backtrace), atomic writes, the policy file. Private to the rl library.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "sratrl/core/check.h"
#include "sratrl/core/rng.h"

namespace sratrl::rl {

[[nodiscard]] torch::Tensor DoublesTensor(const std::vector<double>& v);
[[nodiscard]] std::vector<double> TensorDoubles(const torch::Tensor& t);
/// A checkpoint's state vector, which must be finite (a NaN multiplier would surface later as a "diverged" run).
[[nodiscard]] std::vector<double> FiniteDoubles(const torch::Tensor& t, const char* what);
/// A count stored as a double in a checkpoint: refused unless a whole number in [0, 2^53] (a cast of NaN or of a
/// value beyond int64 would be undefined).
[[nodiscard]] std::int64_t CountFromState(double v, const char* what);

[[nodiscard]] torch::Tensor RngTensor(const Pcg64& rng);
void SetRng(Pcg64& rng, const torch::Tensor& t);

/// "corrupt checkpoint 'PATH': WHY" in one line: LibTorch's errors carry a C++ backtrace that the user has no use for.
[[nodiscard]] InputError CorruptCheckpoint(const std::string& path, const std::exception& e);

/// A fresh tensor for every read: reading into a defined tensor would try to resize its storage.
[[nodiscard]] torch::Tensor ReadTensor(torch::serialize::InputArchive& a, const std::string& key);

/// Refuses (InputError) an archive whose records are not of the kinds this program writes, before LibTorch parses
/// it: its TorchScript code must be attribute declarations only, naming classes that exist, without cycles
/// (archive_check.cc: LibTorch 1.13's importer crashes on some other code).
void CheckArchiveRecords(const std::string& path);

/// Reads the LibTorch archive at PATH with `read`; whatever goes wrong but an InputError is one line, "corrupt
/// checkpoint 'PATH': WHY" (the checkpoint loaders of the trainers, teachers, eval and ft).
void ReadArchive(const std::string& path, const std::function<void(torch::serialize::InputArchive&)>& read);

/// WriteFileAtomic for a LibTorch writer: its errors are named without LibTorch's backtrace. (LibTorch 1.13's zip
/// writer, after a failed write, throws again from its destructor, std::terminate; WriteFileAtomic's stream never
/// fails, so a full disk is reported once the writer has finished.)
void WriteTorchFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write);

/// A checkpoint archive, written by WriteTorchFileAtomic.
void SaveArchiveAtomic(torch::serialize::OutputArchive& a, const std::string& path);

/// RUN/actor.pt: the actor alone, under the key "actor" as in the checkpoint's learner archive. What eval, export,
/// bound and teachers load (a few hundred kB; the checkpoint holds the replay buffer too, up to 0.5 GB).
void SavePolicyFile(const torch::nn::Module& actor, const std::string& out);

}  // namespace sratrl::rl
