#include "sratrl/core/rng.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "numpy_ziggurat.h"

namespace sratrl {
namespace {

constexpr std::uint32_t kInitA = 0x43b0d7e5U;
constexpr std::uint32_t kMultA = 0x931e8875U;
constexpr std::uint32_t kInitB = 0x8b51f9ddU;
constexpr std::uint32_t kMultB = 0x58f38dedU;
constexpr std::uint32_t kMixMultL = 0xca01f9ddU;
constexpr std::uint32_t kMixMultR = 0x4973f715U;
constexpr int kXShift = 16;

std::uint32_t HashMix(std::uint32_t value, std::uint32_t* hash_const) {
  value ^= *hash_const;
  *hash_const *= kMultA;
  value *= *hash_const;
  value ^= value >> kXShift;
  return value;
}

std::uint32_t Mix(std::uint32_t x, std::uint32_t y) {
  std::uint32_t result = kMixMultL * x - kMixMultR * y;
  result ^= result >> kXShift;
  return result;
}

constexpr Uint128 kPcgMultiplier = (static_cast<Uint128>(0x2360ED051FC65DA4ULL) << 64) | 0x4385DF649FCCF645ULL;

}  // namespace

SeedSequence::SeedSequence(std::uint64_t seed) {
  // NumPy splits an integer seed into little-endian uint32 words; 0 becomes [0].
  std::array<std::uint32_t, 2> entropy{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)};
  const std::size_t n_entropy = (seed >> 32) != 0 ? 2 : 1;
  std::uint32_t hash_const = kInitA;
  for (std::size_t i = 0; i < pool_.size(); ++i) {
    pool_[i] = HashMix(i < n_entropy ? entropy[i] : 0U, &hash_const);
  }
  for (std::size_t src = 0; src < pool_.size(); ++src) {
    for (std::size_t dst = 0; dst < pool_.size(); ++dst) {
      if (src != dst) pool_[dst] = Mix(pool_[dst], HashMix(pool_[src], &hash_const));
    }
  }
}

std::array<std::uint64_t, 4> SeedSequence::GenerateState4() const {
  std::array<std::uint32_t, 8> words{};
  std::uint32_t hash_const = kInitB;
  for (std::size_t i = 0; i < words.size(); ++i) {
    std::uint32_t v = pool_[i % pool_.size()];
    v ^= hash_const;
    hash_const *= kMultB;
    v *= hash_const;
    v ^= v >> kXShift;
    words[i] = v;
  }
  std::array<std::uint64_t, 4> out{};
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = static_cast<std::uint64_t>(words[2 * i]) | (static_cast<std::uint64_t>(words[2 * i + 1]) << 32);
  }
  return out;
}

Pcg64::Pcg64(std::uint64_t seed) {
  const auto s = SeedSequence(seed).GenerateState4();
  const Uint128 initstate = (static_cast<Uint128>(s[0]) << 64) | s[1];
  const Uint128 initseq = (static_cast<Uint128>(s[2]) << 64) | s[3];
  state_ = 0;
  inc_ = (initseq << 1) | 1U;
  state_ = state_ * kPcgMultiplier + inc_;
  state_ += initstate;
  state_ = state_ * kPcgMultiplier + inc_;
}

std::uint64_t Pcg64::NextUint64() {
  state_ = state_ * kPcgMultiplier + inc_;
  const auto hi = static_cast<std::uint64_t>(state_ >> 64);
  const auto lo = static_cast<std::uint64_t>(state_);
  const auto rot = static_cast<unsigned>(state_ >> 122);
  const std::uint64_t x = hi ^ lo;
  return (x >> rot) | (x << ((64U - rot) & 63U));
}

std::uint32_t Pcg64::NextUint32() {
  if (has_uint32_) {
    has_uint32_ = false;
    return uinteger_;
  }
  const std::uint64_t next = NextUint64();
  has_uint32_ = true;
  uinteger_ = static_cast<std::uint32_t>(next >> 32);
  return static_cast<std::uint32_t>(next & 0xffffffffULL);
}

double Pcg64::NextDouble() { return static_cast<double>(NextUint64() >> 11) * (1.0 / 9007199254740992.0); }

