#include "common/error.hpp"

#include <new>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>

namespace hilemu {
namespace {

struct Report {
  int status;
  std::string text;
};

template <typename Exception>
Report report(const Exception& exception) {
  std::ostringstream out;
  const int status = report_error(std::make_exception_ptr(exception), "hilemu run", out);
  return {status, out.str()};
}

TEST(ReportError, AnErrorExitsWithItsOwnStatus) {
  EXPECT_EQ(report(UsageError("--duration must be positive")).status, 2);
  EXPECT_EQ(report(Error("differences found", ExitStatus::check_failed)).status, 1);
  EXPECT_EQ(report(UsageError("--duration must be positive")).text, "hilemu run: error: --duration must be positive\n");
}

TEST(ReportError, ADiagnosticThatNamesItsPlaceIsPrintedAsIs) {
  const Report located = report(Error("a.toml:3:9: error: no signal 'X'\na.toml: 1 error; mapping not loaded"));
  EXPECT_EQ(located.status, 2);
  EXPECT_EQ(located.text, "a.toml:3:9: error: no signal 'X'\na.toml: 1 error; mapping not loaded\n");
}

TEST(ReportError, OutOfMemoryIsAnInputErrorWithAMessage) {
  const Report out_of_memory = report(std::bad_alloc());
  EXPECT_EQ(out_of_memory.status, 2);
  EXPECT_EQ(out_of_memory.text.rfind("hilemu run: error: out of memory", 0), 0U) << out_of_memory.text;
}

TEST(ReportError, AnyOtherExceptionExitsTwoWithItsMessage) {
  const Report other = report(std::logic_error("unexpected state"));
  EXPECT_EQ(other.status, 2);
  EXPECT_EQ(other.text, "hilemu run: error: unexpected state\n");
}

}  // namespace
}  // namespace hilemu
