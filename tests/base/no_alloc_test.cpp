// Proves that the core allocates nothing after construction: while the guard is armed, every
// operator new (and, outside sanitizer builds, malloc/calloc/realloc) aborts the process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "indoorfuse/base/error_stats.hpp"
#include "indoorfuse/base/rng.hpp"
#include "indoorfuse/ranging/path_loss.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/rssi/rssi_smoother.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace {
std::atomic<bool> g_forbid_alloc{false};

[[noreturn]] void allocation_while_forbidden() {
  static const char kMsg[] = "FATAL: heap allocation while the core runs\n";
  (void)!::write(2, kMsg, sizeof kMsg - 1);
  std::abort();
}

void* checked_malloc(std::size_t n) {
  if (g_forbid_alloc.load(std::memory_order_relaxed)) allocation_while_forbidden();
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

class AllocationGuard {
 public:
  AllocationGuard() { g_forbid_alloc = true; }
  ~AllocationGuard() { g_forbid_alloc = false; }
  AllocationGuard(const AllocationGuard&) = delete;
  AllocationGuard& operator=(const AllocationGuard&) = delete;
};
}  // namespace

void* operator new(std::size_t n) { return checked_malloc(n); }
void* operator new[](std::size_t n) { return checked_malloc(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_forbid_alloc.load()) allocation_while_forbidden();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  if (g_forbid_alloc.load()) allocation_while_forbidden();
  return std::malloc(n == 0 ? 1 : n);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

#if !defined(__SANITIZE_ADDRESS__)
// glibc's own entry points, so that malloc from C code in the core would be caught too.
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t n) {
  if (g_forbid_alloc.load(std::memory_order_relaxed)) allocation_while_forbidden();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  if (g_forbid_alloc.load(std::memory_order_relaxed)) allocation_while_forbidden();
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t n) {
  if (g_forbid_alloc.load(std::memory_order_relaxed)) allocation_while_forbidden();
  return __libc_realloc(p, n);
}
#endif

namespace indoorfuse {
namespace {

TEST(NoAlloc, GuardCatchesAnAllocation) {
  EXPECT_DEATH(
      {
        AllocationGuard guard;
        std::vector<int> v(10);
        (void)v;
      },
      "heap allocation while the core runs");
}

TEST(NoAlloc, BleChainRunsWithoutHeap) {
  // Construction (and the caller's buffers) first, then nothing may allocate.
  rssi::RssiSmoother smoother;
  ranging::PathLossModel model{Real(-60), Real(1.8), Real(4)};
  Rng rng(5);
  ranging::RssiDistanceSample sweep[200];
  Real scratch[200];
  trilateration::RangeObservation obs[8];
  const Vec2 anchors[8] = {{0, 0}, {10, 0}, {10, 8}, {0, 8}, {5, -1}, {11, 4}, {5, 9}, {-1, 4}};
  trilateration::TrilaterationConfig config;
  config.gauss_newton = true;
  config.check_intersections = false;
  trilateration::OmegaEstimator omega;
  Vec2 fixes[50];
  int ok = 0;
  {
    AllocationGuard guard;
    for (int k = 0; k < 50; ++k) {
      const Vec2 truth{rng.uniform(1, 9), rng.uniform(1, 7)};
      const Timestamp t = Timestamp::from_us(k * 1000000LL);
      for (unsigned i = 0; i < 8; ++i) {
        const Real rssi = model.rssi_at_dbm((anchors[i] - truth).norm()) + rng.gaussian(0, 3);
        ASSERT_EQ(smoother.update(i, rssi, t), Status::kOk);
        rssi::SmoothedRssi s;
        ASSERT_EQ(smoother.smoothed(i, t, &s), Status::kOk);
        const Real range = model.range_m(s.rssi_dbm);
        obs[i] = {anchors[i], range, model.range_variance_m2(range)};
      }
      trilateration::TrilaterationResult res;
      if (trilaterate(config, Span<const trilateration::RangeObservation>(obs, 8), &res) ==
          Status::kOk) {
        fixes[ok++] = res.position_m;
      }
    }
    for (int i = 0; i < 200; ++i) {
      const Real d = Real(0.1) * static_cast<Real>(i + 1);
      sweep[i] = {d, model.rssi_at_dbm(d) + rng.gaussian(0, 4)};
    }
    ranging::PathLossFit fit;
    ASSERT_EQ(ranging::fit_joint(Span<const ranging::RssiDistanceSample>(sweep, 200), &fit),
              Status::kOk);
    ASSERT_EQ(ranging::fit_exponent(Span<const ranging::RssiDistanceSample>(sweep, 200), -60, &fit),
              Status::kOk);
    ASSERT_EQ(
        ranging::compute_residuals(fit.model, Span<const ranging::RssiDistanceSample>(sweep, 200),
                                   Span<Real>(scratch, 200)),
        Status::kOk);
    ErrorStats stats;
    ASSERT_EQ(summarize_in_place(Span<Real>(scratch, 200), &stats), Status::kOk);
    Vec2 p75;
    ASSERT_EQ(trilateration::upper_quartiles(Span<const Vec2>(fixes, static_cast<std::size_t>(ok)),
                                             Span<Real>(scratch, 200), &p75),
              Status::kOk);
    ASSERT_EQ(omega.add_experiment(p75), Status::kOk);
  }
  EXPECT_GT(ok, 40);
}

}  // namespace
}  // namespace indoorfuse
