#include "checkpoint_io.h"

#include <fmt/format.h>

#include <array>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "sratrl/core/atomic_file.h"

namespace sratrl::rl {

torch::Tensor DoublesTensor(const std::vector<double>& v) {
  return torch::from_blob(const_cast<double*>(v.data()), {static_cast<std::int64_t>(v.size())}, torch::kFloat64)
      .clone();
}

std::vector<double> TensorDoubles(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kFloat64);
  return {c.data_ptr<double>(), c.data_ptr<double>() + c.numel()};
}

std::vector<double> FiniteDoubles(const torch::Tensor& t, const char* what) {
  std::vector<double> v = TensorDoubles(t);
  for (const double x : v) {
    if (!std::isfinite(x)) throw std::runtime_error(std::string("the ") + what + " holds NaN or infinite values");
  }
  return v;
}

std::int64_t CountFromState(double v, const char* what) {
  if (!(v >= 0 && v <= 9007199254740992.0) || v != std::floor(v)) {
    throw InputError(fmt::format("corrupt checkpoint: {} is {}", what, v));
  }
  return static_cast<std::int64_t>(v);
}

torch::Tensor RngTensor(const Pcg64& rng) {
  std::vector<double> words;
  for (const std::uint64_t w : rng.GetState()) words.push_back(std::bit_cast<double>(w));
  return DoublesTensor(words);
}

void SetRng(Pcg64& rng, const torch::Tensor& t) {
  const std::vector<double> w = TensorDoubles(t);
  std::array<std::uint64_t, 6> words{};
  for (std::size_t k = 0; k < words.size(); ++k) words[k] = std::bit_cast<std::uint64_t>(w.at(k));
  rng.SetState(words);
}

InputError CorruptCheckpoint(const std::string& path, const std::exception& e) {
  const auto* c10_error = dynamic_cast<const c10::Error*>(&e);
  return InputError("corrupt checkpoint '" + path +
                    "': " + (c10_error ? c10_error->what_without_backtrace() : e.what()));
}

torch::Tensor ReadTensor(torch::serialize::InputArchive& a, const std::string& key) {
  torch::Tensor value;
  a.read(key, value);
  return value;
}

void ReadArchive(const std::string& path, const std::function<void(torch::serialize::InputArchive&)>& read) {
  try {
    CheckArchiveRecords(path);
    torch::serialize::InputArchive a;
    a.load_from(path);
    read(a);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw CorruptCheckpoint(path, e);
  }
}

void WriteTorchFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  WriteFileAtomic(path, [&](std::ostream& out) {
    try {
      write(out);
    } catch (const c10::Error& e) {
      throw std::runtime_error(e.what_without_backtrace());
    }
  });
}

void SaveArchiveAtomic(torch::serialize::OutputArchive& a, const std::string& path) {
  WriteTorchFileAtomic(path, [&](std::ostream& out) { a.save_to(out); });
}

void SavePolicyFile(const torch::nn::Module& actor, const std::string& out) {
  torch::serialize::OutputArchive a, sub;
  actor.save(sub);
  a.write("actor", sub);
  SaveArchiveAtomic(a, out + "/actor.pt");
}

}  // namespace sratrl::rl