double Pcg64::Uniform(double lo, double hi) { return lo + (hi - lo) * NextDouble(); }

std::int64_t Pcg64::Integers(std::int64_t n) {
  if (n < 1 || n > 0xffffffffLL) throw std::invalid_argument("Pcg64::Integers: n must be in [1, 2^32)");
  if (n == 1) return 0;
  const auto range = static_cast<std::uint64_t>(n);
  std::uint64_t m = static_cast<std::uint64_t>(NextUint32()) * range;
  auto leftover = static_cast<std::uint32_t>(m & 0xffffffffULL);
  if (leftover < range) {
    const auto threshold = static_cast<std::uint32_t>((0x100000000ULL - range) % range);
    while (leftover < threshold) {
      m = static_cast<std::uint64_t>(NextUint32()) * range;
      leftover = static_cast<std::uint32_t>(m & 0xffffffffULL);
    }
  }
  return static_cast<std::int64_t>(m >> 32);
}

double Pcg64::StandardNormal() {
  namespace z = numpy_ziggurat;
  for (;;) {
    std::uint64_t r = NextUint64();
    const auto idx = static_cast<std::size_t>(r & 0xffU);
    r >>= 8;
    const std::uint64_t magnitude = (r >> 1) & 0x000fffffffffffffULL;
    double x = static_cast<double>(magnitude) * z::kWi[idx];
    if ((r & 1U) != 0) x = -x;
    if (magnitude < z::kKi[idx]) return x;  // 99.3 % of draws
    if (idx == 0) {
      // The tail beyond kR (numpy takes 1 - U so that log never sees 0); its sign is bit 8 of the magnitude.
      for (;;) {
        const double xx = -z::kInvR * std::log1p(-NextDouble());
        const double yy = -std::log1p(-NextDouble());
        if (yy + yy > xx * xx) return ((magnitude >> 8) & 1U) != 0 ? -(z::kR + xx) : z::kR + xx;
      }
    }
    if ((z::kFi[idx - 1] - z::kFi[idx]) * NextDouble() + z::kFi[idx] < std::exp(-0.5 * x * x)) return x;
  }
}

double Pcg64::Normal(double loc, double scale) { return loc + scale * StandardNormal(); }

std::vector<std::int64_t> Pcg64::ChoiceWithoutReplacement(std::int64_t n, std::int64_t k) {
  if (k < 0 || k > n || n > 10000) {
    throw std::invalid_argument("Pcg64::ChoiceWithoutReplacement: needs 0 <= k <= n <= 10000");
  }
  // Floyd: for j = n - k ... n - 1 pick v in [0, j], or j itself when v is taken already.
  std::vector<std::int64_t> picks;
  picks.reserve(static_cast<std::size_t>(k));
  for (std::int64_t j = n - k; j < n; ++j) {
    const std::int64_t v = Integers(j + 1);
    picks.push_back(std::find(picks.begin(), picks.end(), v) == picks.end() ? v : j);
  }
  for (std::int64_t i = k - 1; i >= 1; --i) {  // numpy's shuffle of the picks (shuffle=True)
    std::swap(picks[static_cast<std::size_t>(i)], picks[static_cast<std::size_t>(Integers(i + 1))]);
  }
  return picks;
}

std::array<std::uint64_t, 6> Pcg64::GetState() const {
  return {static_cast<std::uint64_t>(state_ >> 64),
          static_cast<std::uint64_t>(state_),
          static_cast<std::uint64_t>(inc_ >> 64),
          static_cast<std::uint64_t>(inc_),
          has_uint32_ ? 1ULL : 0ULL,
          uinteger_};
}

void Pcg64::SetState(const std::array<std::uint64_t, 6>& s) {
  state_ = (static_cast<Uint128>(s[0]) << 64) | s[1];
  inc_ = (static_cast<Uint128>(s[2]) << 64) | s[3];
  has_uint32_ = s[4] != 0;
  uinteger_ = static_cast<std::uint32_t>(s[5]);
}

std::uint64_t DeriveSeed(std::uint64_t base, std::uint64_t stream) {
  auto splitmix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  return splitmix(splitmix(base) ^ stream);
}

}  // namespace sratrl
