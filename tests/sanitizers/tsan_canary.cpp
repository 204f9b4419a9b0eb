// A deliberate data race in an OpenMP loop: `make test-tsan` builds and runs
// it first and requires both that archer announces itself (ARCHER_OPTIONS=
// verbose=1) and that ThreadSanitizer reports the race. A set-up that would
// stay silent (flags lost, the wrong OpenMP runtime, archer missing, so
// OpenMP's barriers unknown to TSan) fails the target instead of passing
// or failing every test for the wrong reason.
#include <cstdio>

int main() {
  long sum = 0;
#pragma omp parallel for num_threads(2) schedule(static, 1)
  for (int i = 0; i < 100000; ++i) sum += i;  // unsynchronised on purpose
  std::printf("sum %ld\n", sum);
  return 0;
}
