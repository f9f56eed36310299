// A downstream project using the installed library: classic Belanger at Fr = 2 is (sqrt(33) - 1)/2.
#include <granjump/core/jump_balance.h>

#include <cstdio>

int main() {
  const granjump::BalanceSolution s = granjump::solve_augmented_belanger({4.0, 1.0, 0.0, 1.0});
  std::printf("classic Belanger H = %.6f\n", s.height_ratio);
  return s.status == granjump::BalanceStatus::ok ? 0 : 1;
}
