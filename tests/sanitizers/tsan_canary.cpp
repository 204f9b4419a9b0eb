// A deliberate data race in an OpenMP loop: `make test-tsan` builds and runs
// it first and requires ThreadSanitizer to report it. A TSan set-up that
// would stay silent (archer not loaded, the wrong OpenMP runtime, flags lost)
// therefore fails the target instead of passing every test vacuously.
#include <cstdio>

int main() {
  long sum = 0;
#pragma omp parallel for num_threads(2) schedule(static, 1)
  for (int i = 0; i < 100000; ++i) sum += i;  // unsynchronised on purpose
  std::printf("sum %ld\n", sum);
  return 0;
}
