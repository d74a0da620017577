// A seeded random source for tests that simulate noisy sensors: reproducible, scoped per test.
#pragma once

#include <random>

namespace vtol::test {

class Rng {
 public:
  explicit Rng(unsigned seed) : gen_(seed) {}
  double normal(double sigma = 1.0) { return std::normal_distribution<double>(0.0, sigma)(gen_); }
  double uniform(double lo = 0.0, double hi = 1.0) {
    return std::uniform_real_distribution<double>(lo, hi)(gen_);
  }
  bool chance(double p) { return uniform() < p; }

 private:
  std::mt19937 gen_;
};

}  // namespace vtol::test
