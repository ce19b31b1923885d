// The wrench models and their Jacobians never allocate, so
// the controller and the physics step can call them from their real-time paths. malloc and friends
// are interposed in this file for the whole test_magnetics program; they only count while a test
// turns counting on (operator new, std::string and Eigen all end in malloc).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "magnetics/wrench.h"
#include "magnetics/wrench_reaction.h"

#include "tests/common/malloc_interposer.h"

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
