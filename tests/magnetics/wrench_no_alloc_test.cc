// The wrench models and their Jacobians never allocate (issue 2: no allocation in evaluation), so
// the controller and the physics step can call them from their real-time paths. malloc and friends
// are interposed in this file for the whole test_magnetics program; they only count while a test
// turns counting on (operator new, std::string and Eigen all end in malloc).
#include <gtest/gtest.h>
#include <malloc.h>

#include <atomic>
#include <cstdlib>

#include "magnetics/wrench.h"
#include "magnetics/wrench_reaction.h"

extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* __libc_memalign(size_t, size_t);
extern "C" void __libc_free(void*);
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void Count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace
extern "C" void* malloc(size_t n) {
  Count();
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t n, size_t m) {
  Count();
  return __libc_calloc(n, m);
}
extern "C" void* realloc(void* p, size_t n) {
  Count();
  return __libc_realloc(p, n);
}
extern "C" void* memalign(size_t a, size_t n) {
  Count();
  return __libc_memalign(a, n);
}
extern "C" int posix_memalign(void** out, size_t a, size_t n) {
  Count();
  *out = __libc_memalign(a, n);
  return *out ? 0 : 12;  // ENOMEM
}
extern "C" void* aligned_alloc(size_t a, size_t n) {
  Count();
  return __libc_memalign(a, n);
}
extern "C" void free(void* p) { __libc_free(p); }

namespace capsim::magnetics {
namespace {

// Counting is proven live first (a deliberate allocation is seen), so a zero count means something.
TEST(WrenchNoAllocation, EveryModelAndJacobianEvaluatesWithoutHeapAllocation) {
  const MagnetPair fine{kPaperEpm, kPaperCapsule, 32, 1024};
  const Eigen::Vector3d p(0.02, -0.03, -0.11), ma = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d mc = Eigen::Vector3d(0.6, 0, 0.8);
  Wrench w;
  WrenchJacobian J;
  WrenchModel parsed;

  g_allocations = 0;
  g_counting = true;
  void* probe = std::malloc(16);
  g_counting = false;
  std::free(probe);
  ASSERT_EQ(g_allocations.load(), 1);

  g_allocations = 0;
  g_counting = true;
  const char* error = ValidateWrenchInput(MagnetPair{}, p, ma, mc);
  for (WrenchModel model : {WrenchModel::kDipole, WrenchModel::kExactPoint, WrenchModel::kExact}) {
    w = CalcWrench(model, MagnetPair{}, p, ma, mc);
    CalcWrenchAndJacobian(model, MagnetPair{}, p, ma, mc, &w, &J);
  }
  w = CalcWrench(WrenchModel::kExact, fine, p, ma, mc);
  w = CalcReactionOnEpm(p, w);
  ParseWrenchModel("exact-point", &parsed);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_STREQ(error, "");
  EXPECT_TRUE(w.force.allFinite());
}

}  // namespace
}  // namespace capsim::magnetics
