#pragma once
// Random numbers of the simulate engine: xoshiro256++ seeded by SplitMix64, Box-Muller normals.
// Written out so that a seed gives the same runs with every standard library.

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>

namespace idprtl::internal {

inline std::uint64_t SplitMix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  // The generator of run `index` of the batch `seed`.
  Rng(std::uint64_t seed, std::uint64_t index) {
    std::uint64_t st = seed;
    std::uint64_t mixed = SplitMix64(&st) ^ (index * 0xd1b54a32d192ed03ULL + 0x632be59bd9b4e019ULL);
    for (auto& s : s_) s = SplitMix64(&mixed);
  }
  std::uint64_t Next() {
    const std::uint64_t result = Rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - static_cast<double>(Next() >> 11) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(Next() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double theta = 2.0 * M_PI * u2;
    spare_ = r * std::sin(theta);
    has_spare_ = true;
    return r * std::cos(theta);
  }
  template <typename Vec>  // an Eigen vector of any size type
  void Fill(Vec* z) {
    for (Eigen::Index i = 0; i < z->size(); ++i) (*z)(i) = Normal();
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace idprtl::internal
