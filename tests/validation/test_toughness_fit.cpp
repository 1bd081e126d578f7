// validation::steady_toughness (validation/toughness.hpp) on synthetic trouser-tear samples whose
// toughness is known: a tip that runs at half the opening rate from the slit, work and
// dissipation growing in proportion to the crack area.
#include <gtest/gtest.h>

#include "validation/toughness.hpp"

using namespace tearlab::validation;

namespace {
// tip = slit + max(0, delta - delta0) / 2; W = 2 F (tip - slit) + a stored part; the book's
// fracture + plastic = g_book h (tip - slit), the dissipated part g_diss h (tip - slit)
std::vector<TearSample> peel(const TrouserTear& t, double h, double F, double g_diss, double g_book, double stored) {
  std::vector<TearSample> s;
  for (double d = 0; d <= t.opening + 1e-12; d += 0.1) {
    const double a = t.slit + std::max(0.0, d - 10.0) / 2;
    const double da = a - t.slit;
    s.push_back({d, a, 2 * F * da + stored * da, 0.6 * g_book * h * da, 0.4 * g_book * h * da, g_diss * h * da, F});
  }
  return s;
}
}  // namespace

TEST(ToughnessFit, RecoversTheToughnessOfASteadyPeel) {
  const TrouserTear t;
  const double h = 0.5;
  const ToughnessFit f = steady_toughness(peel(t, h, 0.4, 0.7, 0.3, 0.1), t, h);
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_NEAR(f.gamma_work, (2 * 0.4 + 0.1) / h, 1e-9);
  EXPECT_NEAR(f.gamma_dissipated, 0.7, 1e-9);
  EXPECT_NEAR(f.gamma_book, 0.3, 1e-9);
  EXPECT_NEAR(f.force_mean, 0.4, 1e-12);
  EXPECT_GT(f.tip_from, t.window_from);
  EXPECT_LE(f.tip_to, t.window_to);
  EXPECT_NEAR((f.tip_to - f.tip_from) / (f.opening_to - f.opening_from), 0.5, 1e-9);
}

TEST(ToughnessFit, SaysWhenTheTearNeverReachedOrCrossedTheWindow) {
  TrouserTear t;
  t.opening = 18;  // the tip reaches slit + 4 = 19 h: never past the window's start
  ToughnessFit f = steady_toughness(peel(t, 1, 0.4, 0.7, 0.3, 0), t, 1);
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.message.find("never passed"), std::string::npos) << f.message;
  t.opening = 30;  // tip to 25 h: 5 h of a 16 h window
  f = steady_toughness(peel(t, 1, 0.4, 0.7, 0.3, 0), t, 1);
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.message.find("less than half"), std::string::npos) << f.message;
}
