// doctest main for the test programs that read ../shared: skips (77) or fails before any test runs
// when the data is absent.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include "shared_data.hpp"

int main(int argc, char** argv) {
  if (const int status = dynroute::testing::shared_data_status("data/README.md"); status != 0)
    return status;
  doctest::Context context(argc, argv);
  return context.run();
}
