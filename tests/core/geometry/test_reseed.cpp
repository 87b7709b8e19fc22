// Reseeds the shared test RNG at the start of every test case from the test's name, so each test
// sees the same draws whatever order (ctest runs --order rand) or subset is run.
#define CATCH_CONFIG_EXTERNAL_INTERFACES
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>

#include "tests/core/geometry/test_random.hpp"

namespace {

std::uint32_t fnv1a(const std::string& s) {
  std::uint32_t h = 2166136261u;
  for (unsigned char c : s) h = (h ^ c) * 16777619u;
  return h;
}

struct ReseedPerTest : Catch::TestEventListenerBase {
  using TestEventListenerBase::TestEventListenerBase;
  void testCaseStarting(Catch::TestCaseInfo const& info) override {
    omni::test::rng().seed(fnv1a(info.name));
  }
};

}  // namespace

CATCH_REGISTER_LISTENER(ReseedPerTest)
